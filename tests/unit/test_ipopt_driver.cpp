#include "qbal/ipopt_driver.hpp"

#include <IpIpoptApplication.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "qbal/errors.hpp"
#include "unit/driver_checks.hpp"
#include "unit/synthetic_problems.hpp"

namespace qbal {
namespace {

using test::ContradictoryProblem;
using test::expect_every_code_in_own_words;
using test::expect_input_error;
using test::CountingProblem;
using test::DiskProblem;
using test::EpigraphProblem;
using test::RosenbrockProblem;
using test::SabotagedProblem;
using test::SabotageError;

constexpr double objective_tolerance = 1e-8;
constexpr double point_tolerance = 1e-5;

const DiskProblem disk;
const EpigraphProblem epigraph;
const RosenbrockProblem rosenbrock;

double max_distance(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

struct Case {
  const SmoothProblem* problem;
  std::vector<double> x0;
  double optimum;
  std::vector<double> minimizer;
};

TEST(IpoptDriver, ReachesTheKnownOptima) {
  const Case cases[] = {
      {&disk, {0.9, 1.2}, DiskProblem::optimum, DiskProblem::minimizer()},
      {&epigraph, {1.0, -1.0, 8.0}, EpigraphProblem::optimum, EpigraphProblem::minimizer()},
      {&rosenbrock, {-1.2, 1.0}, RosenbrockProblem::optimum, RosenbrockProblem::minimizer()},
  };
  for (const Case& c : cases) {
    const DriverResult result = run_ipopt(*c.problem, c.x0);
    EXPECT_EQ(result.solver, "ipopt");
    EXPECT_EQ(result.native_code, Ipopt::Solve_Succeeded) << result.message;
    EXPECT_EQ(result.termination, Termination::converged);
    // Usable means feasible within constraint_tolerance (1e-10): Ipopt must not relax the bounds.
    EXPECT_TRUE(result.usable) << result.message;
    EXPECT_NEAR(result.objective, c.optimum, objective_tolerance);
    EXPECT_LE(max_distance(result.x, c.minimizer), point_tolerance);
    EXPECT_EQ(result.objective, c.problem->objective(result.x, {}));
  }
}

TEST(IpoptDriver, AnInfeasibleProblemGivesNoUsablePoint) {
  const ContradictoryProblem contradictory;
  const DriverResult result = run_ipopt(contradictory, std::vector<double>{0.0, 0.0});
  EXPECT_EQ(result.native_code, Ipopt::Infeasible_Problem_Detected) << result.message;
  EXPECT_EQ(result.termination, Termination::infeasible);
  EXPECT_FALSE(result.usable);
  EXPECT_GE(result.max_violation, ContradictoryProblem::least_violation() - 1e-9);
  double worst = 0.0;
  for (std::size_t j = 0; j < 2; ++j) worst = std::max(worst, contradictory.inequality(j, result.x, {}));
  EXPECT_EQ(result.max_violation, worst);
}

TEST(IpoptDriver, CountsTheObjectiveEvaluationsIpoptAskedFor) {
  CountingProblem counting(disk);
  const DriverResult result = run_ipopt(counting, std::vector<double>{0.9, 1.2});
  EXPECT_GT(result.evaluations, 0u);
  EXPECT_EQ(counting.objective_calls, result.evaluations + 1);  // + the driver's own at x
}

TEST(IpoptDriver, ReportsTheIterationLimit) {
  IpoptSettings settings;
  settings.max_iterations = 3;
  const DriverResult result = run_ipopt(rosenbrock, std::vector<double>{-1.2, 1.0}, settings);
  EXPECT_EQ(result.native_code, Ipopt::Maximum_Iterations_Exceeded);
  EXPECT_EQ(result.termination, Termination::evaluation_limit);
  EXPECT_TRUE(result.usable);  // a point inside the box with a finite objective, worth polishing
  EXPECT_GT(result.objective, 1e-3);

  // Each run has its own application: the limit does not stick to the next run.
  const DriverResult next = run_ipopt(rosenbrock, std::vector<double>{-1.2, 1.0});
  EXPECT_EQ(next.termination, Termination::converged);
}

TEST(IpoptDriver, CallbackExceptionsReachTheCallerUnchanged) {
  using Target = SabotagedProblem::Target;
  // eval_f, eval_grad_f, eval_g and eval_jac_g in turn.
  for (const Target target :
       {Target::objective, Target::objective_gradient, Target::inequality, Target::inequality_gradient}) {
    SCOPED_TRACE(static_cast<int>(target));
    SabotagedProblem problem(disk, target, 3, 99);
    try {
      run_ipopt(problem, std::vector<double>{0.9, 1.2});
      ADD_FAILURE() << "no exception";
    } catch (const SabotageError& e) {
      EXPECT_EQ(e.tag, 99);
    } catch (...) {
      ADD_FAILURE() << "the exception arrived as another type";
    }
    EXPECT_TRUE(problem.thrown);
    EXPECT_EQ(problem.calls_after_throw, 0u) << "Ipopt went on calling the problem";
  }
}

class NanProblem : public SmoothProblem {
 public:
  std::size_t dimension() const override { return 2; }
  std::vector<double> lower_bounds() const override { return {-1.0, -1.0}; }
  std::vector<double> upper_bounds() const override { return {1.0, 1.0}; }
  std::size_t inequality_count() const override { return 0; }
  std::string inequality_name(std::size_t) const override { return {}; }
  double objective(std::span<const double>, std::span<double> grad) const override {
    std::fill(grad.begin(), grad.end(), std::numeric_limits<double>::quiet_NaN());
    return std::numeric_limits<double>::quiet_NaN();
  }
  double inequality(std::size_t, std::span<const double>, std::span<double>) const override { return 0.0; }
};

TEST(IpoptDriver, ANanObjectiveIsNeverUsable) {
  const DriverResult result = run_ipopt(NanProblem{}, std::vector<double>{0.5, 0.5});
  EXPECT_FALSE(result.usable);
  EXPECT_NE(result.termination, Termination::converged) << result.message;
  EXPECT_NE(result.message.find("not finite"), std::string::npos) << result.message;
}

TEST(IpoptDriver, PrintsNothingAtPrintLevelZero) {
  ::testing::internal::CaptureStdout();
  run_ipopt(disk, std::vector<double>{0.9, 1.2});
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "");

  IpoptSettings chatty;  // the control: the capture does see Ipopt's output
  chatty.print_level = 5;
  ::testing::internal::CaptureStdout();
  run_ipopt(disk, std::vector<double>{0.9, 1.2}, chatty);
  EXPECT_NE(::testing::internal::GetCapturedStdout().find("Ipopt"), std::string::npos);
}

// Restores the working directory however the test ends.
class InDirectory {
 public:
  explicit InDirectory(const std::filesystem::path& dir) : previous_(std::filesystem::current_path()) {
    std::filesystem::current_path(dir);
  }
  ~InDirectory() { std::filesystem::current_path(previous_); }
  InDirectory(const InDirectory&) = delete;
  InDirectory& operator=(const InDirectory&) = delete;

 private:
  std::filesystem::path previous_;
};

TEST(IpoptDriver, IgnoresAnIpoptOptFileInTheWorkingDirectory) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "qbal_test_ipopt_opt_file";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "ipopt.opt") << "max_iter 0\n";
  {
    const InDirectory in_dir(dir);
    // The control: an application initialized the default way does read the file.
    Ipopt::SmartPtr<Ipopt::IpoptApplication> reader = new Ipopt::IpoptApplication(false);
    ASSERT_EQ(reader->Initialize(), Ipopt::Solve_Succeeded);
    int max_iter = -1;
    ASSERT_TRUE(reader->Options()->GetIntegerValue("max_iter", max_iter, ""));
    ASSERT_EQ(max_iter, 0);

    const DriverResult result = run_ipopt(disk, std::vector<double>{0.9, 1.2});
    EXPECT_EQ(result.termination, Termination::converged) << result.message;
  }
  std::filesystem::remove_all(dir);
}

// --- refusals -----------------------------------------------------------------------------------

TEST(IpoptDriverRefuses, AStartOutsideTheBox) {
  expect_input_error([] { run_ipopt(disk, std::vector<double>{-1.7, 0.0}); }, "x0[0]", {"-1.7", "[-1.6, 1.2]"});
  expect_input_error([] { run_ipopt(disk, std::vector<double>{0.0, 0.0, 0.0}); }, "x0", {"3 values"});
}

TEST(IpoptDriverRefuses, InvalidSettings) {
  const auto run_with = [](const IpoptSettings& s) { run_ipopt(disk, std::vector<double>{0.0, 0.0}, s); };
  IpoptSettings s;
  s.limited_memory_hessian = false;
  expect_input_error([&] { run_with(s); }, "limited_memory_hessian", {"no second derivatives"});
  s = {};
  s.tolerance = 0.0;
  expect_input_error([&] { run_with(s); }, "tolerance", {"> 0"});
  s = {};
  s.constraint_tolerance = std::nan("");
  expect_input_error([&] { run_with(s); }, "constraint_tolerance", {"> 0"});
  s = {};
  s.max_cpu_time_s = -1.0;
  expect_input_error([&] { run_with(s); }, "max_cpu_time_s", {"> 0"});
  s = {};
  s.max_iterations = -1;
  expect_input_error([&] { run_with(s); }, "max_iterations", {">= 0"});
  s = {};
  s.print_level = 13;
  expect_input_error([&] { run_with(s); }, "print_level", {"0 (silent) to 12"});
}

// --- translations -------------------------------------------------------------------------------

TEST(IpoptDriver, TranslatesEveryApplicationReturnStatus) {
  const std::pair<int, Termination> all[] = {
      {Ipopt::Solve_Succeeded, Termination::converged},
      {Ipopt::Solved_To_Acceptable_Level, Termination::converged},
      {Ipopt::Infeasible_Problem_Detected, Termination::infeasible},
      {Ipopt::Search_Direction_Becomes_Too_Small, Termination::roundoff_limited},
      {Ipopt::Diverging_Iterates, Termination::failure},
      {Ipopt::User_Requested_Stop, Termination::callback_error},
      {Ipopt::Feasible_Point_Found, Termination::failure},
      {Ipopt::Maximum_Iterations_Exceeded, Termination::evaluation_limit},
      {Ipopt::Restoration_Failed, Termination::failure},
      {Ipopt::Error_In_Step_Computation, Termination::failure},
      {Ipopt::Maximum_CpuTime_Exceeded, Termination::time_limit},
      {Ipopt::Not_Enough_Degrees_Of_Freedom, Termination::invalid_problem},
      {Ipopt::Invalid_Problem_Definition, Termination::invalid_problem},
      {Ipopt::Invalid_Option, Termination::invalid_problem},
      {Ipopt::Invalid_Number_Detected, Termination::failure},
      {Ipopt::Unrecoverable_Exception, Termination::failure},
      {Ipopt::NonIpopt_Exception_Thrown, Termination::failure},
      {Ipopt::Insufficient_Memory, Termination::failure},
      {Ipopt::Internal_Error, Termination::failure},
  };
  expect_every_code_in_own_words(all, describe_ipopt_status, 999);
}

}  // namespace
}  // namespace qbal

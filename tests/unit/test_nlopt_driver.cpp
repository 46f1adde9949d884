#include "qbal/nlopt_driver.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <ostream>
#include <limits>
#include <nlopt.hpp>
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
using test::SphereProblem;
using test::WellsProblem;

// What "reaches the optimum" means below, for every algorithm (after a polish for global ones).
constexpr double objective_tolerance = 1e-8;
constexpr double point_tolerance = 1e-5;
constexpr double violation_tolerance = 1e-8;

struct Case {
  std::string name;
  const SmoothProblem* problem;
  std::vector<double> x0;
  double optimum;
  std::vector<double> minimizer;
};

const DiskProblem disk;
const EpigraphProblem epigraph;
const RosenbrockProblem rosenbrock;
const WellsProblem wells;

// Every start is infeasible or far from the optimum; the wells start sits in the trap well.
const std::vector<Case>& convex_cases() {
  static const std::vector<Case> cases{
      {"disk", &disk, {0.9, 1.2}, DiskProblem::optimum, DiskProblem::minimizer()},
      {"epigraph", &epigraph, {1.0, -1.0, 8.0}, EpigraphProblem::optimum, EpigraphProblem::minimizer()},
      {"rosenbrock", &rosenbrock, {-1.2, 1.0}, RosenbrockProblem::optimum, RosenbrockProblem::minimizer()},
  };
  return cases;
}
const Case wells_case{"wells", &wells, {0.7, 0.8}, WellsProblem::optimum, WellsProblem::minimizer()};

struct Config {
  std::string algorithm;
  std::string local;
  bool global;
  std::size_t max_evaluations;
  std::string label_constrained;    // DriverResult::solver on a problem with inequalities
  std::string label_unconstrained;  // ... and without
};

// MLSL keeps every sample point and compares each new one with them, so its cost per evaluation
// grows with the budget; 3000 evaluations are plenty in two or three variables.
const std::vector<Config> configs{
    {"GN_DIRECT_L", "", true, 20000, "AUGLAG(GN_DIRECT_L)", "GN_DIRECT_L"},
    {"GN_CRS2_LM", "", true, 20000, "AUGLAG(GN_CRS2_LM)", "GN_CRS2_LM"},
    {"GN_ISRES", "", true, 20000, "GN_ISRES", "GN_ISRES"},
    {"GN_MLSL_LDS", "LD_SLSQP", true, 3000, "AUGLAG(GN_MLSL_LDS(LD_SLSQP))", "GN_MLSL_LDS(LD_SLSQP)"},
    {"GN_MLSL_LDS", "LN_COBYLA", true, 3000, "AUGLAG(GN_MLSL_LDS(LN_COBYLA))", "GN_MLSL_LDS(LN_COBYLA)"},
    {"GN_MLSL_LDS", "", true, 3000, "AUGLAG(GN_MLSL_LDS(LD_SLSQP))", "GN_MLSL_LDS(LD_SLSQP)"},
    {"GN_AGS", "", true, 20000, "GN_AGS", "GN_AGS"},
    {"AUGLAG", "GN_ISRES", true, 20000, "AUGLAG(GN_ISRES)", "AUGLAG(GN_ISRES)"},
    {"LD_SLSQP", "", false, 20000, "LD_SLSQP", "LD_SLSQP"},
    {"LN_COBYLA", "", false, 20000, "LN_COBYLA", "LN_COBYLA"},
    {"AUGLAG", "LD_SLSQP", false, 20000, "AUGLAG(LD_SLSQP)", "AUGLAG(LD_SLSQP)"},
    {"AUGLAG", "LN_COBYLA", false, 20000, "AUGLAG(LN_COBYLA)", "AUGLAG(LN_COBYLA)"},
    {"AUGLAG", "", false, 20000, "AUGLAG(LD_SLSQP)", "AUGLAG(LD_SLSQP)"},
    {"AUGLAG_EQ", "LD_SLSQP", false, 20000, "AUGLAG_EQ(LD_SLSQP)", "AUGLAG_EQ(LD_SLSQP)"},
    {"AUGLAG_EQ", "LN_COBYLA", false, 20000, "AUGLAG_EQ(LN_COBYLA)", "AUGLAG_EQ(LN_COBYLA)"},
};

NloptSettings settings_for(const Config& config) {
  NloptSettings settings;
  settings.algorithm = config.algorithm;
  settings.local_algorithm = config.local;
  settings.max_evaluations = config.max_evaluations;
  return settings;
}

DriverResult polish(const SmoothProblem& problem, const std::vector<double>& x) {
  NloptSettings settings;
  settings.algorithm = "LD_SLSQP";
  return run_nlopt(problem, x, settings);
}

double max_distance(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

double independent_max_violation(const SmoothProblem& problem, const std::vector<double>& x) {
  double worst = 0.0;
  for (std::size_t j = 0; j < problem.inequality_count(); ++j) worst = std::max(worst, problem.inequality(j, x, {}));
  return worst;
}

void expect_reaches_optimum(const Case& c, const Config& config) {
  SCOPED_TRACE(c.name);
  const DriverResult raw = run_nlopt(*c.problem, c.x0, settings_for(config));
  EXPECT_EQ(raw.solver, c.problem->inequality_count() > 0 ? config.label_constrained : config.label_unconstrained);
  ASSERT_EQ(raw.x.size(), c.problem->dimension());
  EXPECT_GT(raw.evaluations, 0u);
  EXPECT_FALSE(raw.message.empty());
  // The driver's own numbers are those of the returned point.
  EXPECT_EQ(raw.objective, c.problem->objective(raw.x, {}));
  EXPECT_EQ(raw.max_violation, independent_max_violation(*c.problem, raw.x));

  const DriverResult final_result = config.global ? polish(*c.problem, raw.x) : raw;
  EXPECT_NEAR(final_result.objective, c.optimum, objective_tolerance) << raw.solver << ": " << raw.message;
  EXPECT_LE(max_distance(final_result.x, c.minimizer), point_tolerance);
  EXPECT_LE(final_result.max_violation, violation_tolerance);
}

std::string config_name(const Config& config) {
  return config.algorithm + (config.local.empty() ? "" : "_with_" + config.local);
}
void PrintTo(const Config& config, std::ostream* os) { *os << config_name(config); }

std::vector<Config> global_configs() {
  std::vector<Config> globals;
  std::copy_if(configs.begin(), configs.end(), std::back_inserter(globals), [](const Config& c) { return c.global; });
  return globals;
}

class NloptAlgorithm : public ::testing::TestWithParam<Config> {};

TEST_P(NloptAlgorithm, ReachesTheKnownOptimumOfConvexProblems) {
  for (const Case& c : convex_cases()) expect_reaches_optimum(c, GetParam());
}

TEST_P(NloptAlgorithm, CallbackExceptionsReachTheCallerUnchanged) {
  using Target = SabotagedProblem::Target;
  for (const Target target : {Target::objective, Target::inequality}) {
    SabotagedProblem problem(disk, target, 5, 4242);
    try {
      run_nlopt(problem, std::vector<double>{0.9, 1.2}, settings_for(GetParam()));
      ADD_FAILURE() << "no exception";
    } catch (const SabotageError& e) {
      EXPECT_EQ(e.tag, 4242);
    } catch (...) {
      ADD_FAILURE() << "the exception arrived as another type";
    }
    EXPECT_TRUE(problem.thrown);
    EXPECT_EQ(problem.calls_after_throw, 0u) << "the run went on calling the problem";
  }
}

class NloptGlobalAlgorithm : public ::testing::TestWithParam<Config> {};

TEST_P(NloptGlobalAlgorithm, FindsTheDeepestFeasibleWell) { expect_reaches_optimum(wells_case, GetParam()); }

std::string param_name(const ::testing::TestParamInfo<Config>& info) { return config_name(info.param); }

INSTANTIATE_TEST_SUITE_P(Supported, NloptAlgorithm, ::testing::ValuesIn(configs), param_name);
INSTANTIATE_TEST_SUITE_P(Supported, NloptGlobalAlgorithm, ::testing::ValuesIn(global_configs()), param_name);

TEST(NloptDriver, TheWellsProblemTrapsALocalSearch) {
  for (const std::string algorithm : {"LD_SLSQP", "LN_COBYLA"}) {
    NloptSettings settings;
    settings.algorithm = algorithm;
    const DriverResult result = run_nlopt(wells, wells_case.x0, settings);
    EXPECT_NEAR(result.objective, -WellsProblem::trap_depth, 1e-6) << algorithm;
  }
}

TEST(NloptDriver, CountsTheObjectiveEvaluationsNloptAskedFor) {
  for (const std::string algorithm : {"LD_SLSQP", "LN_COBYLA", "GN_DIRECT_L"}) {
    CountingProblem counting(disk);
    NloptSettings settings;
    settings.algorithm = algorithm;
    settings.max_evaluations = 500;
    const DriverResult result = run_nlopt(counting, std::vector<double>{0.9, 1.2}, settings);
    // The driver evaluates the returned point once more itself.
    EXPECT_EQ(counting.objective_calls, result.evaluations + 1) << algorithm;
  }
}

TEST(NloptDriver, ReportsTheEvaluationLimit) {
  NloptSettings settings;
  settings.algorithm = "LN_COBYLA";
  settings.max_evaluations = 30;
  const DriverResult result = run_nlopt(rosenbrock, std::vector<double>{-1.2, 1.0}, settings);
  EXPECT_EQ(result.native_code, nlopt::MAXEVAL_REACHED);
  EXPECT_EQ(result.termination, Termination::evaluation_limit);
  EXPECT_EQ(result.evaluations, 30u);
  EXPECT_TRUE(result.usable);  // a feasible point in the box, worth polishing
}

// With no tolerance to stop on, SLSQP and COBYLA run until rounding stalls them, which NLopt's C++
// API reports by throwing nlopt::roundoff_limited: the point is still the optimum.
TEST(NloptDriver, ARoundoffLimitedRunKeepsItsUsablePoint) {
  for (const std::string algorithm : {"LD_SLSQP", "LN_COBYLA"}) {
    NloptSettings settings;
    settings.algorithm = algorithm;
    settings.xtol_rel = 0.0;
    settings.ftol_rel = 0.0;
    const DriverResult result = run_nlopt(disk, std::vector<double>{0.5, 0.5}, settings);
    EXPECT_EQ(result.native_code, nlopt::ROUNDOFF_LIMITED) << algorithm;
    EXPECT_EQ(result.termination, Termination::roundoff_limited) << algorithm;
    EXPECT_TRUE(result.usable) << algorithm;
    EXPECT_NEAR(result.objective, DiskProblem::optimum, objective_tolerance) << algorithm;
  }
}

TEST(NloptDriver, SameSeedGivesBitIdenticalResults) {
  for (const std::string algorithm : {"GN_ISRES", "GN_CRS2_LM", "GN_MLSL_LDS"}) {
    NloptSettings settings;
    settings.algorithm = algorithm;
    settings.max_evaluations = 2000;
    settings.seed = 7;
    const DriverResult first = run_nlopt(disk, std::vector<double>{0.9, 1.2}, settings);
    const DriverResult second = run_nlopt(disk, std::vector<double>{0.9, 1.2}, settings);
    EXPECT_EQ(first.x, second.x) << algorithm;  // exact comparison of doubles
    EXPECT_EQ(first.objective, second.objective) << algorithm;
    EXPECT_EQ(first.evaluations, second.evaluations) << algorithm;
  }
}

TEST(NloptDriver, TheSeedDrivesStochasticAlgorithms) {
  for (const std::string algorithm : {"GN_ISRES", "GN_CRS2_LM"}) {
    NloptSettings settings;
    settings.algorithm = algorithm;
    settings.max_evaluations = 500;
    settings.seed = 1;
    const DriverResult one = run_nlopt(disk, std::vector<double>{0.9, 1.2}, settings);
    settings.seed = 2;
    const DriverResult two = run_nlopt(disk, std::vector<double>{0.9, 1.2}, settings);
    EXPECT_NE(one.x, two.x) << algorithm;
  }
}

TEST(NloptDriver, GradientCallbackExceptionsReachTheCaller) {
  SabotagedProblem problem(disk, SabotagedProblem::Target::objective_gradient, 2, 7);
  NloptSettings settings;
  settings.algorithm = "LD_SLSQP";
  EXPECT_THROW(run_nlopt(problem, std::vector<double>{0.9, 1.2}, settings), SabotageError);
  EXPECT_EQ(problem.calls_after_throw, 0u);
}

TEST(NloptDriver, AnInfeasibleProblemGivesNoUsablePoint) {
  const ContradictoryProblem contradictory;
  for (const std::string algorithm : {"LD_SLSQP", "LN_COBYLA", "GN_ISRES", "GN_DIRECT_L", "GN_AGS", "AUGLAG"}) {
    SCOPED_TRACE(algorithm);
    NloptSettings settings;
    settings.algorithm = algorithm;
    settings.max_evaluations = 5000;
    const DriverResult result = run_nlopt(contradictory, std::vector<double>{0.0, 0.0}, settings);
    EXPECT_FALSE(result.usable);
    EXPECT_TRUE(result.termination == Termination::infeasible || result.termination == Termination::failure)
        << to_string(result.termination);
    EXPECT_GE(result.max_violation, ContradictoryProblem::least_violation() - 1e-9);
    EXPECT_EQ(result.max_violation, independent_max_violation(contradictory, result.x));
  }
}

// NaN everywhere: whatever NLopt makes of it, the result must say so and not pass it as usable.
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

TEST(NloptDriver, ANanObjectiveIsNeverUsable) {
  for (const std::string algorithm : {"LD_SLSQP", "LN_COBYLA", "GN_DIRECT_L"}) {
    NloptSettings settings;
    settings.algorithm = algorithm;
    settings.max_evaluations = 200;
    const DriverResult result = run_nlopt(NanProblem{}, std::vector<double>{0.5, 0.5}, settings);
    EXPECT_FALSE(result.usable) << algorithm;
    EXPECT_NE(result.termination, Termination::converged) << algorithm;
    EXPECT_NE(result.message.find("not finite"), std::string::npos) << result.message;
  }
}

TEST(NloptDriver, LocalAlgorithmsAcceptAnUnboundedBox) {
  const double inf = std::numeric_limits<double>::infinity();
  NloptSettings settings;
  settings.algorithm = "LD_SLSQP";
  const DriverResult result = run_nlopt(SphereProblem(3, -inf, inf), std::vector<double>{1.0, -2.0, 3.0}, settings);
  EXPECT_TRUE(result.usable);
  EXPECT_NEAR(result.objective, 0.0, 1e-12);
}

TEST(NloptDriver, AgsAcceptsFiveVariables) {
  NloptSettings settings;
  settings.algorithm = "GN_AGS";
  settings.max_evaluations = 2000;
  const DriverResult result = run_nlopt(SphereProblem(5, -1.0, 1.3), std::vector<double>(5, 0.5), settings);
  EXPECT_TRUE(result.usable);
  EXPECT_EQ(result.solver, "GN_AGS");
}

// --- refusals -----------------------------------------------------------------------------------

DriverResult run_on(const SmoothProblem& problem, std::vector<double> x0, const std::string& algorithm,
                    const std::string& local = "") {
  NloptSettings settings;
  settings.algorithm = algorithm;
  settings.local_algorithm = local;
  return run_nlopt(problem, x0, settings);
}

TEST(NloptDriverRefuses, AnUnknownAlgorithmAndListsTheAcceptedOnes) {
  std::vector<std::string> mentions = nlopt_algorithm_names();
  mentions.push_back("GN_FOO");
  expect_input_error([] { run_on(disk, {0.0, 0.0}, "GN_FOO"); }, "algorithm", mentions);
  expect_input_error([] { run_on(disk, {0.0, 0.0}, "GN_MLSL_LDS", "LD_FOO"); }, "local_algorithm", {"LD_FOO"});
}

TEST(NloptDriverRefuses, MlslWithoutALocalOptimizer) {
  for (const std::string local : {"GN_DIRECT_L", "GN_ISRES", "AUGLAG"}) {
    expect_input_error([&] { run_on(disk, {0.0, 0.0}, "GN_MLSL_LDS", local); }, "local_algorithm",
                       {local, "LD_SLSQP", "LN_COBYLA", "local optimizer"});
  }
}

TEST(NloptDriverRefuses, MeaninglessOrImpossibleSubsidiaries) {
  expect_input_error([] { run_on(disk, {0.0, 0.0}, "LD_SLSQP", "LN_COBYLA"); }, "local_algorithm",
                     {"LD_SLSQP takes no local optimizer", "leave it empty"});
  expect_input_error([] { run_on(disk, {0.0, 0.0}, "AUGLAG", "AUGLAG_EQ"); }, "local_algorithm", {"AUGLAG_EQ"});
  // AUGLAG_EQ hands inequalities to its subsidiary, and DIRECT_L cannot take them.
  expect_input_error([] { run_on(disk, {0.0, 0.0}, "AUGLAG_EQ", "GN_DIRECT_L"); }, "local_algorithm",
                     {"GN_DIRECT_L", "use AUGLAG"});
  EXPECT_NO_THROW(run_on(rosenbrock, {0.0, 0.0}, "AUGLAG_EQ", "GN_DIRECT_L"));  // no inequalities: fine
}

TEST(NloptDriverRefuses, AgsAboveItsDimensionLimit) {
  expect_input_error([] { run_on(SphereProblem(6, -1.0, 1.0), std::vector<double>(6, 0.0), "GN_AGS"); },
                     "problem dimension", {"= 6", "GN_AGS handles at most 5 variables", "GN_ISRES"});
  expect_input_error([] { run_on(SphereProblem(6, -1.0, 1.0), std::vector<double>(6, 0.0), "AUGLAG", "GN_AGS"); },
                     "problem dimension", {"GN_AGS"});
}

// The unit disk, stated `copies` times.
class RepeatedDiskProblem : public SmoothProblem {
 public:
  explicit RepeatedDiskProblem(std::size_t copies) : copies_(copies) {}
  std::size_t dimension() const override { return 2; }
  std::vector<double> lower_bounds() const override { return disk.lower_bounds(); }
  std::vector<double> upper_bounds() const override { return disk.upper_bounds(); }
  std::size_t inequality_count() const override { return copies_; }
  std::string inequality_name(std::size_t) const override { return "unit disk"; }
  double objective(std::span<const double> x, std::span<double> grad) const override { return disk.objective(x, grad); }
  double inequality(std::size_t, std::span<const double> x, std::span<double> grad) const override {
    return disk.inequality(0, x, grad);
  }

 private:
  std::size_t copies_;
};

TEST(NloptDriverRefuses, AgsAboveItsConstraintLimit) {
  expect_input_error([] { run_on(RepeatedDiskProblem(11), {0.0, 0.0}, "GN_AGS"); }, "inequality count",
                     {"= 11", "at most 10"});
  NloptSettings settings;
  settings.algorithm = "GN_AGS";
  settings.max_evaluations = 3000;
  const DriverResult ten = run_nlopt(RepeatedDiskProblem(10), std::vector<double>{0.0, 0.0}, settings);
  EXPECT_NEAR(ten.objective, DiskProblem::optimum, 1e-2);
}

TEST(NloptDriverRefuses, AStartOutsideTheBox) {
  expect_input_error([] { run_on(disk, {0.0, 1.8}, "LD_SLSQP"); }, "x0[1]", {"1.8", "[-1.3, 1.7]"});
  expect_input_error([] { run_on(disk, {std::nan(""), 0.0}, "LD_SLSQP"); }, "x0[0]", {"finite"});
  expect_input_error([] { run_on(disk, {0.0}, "LD_SLSQP"); }, "x0", {"1 values", "one value per variable (2)"});
}

TEST(NloptDriverRefuses, AnInvertedBox) {
  expect_input_error([] { run_on(DiskProblem({1.0, -1.0}, {0.5, 1.0}), {0.7, 0.0}, "LD_SLSQP"); }, "bounds[0]",
                     {"lower <= upper"});
}

TEST(NloptDriverRefuses, InfiniteBoundsForGlobalAlgorithms) {
  const double inf = std::numeric_limits<double>::infinity();
  const SphereProblem unbounded(2, -1.0, inf);
  for (const std::string algorithm : {"GN_DIRECT_L", "GN_CRS2_LM", "GN_ISRES", "GN_MLSL_LDS", "GN_AGS"}) {
    expect_input_error([&] { run_on(unbounded, {0.0, 0.0}, algorithm); }, "bounds[0]",
                       {algorithm + " is a global algorithm", "finite", "LD_SLSQP"});
  }
  // A global subsidiary needs the finite box too.
  expect_input_error([&] { run_on(unbounded, {0.0, 0.0}, "AUGLAG", "GN_ISRES"); }, "bounds[0]", {"GN_ISRES"});
}

TEST(NloptDriverRefuses, SettingsOutsideTheirRange) {
  NloptSettings settings;
  settings.algorithm = "LD_SLSQP";
  const auto run_with = [&](NloptSettings s) { run_nlopt(disk, std::vector<double>{0.0, 0.0}, s); };
  NloptSettings s = settings;
  s.max_evaluations = 0;
  expect_input_error([&] { run_with(s); }, "max_evaluations", {"from 1"});
  s = settings;
  s.max_time_s = 0.0;
  expect_input_error([&] { run_with(s); }, "max_time_s", {"> 0"});
  s = settings;
  s.xtol_rel = std::nan("");
  expect_input_error([&] { run_with(s); }, "xtol_rel", {">= 0"});
  s = settings;
  s.ftol_rel = -1.0;
  expect_input_error([&] { run_with(s); }, "ftol_rel", {">= 0"});
  s = settings;
  s.constraint_tolerance = -1e-9;
  expect_input_error([&] { run_with(s); }, "constraint_tolerance", {">= 0"});
  s = settings;
  s.subproblem_evaluations = s.max_evaluations + 1;
  expect_input_error([&] { run_with(s); }, "subproblem_evaluations", {"at most max_evaluations"});
}

// --- names and translations ---------------------------------------------------------------------

TEST(NloptDriver, AcceptsTheDocumentedAlgorithmNames) {
  const std::vector<std::string> names = nlopt_algorithm_names();
  for (const std::string expected : {"GN_DIRECT_L", "GN_CRS2_LM", "GN_ISRES", "GN_MLSL_LDS", "GN_AGS", "LD_SLSQP",
                                     "LN_COBYLA", "AUGLAG", "AUGLAG_EQ"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
    EXPECT_TRUE(is_nlopt_algorithm(expected)) << expected;
  }
  for (const std::string& name : names) EXPECT_TRUE(is_nlopt_algorithm(name));
  EXPECT_FALSE(is_nlopt_algorithm("GN_FOO"));
  EXPECT_FALSE(is_nlopt_algorithm(""));
  EXPECT_FALSE(is_nlopt_algorithm("ld_slsqp"));
}

TEST(NloptDriver, TranslatesEveryNloptResult) {
  const std::pair<int, Termination> all[] = {
      {nlopt::SUCCESS, Termination::converged},
      {nlopt::STOPVAL_REACHED, Termination::converged},
      {nlopt::FTOL_REACHED, Termination::converged},
      {nlopt::XTOL_REACHED, Termination::converged},
      {nlopt::MAXEVAL_REACHED, Termination::evaluation_limit},
      {nlopt::MAXTIME_REACHED, Termination::time_limit},
      {nlopt::FAILURE, Termination::failure},
      {nlopt::INVALID_ARGS, Termination::invalid_problem},
      {nlopt::OUT_OF_MEMORY, Termination::failure},
      {nlopt::ROUNDOFF_LIMITED, Termination::roundoff_limited},
      {nlopt::FORCED_STOP, Termination::callback_error},
  };
  expect_every_code_in_own_words(all, describe_nlopt_result, 42);
}

}  // namespace
}  // namespace qbal

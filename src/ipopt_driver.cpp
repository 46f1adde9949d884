#include "qbal/ipopt_driver.hpp"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <climits>
#include <string>
#include <type_traits>
#include <vector>

#include "qbal/errors.hpp"

namespace qbal {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// Ipopt treats any bound at or beyond +-1e19 (nlp_upper_bound_inf, nlp_lower_bound_inf) as absent.
constexpr Number ipopt_infinity = 1e19;

// The SmoothProblem as Ipopt's TNLP: g_j(x) = c_j(x) in (-inf, 0], a dense Jacobian, no Hessian
// (Ipopt approximates it). Every evaluation runs inside the guard and answers false once a
// callback has thrown; intermediate_callback then asks Ipopt to stop.
class SmoothProblemTnlp : public Ipopt::TNLP {
 public:
  SmoothProblemTnlp(const SmoothProblem& problem, const Box& box, std::span<const double> x0)
      : problem_(problem),
        box_(box),
        n_(static_cast<Index>(problem.dimension())),
        m_(static_cast<Index>(problem.inequality_count())),
        solution_(x0.begin(), x0.end()) {}

  const CallbackGuard& guard() const { return guard_; }
  std::size_t objective_evaluations() const { return objective_evaluations_; }
  const std::vector<double>& solution() const { return solution_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = n_;
    m = m_;
    nnz_jac_g = n_ * m_;
    nnz_h_lag = 0;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = std::max(box_.lower[static_cast<std::size_t>(i)], -ipopt_infinity);
      x_u[i] = std::min(box_.upper[static_cast<std::size_t>(i)], ipopt_infinity);
    }
    std::fill(g_l, g_l + m, -ipopt_infinity);
    std::fill(g_u, g_u + m, 0.0);
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index, bool init_lambda,
                          Number*) override {
    // Without warm_start_init_point Ipopt asks only for a primal start.
    if (!init_x || init_z || init_lambda) return false;
    std::copy(solution_.begin(), solution_.begin() + n, x);
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& obj_value) override {
    return guard_.run([&] {
      ++objective_evaluations_;
      obj_value = problem_.objective(point(x, n), {});
    });
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad_f) override {
    return guard_.run([&] {
      ++objective_evaluations_;
      problem_.objective(point(x, n), std::span<double>(grad_f, static_cast<std::size_t>(n)));
    });
  }

  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    return guard_.run([&] {
      for (Index j = 0; j < m; ++j) g[j] = problem_.inequality(static_cast<std::size_t>(j), point(x, n), {});
    });
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index m, Index, Index* iRow, Index* jCol, Number* values) override {
    if (values == nullptr) {  // structure only: dense, row by row
      for (Index j = 0; j < m; ++j) {
        for (Index i = 0; i < n; ++i) {
          iRow[j * n + i] = j;
          jCol[j * n + i] = i;
        }
      }
      return true;
    }
    return guard_.run([&] {
      for (Index j = 0; j < m; ++j) {
        problem_.inequality(static_cast<std::size_t>(j), point(x, n),
                            std::span<double>(values + j * n, static_cast<std::size_t>(n)));
      }
    });
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index, Number, Number, Number, Number, Number, Number, Number,
                             Number, Index, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    return !guard_.failed();
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    solution_.assign(x, x + n);
  }

 private:
  static std::span<const double> point(const Number* x, Index n) {
    return std::span<const double>(x, static_cast<std::size_t>(n));
  }

  const SmoothProblem& problem_;
  Box box_;
  Index n_;
  Index m_;
  std::vector<double> solution_;  // x0 until Ipopt hands over its final point
  CallbackGuard guard_;
  std::size_t objective_evaluations_ = 0;
};

void check_settings(const IpoptSettings& settings) {
  if (settings.max_iterations < 0) {
    throw InputError("max_iterations", std::to_string(settings.max_iterations), "an iteration limit >= 0");
  }
  require_positive("tolerance", settings.tolerance);
  require_positive("constraint_tolerance", settings.constraint_tolerance);
  require_positive("max_cpu_time_s", settings.max_cpu_time_s);
  if (!settings.limited_memory_hessian) {
    throw InputError("limited_memory_hessian", "false",
                     "true: a SmoothProblem has no second derivatives, so Ipopt must approximate the Hessian");
  }
  if (settings.print_level < 0 || settings.print_level > 12) {
    throw InputError("print_level", std::to_string(settings.print_level), "Ipopt's levels 0 (silent) to 12");
  }
}

void check_size(const SmoothProblem& problem) {
  const std::size_t n = problem.dimension();
  const std::size_t m = problem.inequality_count();
  // Ipopt indexes with int, the dense Jacobian included.
  if (n > static_cast<std::size_t>(INT_MAX) || (m > 0 && n * m / m != n) || n * m > static_cast<std::size_t>(INT_MAX)) {
    throw InputError("problem size", fmt::format("{} variables x {} inequalities", n, m),
                     fmt::format("a dense Jacobian of at most {} entries", INT_MAX));
  }
}

// Options are validated above, so Ipopt refusing one is a broken invariant.
template <class Value>
void set_option(Ipopt::OptionsList& options, const std::string& name, const Value& value) {
  bool accepted = false;
  if constexpr (std::is_same_v<Value, int>) {
    accepted = options.SetIntegerValue(name, value);
  } else if constexpr (std::is_same_v<Value, double>) {
    accepted = options.SetNumericValue(name, value);
  } else {
    accepted = options.SetStringValue(name, value);
  }
  if (!accepted) throw InternalError("Ipopt refused its option " + name);
}

}  // namespace

NativeStatus describe_ipopt_status(int status) {
  switch (status) {
    case Ipopt::Solve_Succeeded: return {Termination::converged, "optimal solution found"};
    case Ipopt::Solved_To_Acceptable_Level:
      return {Termination::converged, "solved to the acceptable (looser) tolerances"};
    case Ipopt::Infeasible_Problem_Detected:
      return {Termination::infeasible, "Ipopt converged to a point of locally minimal infeasibility"};
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return {Termination::roundoff_limited, "the search direction became too small to make progress"};
    case Ipopt::Diverging_Iterates: return {Termination::failure, "the iterates diverged"};
    case Ipopt::User_Requested_Stop:
      return {Termination::callback_error, "stopped on request because a callback failed"};
    case Ipopt::Feasible_Point_Found:
      return {Termination::failure, "a feasible point was found, not known to be optimal"};
    case Ipopt::Maximum_Iterations_Exceeded:
      return {Termination::evaluation_limit, "stopped after the maximum number of iterations"};
    case Ipopt::Restoration_Failed:
      return {Termination::failure, "the restoration phase failed (the problem may be locally infeasible)"};
    case Ipopt::Error_In_Step_Computation: return {Termination::failure, "error in the step computation"};
    case Ipopt::Maximum_CpuTime_Exceeded: return {Termination::time_limit, "stopped after the maximum CPU time (so the point depends on the machine's speed: the same seed may not reproduce it)"};
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return {Termination::invalid_problem, "not enough degrees of freedom (too many equality constraints)"};
    case Ipopt::Invalid_Problem_Definition: return {Termination::invalid_problem, "invalid problem definition"};
    case Ipopt::Invalid_Option: return {Termination::invalid_problem, "an Ipopt option was invalid"};
    case Ipopt::Invalid_Number_Detected:
      return {Termination::failure, "a callback returned a non-finite number (NaN or infinity)"};
    case Ipopt::Unrecoverable_Exception: return {Termination::failure, "Ipopt raised an unrecoverable exception"};
    case Ipopt::NonIpopt_Exception_Thrown: return {Termination::failure, "an exception foreign to Ipopt was thrown"};
    case Ipopt::Insufficient_Memory: return {Termination::failure, "Ipopt ran out of memory"};
    case Ipopt::Internal_Error: return {Termination::failure, "Ipopt internal error"};
    default: return {Termination::failure, fmt::format("unknown Ipopt return status {}", status)};
  }
}

DriverResult run_ipopt(const SmoothProblem& problem, std::span<const double> x0, const IpoptSettings& settings) {
  check_settings(settings);
  const Box box = checked_box(problem, x0);
  check_size(problem);

  // A fresh application per run: Ipopt keeps options and journals in it, so runs do not share state.
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication();
  Ipopt::OptionsList& options = *app->Options();
  set_option(options, "sb", std::string("yes"));  // no banner
  set_option(options, "print_level", settings.print_level);
  set_option(options, "hessian_approximation", std::string("limited-memory"));
  set_option(options, "tol", settings.tolerance);
  set_option(options, "constr_viol_tol", settings.constraint_tolerance);
  // Ipopt relaxes every bound by 1e-8 relative before it starts and then converges to the relaxed
  // problem, so its "optimal" point would violate c_j <= 0 by about 1e-8 (coin-or/Ipopt#619).
  set_option(options, "bound_relax_factor", 0.0);
  // Without this an "acceptable" stop may leave constraints violated by up to 1e-2.
  set_option(options, "acceptable_constr_viol_tol", settings.constraint_tolerance);
  set_option(options, "max_iter", settings.max_iterations);
  set_option(options, "max_cpu_time", settings.max_cpu_time_s);

  // Initialize("") skips the ipopt.opt file Ipopt would otherwise read from the working directory.
  Ipopt::ApplicationReturnStatus status = app->Initialize("");
  Ipopt::SmartPtr<SmoothProblemTnlp> tnlp = new SmoothProblemTnlp(problem, box, x0);
  if (status == Ipopt::Solve_Succeeded) status = app->OptimizeTNLP(tnlp);
  tnlp->guard().rethrow_if_failed();

  NativeStatus words = describe_ipopt_status(status);
  DriverResult result;
  result.x = tnlp->solution();
  result.termination = words.termination;
  result.solver = "ipopt";
  result.native_code = static_cast<int>(status);
  result.message = std::move(words.message);
  result.evaluations = tnlp->objective_evaluations();
  assess_returned_point(problem, box, settings.constraint_tolerance, result);
  return result;
}

}  // namespace qbal

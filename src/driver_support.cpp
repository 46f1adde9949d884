#include "qbal/driver_support.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "qbal/errors.hpp"

namespace qbal {

Box checked_box(const SmoothProblem& problem, std::span<const double> x0) {
  const std::size_t n = problem.dimension();
  if (n == 0) throw InputError("problem dimension", "0", "a problem needs at least one variable");
  Box box{problem.lower_bounds(), problem.upper_bounds()};
  if (box.lower.size() != n || box.upper.size() != n) {
    throw InputError("problem bounds", fmt::format("{} lower and {} upper", box.lower.size(), box.upper.size()),
                     fmt::format("one lower and one upper bound per variable ({})", n));
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isnan(box.lower[i]) || std::isnan(box.upper[i]) || box.lower[i] > box.upper[i]) {
      throw InputError(fmt::format("bounds[{}]", i), fmt::format("[{}, {}]", box.lower[i], box.upper[i]),
                       "lower <= upper, neither NaN");
    }
  }
  if (x0.size() != n) {
    throw InputError("x0", fmt::format("{} values", x0.size()), fmt::format("one value per variable ({})", n));
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(x0[i]) || x0[i] < box.lower[i] || x0[i] > box.upper[i]) {
      throw InputError(fmt::format("x0[{}]", i), x0[i],
                       fmt::format("a finite value inside the box [{}, {}] of variable {}", box.lower[i],
                                   box.upper[i], i));
    }
  }
  return box;
}

void require_positive(std::string_view field, double value) {
  if (!(std::isfinite(value) && value > 0.0)) throw InputError(std::string(field), value, "a finite number > 0");
}

void require_non_negative(std::string_view field, double value) {
  if (!(std::isfinite(value) && value >= 0.0)) throw InputError(std::string(field), value, "a finite number >= 0");
}

void CallbackGuard::rethrow_if_failed() const {
  if (error_) std::rethrow_exception(error_);
}

namespace {

bool inside(const Box& box, std::span<const double> x) {
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!(x[i] >= box.lower[i] && x[i] <= box.upper[i])) return false;
  }
  return true;
}

// Records why the returned point is not usable. An ending that promised a point (convergence,
// roundoff, a limit) but delivered an infeasible or broken one becomes `promise_broken`: a global
// algorithm always stops at a limit, and what matters then is that it found no feasible point.
// The native words stay in front of the reason.
void reject(DriverResult& result, Termination promise_broken, const std::string& reason) {
  result.usable = false;
  switch (result.termination) {
    case Termination::invalid_problem: return;  // x is only the start point
    case Termination::converged:
    case Termination::roundoff_limited:
    case Termination::evaluation_limit:
    case Termination::time_limit:
      result.termination = promise_broken;
      break;
    case Termination::infeasible:
    case Termination::callback_error:
    case Termination::failure:
      break;
  }
  result.message += "; " + reason;
}

}  // namespace

void assess_returned_point(const SmoothProblem& problem, const Box& box, double tolerance, DriverResult& result) {
  const std::span<const double> x = result.x;
  if (!std::all_of(x.begin(), x.end(), [](double v) { return std::isfinite(v); })) {
    // Evaluating the problem at a NaN point would only spread the NaN: report it instead.
    result.objective = std::numeric_limits<double>::quiet_NaN();
    result.max_violation = std::numeric_limits<double>::infinity();
    reject(result, Termination::failure, "the returned point is not finite");
    return;
  }

  result.objective = problem.objective(x, {});
  double worst = 0.0;
  std::size_t worst_index = 0;
  for (std::size_t j = 0; j < problem.inequality_count(); ++j) {
    const double c = problem.inequality(j, x, {});
    // A NaN constraint value must count as violated, which std::max(0.0, NaN) would hide.
    const double violation = std::isnan(c) ? std::numeric_limits<double>::infinity() : std::max(0.0, c);
    if (violation > worst) {
      worst = violation;
      worst_index = j;
    }
  }
  result.max_violation = worst;
  result.usable = result.termination != Termination::invalid_problem;

  if (!std::isfinite(result.objective)) {
    reject(result, Termination::failure, "the objective at the returned point is not finite");
  } else if (!inside(box, x)) {
    reject(result, Termination::failure, "the returned point lies outside the box");
  } else if (worst > tolerance) {
    reject(result, Termination::infeasible,
           fmt::format("the returned point violates {} by {} (tolerance {})", problem.inequality_name(worst_index),
                       worst, tolerance));
  }
}

}  // namespace qbal

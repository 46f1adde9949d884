#pragma once
// What the two solver drivers (nlopt_driver.hpp, ipopt_driver.hpp) share, so that they check input
// and judge their answers the same way: the box and start point check, the guard that keeps a
// callback exception away from the solver's C code, and the assessment of the returned point.
#include <cstddef>
#include <exception>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "qbal/smooth_problem.hpp"
#include "qbal/solver_result.hpp"

namespace qbal {

// A native return code translated: how the run ended, and the code in words.
struct NativeStatus {
  Termination termination = Termination::failure;
  std::string message;
};

struct Box {
  std::vector<double> lower;
  std::vector<double> upper;
};

// The problem's box, checked (one bound pair per variable, no NaN, lower <= upper), with x0 checked
// against it (one finite value per variable, inside the box). Throws InputError naming the entry.
Box checked_box(const SmoothProblem& problem, std::span<const double> x0);

// InputError naming `field` unless value is finite and > 0 (strictly) or >= 0.
void require_positive(std::string_view field, double value);
void require_non_negative(std::string_view field, double value);

// Runs user callbacks for a solver that must not see C++ exceptions: the first exception is kept,
// every later call is skipped (some solvers keep evaluating after being told to stop), and the
// driver rethrows it once the solver has returned.
class CallbackGuard {
 public:
  // Calls evaluate() unless an earlier call failed; false when it threw or an earlier call failed.
  template <class Evaluate>
  bool run(Evaluate&& evaluate) noexcept {
    if (error_) return false;
    try {
      evaluate();
      return true;
    } catch (...) {
      error_ = std::current_exception();
      return false;
    }
  }
  bool failed() const noexcept { return static_cast<bool>(error_); }
  void rethrow_if_failed() const;

 private:
  std::exception_ptr error_;
};

// Judges result.x (already set): fills objective and max_violation by evaluating the problem
// there, and sets usable (finite x and objective, inside the box, max_violation <= tolerance; never
// for an invalid_problem run, whose x is only the start point). When the point fails, the message
// says why after the native words, and an ending that promised a point (converged, roundoff or a
// limit) becomes infeasible (an inequality violated beyond tolerance) or failure (not finite,
// outside the box).
void assess_returned_point(const SmoothProblem& problem, const Box& box, double tolerance, DriverResult& result);

}  // namespace qbal

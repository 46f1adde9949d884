#pragma once
// What one solver driver run returns (nlopt_driver.hpp, ipopt_driver.hpp), before the pipeline
// (optimizer.hpp) turns runs into a Summary. Native return codes are always translated to words.
#include <cstddef>
#include <string>
#include <vector>

namespace qbal {

enum class Termination {
  converged,           // a tolerance was met at a point the solver believes optimal
  roundoff_limited,    // stopped by rounding; the point may still be usable (then flagged)
  evaluation_limit,    // max evaluations or iterations reached
  time_limit,          // max wall time reached
  infeasible,          // the solver reports it found no feasible point
  invalid_problem,     // the problem or settings were refused (bounds, capabilities, arguments)
  callback_error,      // our own callback threw; the exception is rethrown after the solver stopped
  failure,             // any other solver failure
};
std::string_view to_string(Termination termination);

struct DriverResult {
  std::vector<double> x;         // best point found (size of the problem's dimension)
  double objective = 0.0;        // f(x)
  double max_violation = 0.0;    // max_j max(0, c_j(x))
  Termination termination = Termination::failure;
  bool usable = false;           // x is a point worth polishing or reporting
  std::string solver;            // e.g. "GN_DIRECT_L", "LD_SLSQP", "ipopt"
  int native_code = 0;           // nlopt::result or Ipopt::ApplicationReturnStatus as an int
  std::string message;           // native_code in words
  std::size_t evaluations = 0;   // objective evaluations
};

}  // namespace qbal

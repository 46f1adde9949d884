#pragma once
// Runs one NLopt algorithm on a SmoothProblem. Capabilities (bounds, inequality constraints,
// gradients, a required local optimizer, dimension limits, compiled in) are checked before the run
// and refused with an InputError that says what would work instead. Every nlopt::result is
// translated to words. Callback exceptions are caught, the run is force-stopped, and the exception
// is rethrown after NLopt returns.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "qbal/smooth_problem.hpp"
#include "qbal/solver_result.hpp"

namespace qbal {

struct NloptSettings {
  std::string algorithm;        // e.g. "GN_DIRECT_L", "LD_SLSQP", "GN_MLSL_LDS", "AUGLAG"
  std::string local_algorithm;  // for GN_MLSL*, AUGLAG*: e.g. "LD_SLSQP"; empty: the driver's choice
  std::uint64_t seed = 1;       // nlopt::srand before stochastic algorithms
  std::size_t max_evaluations = 20000;
  double max_time_s = 10.0;
  double xtol_rel = 1e-10;
  double ftol_rel = 1e-12;
  double constraint_tolerance = 1e-10;  // per inequality
};

// Names the driver accepts as NloptSettings::algorithm, e.g. for --help and error messages.
std::vector<std::string> nlopt_algorithm_names();
bool is_nlopt_algorithm(std::string_view name);

// Throws InputError for an unknown or unsuitable algorithm (with the reason), or an x0 outside the box.
DriverResult run_nlopt(const SmoothProblem& problem, std::span<const double> x0, const NloptSettings& settings);

}  // namespace qbal

#pragma once
// Runs one NLopt algorithm on a SmoothProblem. Capabilities (bounds, inequality constraints,
// gradients, a required local optimizer, dimension limits) are checked before the run
// and refused with an InputError that says what would work instead. Every nlopt::result is
// translated to words. Callback exceptions are caught, the run is force-stopped, and the exception
// is rethrown after NLopt returns.
//
// Algorithms: globals GN_DIRECT_L, GN_CRS2_LM, GN_ISRES, GN_MLSL_LDS (with a local), GN_AGS; locals
// LD_SLSQP, LN_COBYLA; wrappers AUGLAG, AUGLAG_EQ (with a subsidiary). COBYLA, SLSQP, ISRES and
// AGS take inequality constraints natively; DIRECT_L, CRS2 and MLSL do not, so on a constrained
// problem they run inside AUGLAG automatically (DriverResult::solver then reads e.g. "AUGLAG(GN_DIRECT_L)" or
// "AUGLAG(GN_MLSL_LDS(LD_SLSQP))"). The random generator is seeded before every run, so the same
// input gives the same result; it is NLopt's global generator, so concurrent runs in several
// threads are not reproducible.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "qbal/driver_support.hpp"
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
  double constraint_tolerance = 1e-10;  // per inequality; also the largest violation of a usable result
  // Evaluations allowed to each AUGLAG subproblem (one run of the subsidiary between multiplier
  // updates) when the subsidiary is global and the problem has inequalities: a global algorithm
  // never stops by itself. 0: max_evaluations / 10, which leaves room for several updates.
  std::size_t subproblem_evaluations = 0;
};

// Names the driver accepts as NloptSettings::algorithm, e.g. for --help and error messages.
std::vector<std::string> nlopt_algorithm_names();
bool is_nlopt_algorithm(std::string_view name);
// A global search among them (GN_DIRECT_L, GN_CRS2_LM, ...); false for local ones, wrappers and unknown names.
bool is_global_nlopt_algorithm(std::string_view name);

// An nlopt::result (as an int) in words, e.g. for DriverResult::message; unknown codes are failures.
NativeStatus describe_nlopt_result(int code);

// Throws InputError for an unknown or unsuitable algorithm (with the reason), or an x0 outside the box.
// DriverResult::evaluations counts the objective evaluations NLopt asked for (not the driver's own
// evaluation at the returned x).
DriverResult run_nlopt(const SmoothProblem& problem, std::span<const double> x0, const NloptSettings& settings);

}  // namespace qbal

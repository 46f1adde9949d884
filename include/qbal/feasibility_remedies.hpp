#pragma once
// What would make an infeasible optimum feasible. Raising q_max to the least peak always does;
// the report also moves each constraint that holds the optimum where it is (an active bound of a
// free element's range, or the perigee limit) until the least peak reaches q_max. The box is
// widened, not the element fixed: the least peak of a wider box can only fall as the bound moves
// (up to the solvers' tolerance), so the first widening that is feasible on a scan, bisected
// against the last one that is not, is where the problem turns feasible.
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "qbal/optimizer.hpp"
#include "qbal/problem.hpp"

namespace qbal {

// The scan from the active limit to the far end of its search, then the bisection of the bracket
// it finds: at most scan_steps + bisections optimizations per limit.
inline constexpr std::size_t remedy_scan_steps = 16;
inline constexpr std::size_t remedy_bisections = 20;
inline constexpr std::size_t remedy_most_optimizations = remedy_scan_steps + remedy_bisections;

struct LimitRemedy {
  ConstraintReport constraint;  // the active limit, as reported at the optimum (edge units)
  // The far end of the search (edge units): e up to 0.999, a down to the smallest semi-major axis
  // that can meet the perigee limit or up to 1e9 km, i to 0 or 180 deg, a partial turn of h or g
  // widened to a full one, the perigee altitude down to 0 km.
  double searched_to = 0.0;
  bool searched = false;        // false when not asked to search (RemedyOptions::search), or with no room
  bool no_room = false;         // the limit is already at searched_to: moving it cannot help
  // The limit at which the least peak reaches q_max (edge units; on the feasible side of the
  // bisection), or empty when no limit up to searched_to makes the problem feasible.
  std::optional<double> feasible_at;
  std::optional<double> least_peak_there_C_kg;  // the least peak of the box with the limit moved there
  std::size_t optimizations = 0;
  // Why the search stopped early (a widened box refused or failed), else empty; a feasible value
  // found before the stop stays in feasible_at.
  std::string stopped;
};

struct FeasibilityRemedies {
  double q_max_needed_C_kg = 0.0;  // the least peak: any q_max at least this makes the optimum feasible
  std::vector<LimitRemedy> limits; // one per active element bound and active perigee limit, in report order
};

struct RemedyOptions {
  // Search each limit (up to remedy_most_optimizations optimizations each), or only list them with
  // their search ends (a charge-profile objective takes seconds per optimization).
  bool search = true;
  OptimizeOptions optimize;  // every optimization of the search runs with these: the same seed, the same remedies
  // Called before each optimization of the search, with the limit, how many it has run and its most.
  std::function<void(const ConstraintReport& limit, std::size_t done, std::size_t most)> on_optimization;
};

// For a usable, infeasible `optimum` of `problem`: the remedies. Empty for a feasible or unusable
// optimum.
std::optional<FeasibilityRemedies> feasibility_remedies(const Problem& problem, const Summary& optimum,
                                                        const RemedyOptions& options = {});

}  // namespace qbal

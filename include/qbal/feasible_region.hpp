#pragma once
// The feasible region along one orbit element: the intervals of its range in which the problem's
// objective peak charge is within q_max (and the perigee above its limit), the other elements held
// at the reference point (feasible_map.hpp). Boundaries are bracketed on a scan and then root-found
// on the continuous feasibility margin with TOMS 748, not read off the scan; a feasible stretch
// narrower than the scan spacing can be missed, so refine the scan when intervals look suspicious.
#include <array>
#include <cstddef>
#include <string_view>
#include <vector>

#include "qbal/feasible_map.hpp"
#include "qbal/problem.hpp"

namespace qbal {

// What ends a feasible interval.
enum class BoundaryKind {
  range_end,      // the end of the element's range in the problem
  charge_limit,   // the objective's peak charge reaches q_max
  perigee_limit,  // the perigee reaches the problem's minimum altitude
  undefined,      // a place where the charge is undefined (e = 0, i = 0 or 180 deg, no authority)
};
// "range_end", "charge_limit", "perigee_limit", "undefined".
std::string_view to_string(BoundaryKind kind);

struct RegionBoundary {
  double value = 0.0;  // SI; on the feasible side of the root
  BoundaryKind kind = BoundaryKind::range_end;
};

struct FeasibleInterval {
  RegionBoundary lo;
  RegionBoundary hi;
};

struct RegionOptions {
  std::size_t scan_points = 2001;     // equally spaced, ends included; at least 2
  double relative_tolerance = 1e-12;  // of each root-found boundary, relative to its value
};

struct FeasibleRegion {
  Element element = Element::e;
  ElementRange range;                              // the scanned range (SI)
  std::array<double, element_count> reference{};  // the other elements (SI)
  std::vector<FeasibleInterval> intervals;         // increasing, disjoint; empty when nowhere feasible
};

// Throws InputError when `element` is fixed in the problem and `range` is not given as a
// non-empty range, for an invalid range (see validate(MapAxis)), fewer than 2 scan points, or a
// tolerance outside (0, 1e-3].
FeasibleRegion feasible_region(const Problem& problem, Element element, const RegionOptions& options = {});
FeasibleRegion feasible_region(const Problem& problem, Element element, const ElementRange& range,
                               const RegionOptions& options = {});

}  // namespace qbal

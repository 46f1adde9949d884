#include "qbal/feasible_region.hpp"

#include <boost/math/tools/toms748_solve.hpp>
#include <cmath>
#include <cstdint>
#include <fmt/format.h>
#include <limits>
#include <numeric>

#include "qbal/errors.hpp"

namespace qbal {

std::string_view to_string(BoundaryKind kind) {
  switch (kind) {
    case BoundaryKind::range_end: return "range_end";
    case BoundaryKind::charge_limit: return "charge_limit";
    case BoundaryKind::perigee_limit: return "perigee_limit";
    case BoundaryKind::undefined: return "undefined";
  }
  throw InternalError("unknown BoundaryKind value");
}

namespace {

// TOMS 748 converges in a handful of iterations on these smooth margins; the cap only guards
// against a root at exactly 0, where a relative tolerance cannot be met.
constexpr std::uintmax_t max_root_iterations = 200;

class RegionScanner {
 public:
  RegionScanner(const Problem& problem, Element element, const ElementRange& range, double tolerance)
      : problem_(problem),
        index_(static_cast<std::size_t>(element)),
        range_(range),
        tolerance_(tolerance),
        reference_(reference_point(problem)) {}

  const std::array<double, element_count>& reference() const { return reference_; }

  PointFeasibility evaluate(double value) const {
    std::array<double, element_count> x = reference_;
    x[index_] = value;
    return point_feasibility(problem_, orbit_at(x));
  }
  double margin(double value) const { return evaluate(value).margin; }

  // The boundary between a feasible value and an infeasible one, on the feasible side.
  RegionBoundary boundary(double feasible, double feasible_margin, double infeasible, double infeasible_margin) const {
    // An undefined end (margin +inf) cannot be interpolated: bisect toward it until the margin is
    // finite, or until it is clear that the interval reaches the undefined place itself.
    const double floor = tolerance_ * (range_.hi - range_.lo);
    while (!std::isfinite(infeasible_margin)) {
      if (std::abs(infeasible - feasible) <= floor) return {feasible, BoundaryKind::undefined};
      const double mid = std::midpoint(feasible, infeasible);
      const double m = margin(mid);
      if (m <= 0.0) {
        feasible = mid;
        feasible_margin = m;
      } else {
        infeasible = mid;
        infeasible_margin = m;
      }
    }
    double root = feasible;
    if (feasible_margin < 0.0) {
      const bool ascending = feasible < infeasible;
      const double lo = ascending ? feasible : infeasible, hi = ascending ? infeasible : feasible;
      std::uintmax_t iterations = max_root_iterations;
      const auto close_enough = [this](double a, double b) {
        return std::abs(b - a) <= tolerance_ * std::max(std::abs(a), std::abs(b));
      };
      const auto [a, b] = boost::math::tools::toms748_solve([this](double v) { return margin(v); }, lo, hi,
                                                            ascending ? feasible_margin : infeasible_margin,
                                                            ascending ? infeasible_margin : feasible_margin,
                                                            close_enough, iterations);
      // The final bracket keeps the signs of its ends: the feasible side is the one we came from.
      root = ascending ? a : b;
      PointFeasibility at = evaluate(root);
      if (at.margin > 0.0) {  // the other end was an exact zero
        root = ascending ? b : a;
        at = evaluate(root);
      }
      return {root, active_limit(at, root)};
    }
    return {root, active_limit(evaluate(root), root)};
  }

 private:
  BoundaryKind active_limit(const PointFeasibility& point, double value) const {
    std::array<double, element_count> x = reference_;
    x[index_] = value;
    const double shortfall = perigee_shortfall(problem_, orbit_at(x));
    const std::optional<double> peak = point.objective_peak_C_kg;
    if (!peak) return BoundaryKind::undefined;
    return shortfall >= *peak / problem_.constraints.q_max_C_kg - 1.0 ? BoundaryKind::perigee_limit
                                                                     : BoundaryKind::charge_limit;
  }

  const Problem& problem_;
  std::size_t index_;
  ElementRange range_;
  double tolerance_;
  std::array<double, element_count> reference_;
};

}  // namespace

FeasibleRegion feasible_region(const Problem& problem, Element element, const RegionOptions& options) {
  return feasible_region(problem, element, problem.range(element), options);
}

FeasibleRegion feasible_region(const Problem& problem, Element element, const ElementRange& range,
                               const RegionOptions& options) {
  const MapAxis scan{element, range, options.scan_points};
  validate(scan, "vary");
  if (!(options.relative_tolerance > 0.0 && options.relative_tolerance <= 1e-3))
    throw InputError("relative_tolerance", options.relative_tolerance, "a tolerance in (0, 1e-3]");
  validate(problem);

  const RegionScanner scanner(problem, element, range, options.relative_tolerance);
  FeasibleRegion region{element, range, scanner.reference(), {}};
  std::vector<double> margins(scan.count);
  for (std::size_t k = 0; k < scan.count; ++k) margins[k] = scanner.margin(scan.value(k));
  const auto feasible = [&](std::size_t k) { return margins[k] <= 0.0; };

  for (std::size_t k = 0; k < scan.count; ++k) {
    if (!feasible(k) || (k > 0 && feasible(k - 1))) continue;
    FeasibleInterval interval;
    interval.lo = k == 0 ? RegionBoundary{range.lo, BoundaryKind::range_end}
                         : scanner.boundary(scan.value(k), margins[k], scan.value(k - 1), margins[k - 1]);
    std::size_t last = k;
    while (last + 1 < scan.count && feasible(last + 1)) ++last;
    interval.hi = last + 1 == scan.count
                      ? RegionBoundary{range.hi, BoundaryKind::range_end}
                      : scanner.boundary(scan.value(last), margins[last], scan.value(last + 1), margins[last + 1]);
    region.intervals.push_back(interval);
    k = last;
  }
  return region;
}

}  // namespace qbal

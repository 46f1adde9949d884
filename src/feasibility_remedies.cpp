#include "qbal/feasibility_remedies.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numeric>
#include <vector>

#include "qbal/errors.hpp"
#include "qbal/limits_study.hpp"

namespace qbal {

namespace {

// One limit to move: how the problem changes with it (SI), its present value and the far end of
// its search (SI), and whether the scan is geometric (a, whose domain spans nine decades).
struct Knob {
  std::function<void(Problem&, double)> apply;
  double from_si = 0.0;
  double to_si = 0.0;
  bool geometric = false;
  std::optional<Element> element;  // empty for the perigee limit, whose edge unit is km of altitude
};

// The search end of a partial turn of h or g widened to a full one: 360 deg from the other end, as
// the range check measures it in degrees (lo + 2 pi can convert to 360.00000000000006 deg).
double full_turn_end_si(Element element, double other_end_si, bool upper) {
  const double sign = upper ? 1.0 : -1.0;
  double end = other_end_si + sign * units::two_pi;
  const auto span_deg = [&](double x) { return std::abs(to_edge_units(element, x) - to_edge_units(element, other_end_si)); };
  while (span_deg(end) > 360.0) end = std::nextafter(end, other_end_si);
  return end;
}

Knob element_knob(const Problem& problem, Element element, bool upper) {
  const ElementRange r = problem.range(element);
  Knob knob;
  knob.element = element;
  knob.from_si = upper ? r.hi : r.lo;
  knob.apply = [element, upper](Problem& p, double value) {
    (upper ? p.range(element).hi : p.range(element).lo) = value;
  };
  double end = 0.0;
  switch (element) {
    case Element::a:
      // Below r_p,min / (1 - e_lo) no orbit of the box meets the perigee limit.
      end = upper ? from_edge_units(element, element_info(element).domain.max)
                  : perigee_radius_min_m(problem) / (1.0 - problem.range(Element::e).lo);
      knob.geometric = true;
      break;
    case Element::e: end = upper ? 0.999 : 0.0; break;  // 0.999: closed orbits whose laws stay finite
    case Element::i: end = upper ? units::pi : 0.0; break;
    case Element::h:
    case Element::g: end = full_turn_end_si(element, upper ? r.lo : r.hi, upper); break;
  }
  // Outward only: a limit already beyond the end (e_max above 0.999) has no room to move.
  knob.to_si = upper ? std::max(knob.from_si, end) : std::min(knob.from_si, end);
  return knob;
}

Knob knob_of(const Problem& problem, const ConstraintReport& limit) {
  if (limit.kind == ConstraintKind::perigee_altitude_min)
    return {[](Problem& p, double value) { p.constraints.perigee_altitude_min_m = value; },
            problem.constraints.perigee_altitude_min_m, 0.0, false, std::nullopt};
  if (!limit.element || limit.kind == ConstraintKind::q_max)
    throw InternalError("a remedy asked of a limit that bounds no element and is not the perigee's");
  return element_knob(problem, *limit.element, limit.kind == ConstraintKind::element_max);
}

double edge_units_of(const Knob& knob, double si) {
  return knob.element ? to_edge_units(*knob.element, si) : units::m_to_km(si);
}

// The remedy_scan_steps + 1 values from the limit (the first, not run again) to the end of its
// search, both ends exact: the spacing of limits' element sweeps.
std::vector<double> scan_values(const Knob& knob) {
  return ValueSweep{knob.from_si, knob.to_si, remedy_scan_steps + 1, knob.geometric}.values();
}

class RemedySearch {
 public:
  RemedySearch(const Problem& problem, const RemedyOptions& options) : problem_(problem), options_(options) {}

  void search(const Knob& knob, LimitRemedy& out) const {
    double infeasible = knob.from_si;
    const std::vector<double> values = scan_values(knob);
    for (std::size_t k = 1; k < values.size(); ++k) {
      const double value = values[k];
      std::optional<std::optional<double>> peak = least_peak(knob, value, out);
      if (!peak) return;
      if (!feasible(*peak)) {
        infeasible = value;
        continue;
      }
      double feasible_value = value;
      for (std::size_t b = 0; b < remedy_bisections; ++b) {
        const double mid = knob.geometric ? std::sqrt(infeasible * feasible_value) : std::midpoint(infeasible, feasible_value);
        const std::optional<std::optional<double>> at_mid = least_peak(knob, mid, out);
        if (!at_mid) break;  // stopped: the feasible end of the bracket found so far stands
        if (feasible(*at_mid)) {
          feasible_value = mid;
          peak = at_mid;
        } else {
          infeasible = mid;
        }
      }
      out.feasible_at = edge_units_of(knob, feasible_value);
      out.least_peak_there_C_kg = *peak;
      return;
    }
  }

 private:
  // The least peak of the problem with the knob at `value` (empty when it has no usable optimum),
  // or nothing when the moved problem cannot be optimized (validate() refuses it, or the solver
  // fails on a box stretched to a domain's end): then `out.stopped` says why, and the optimum
  // already found is still reported.
  std::optional<std::optional<double>> least_peak(const Knob& knob, double value, LimitRemedy& out) const {
    Problem moved = problem_;
    knob.apply(moved, value);
    if (options_.on_optimization) options_.on_optimization(out.constraint, out.optimizations, remedy_most_optimizations);
    ++out.optimizations;
    try {
      return least_peak_C_kg(optimize(moved, options_.optimize));
    } catch (const std::exception& e) {
      out.stopped = fmt::format("at {} = {:.10g}: {}", out.constraint.name, edge_units_of(knob, value), e.what());
      return std::nullopt;
    }
  }

  bool feasible(const std::optional<double>& peak) const { return peak && *peak <= problem_.constraints.q_max_C_kg; }

  const Problem& problem_;
  const RemedyOptions& options_;
};

}  // namespace

std::optional<FeasibilityRemedies> feasibility_remedies(const Problem& problem, const Summary& optimum,
                                                        const RemedyOptions& options) {
  if (!optimum.usable || optimum.feasible) return std::nullopt;
  FeasibilityRemedies out;
  out.q_max_needed_C_kg = *optimum.objective_value.q_C_kg;
  const RemedySearch search(problem, options);
  for (const ConstraintReport& c : optimum.constraints) {
    if (!c.active || c.kind == ConstraintKind::q_max) continue;
    const Knob knob = knob_of(problem, c);
    // No room also where the move is below the scan's resolution: a bound a rounding short of its end.
    const bool no_room = std::abs(knob.to_si - knob.from_si) <= 1e-12 * std::max(std::abs(knob.from_si), 1.0);
    LimitRemedy remedy{c, edge_units_of(knob, knob.to_si), false, no_room, std::nullopt, std::nullopt, 0, {}};
    remedy.searched = options.search && !remedy.no_room;
    if (remedy.searched) search.search(knob, remedy);
    out.limits.push_back(std::move(remedy));
  }
  return out;
}

}  // namespace qbal

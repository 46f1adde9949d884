#include "qbal/shadow_peak.hpp"

#include <algorithm>
#include <cmath>

#include "qbal/eclipse.hpp"
#include "qbal/forces.hpp"
#include "qbal/lorentz_laws.hpp"
#include "qbal/srp_rates.hpp"
#include "qbal/units.hpp"

namespace qbal {

namespace {

// How many umbra and penumbra arcs the orbit has: the rates have a cusp where an arc opens or
// closes, and with none (shape 0) they are the sunlit law, which needs no eclipse located.
int shape_of(const EclipseGeometry& g) {
  int code = 0;
  for (const LightArc& arc : g.arcs()) code += arc.light == Illumination::umbra ? 1 : arc.light == Illumination::penumbra ? 16 : 0;
  return code;
}

double shortest_arc_rad(const EclipseGeometry& g) {
  double shortest = units::two_pi;
  for (const LightArc& arc : g.arcs()) shortest = std::min(shortest, arc.end_E_rad - arc.begin_E_rad);
  return shortest;
}

// Where the eclipse's shape changes between lo (of shape shape_lo) and hi (of another). At the
// change an arc of one side vanishes (an eclipse season's first day, an umbra opening inside a
// penumbra, two umbra arcs joining): its ends are two roots of a boundary polynomial about to meet,
// so its length squared falls to zero linearly in th (the roots of m + c (E - E*)^2 are
// 2 sqrt(-m / c) apart, m smooth in th). Secant steps on the shortest arc's squared length, on the
// side of the end with more arcs, reach the change in about 14 eclipse locations (both ends
// included) where bisection takes 30. Each step aims short of the predicted change by a margin, so
// that it lands on that side and feeds the next prediction: the margin is twice the last change of
// the prediction, grows fourfold after a step that lands past the change, and once it is down to
// 0.4 of the bracket's width the last step aims just past the change. Where the ends have as many
// arcs, or a third shape turns up, the shortest arc need not be the one vanishing: the steps then
// gain little, and bisection takes over for a step whenever 8 in a row have not halved the
// bracket, so the bracket shrinks whatever the lengths do.
ShapeChange bracket_shape_change(const OrbitSrpRates& srp, double lo, double hi, int shape_lo) {
  constexpr double closing_rad = 0.4 * shape_change_bracket_rad;
  const auto length_sq = [](const EclipseGeometry& g) {
    const double length = shortest_arc_rad(g);
    return length * length;
  };
  const EclipseGeometry at_lo = srp.eclipse(lo), at_hi = srp.eclipse(hi);
  // The end with the extra arc, whose shortest arc vanishes at the change, and what its side has shown.
  const bool extra_at_hi = at_hi.arc_count > at_lo.arc_count;
  const double toward_other = extra_at_hi ? -1.0 : 1.0;
  int side_shape = shape_of(extra_at_hi ? at_hi : at_lo);
  double side_th = extra_at_hi ? hi : lo;
  double side_length_sq = length_sq(extra_at_hi ? at_hi : at_lo);
  bool have_previous = false, fresh = false;
  double previous_th = 0.0, previous_length_sq = 0.0, margin = 0.0, last_prediction = 0.0;
  double width_at_last_halving = hi - lo;
  int steps_since_halving = 0;
  while (hi - lo > shape_change_bracket_rad) {
    double th = 0.5 * (lo + hi);
    if (have_previous && previous_length_sq != side_length_sq && steps_since_halving < 8) {
      const double prediction =
          side_th - side_length_sq * (side_th - previous_th) / (side_length_sq - previous_length_sq);
      if (margin == 0.0) {
        margin = 0.1 * std::abs(side_th - prediction);
      } else if (fresh) {
        margin = std::min(margin, 2.0 * std::abs(prediction - last_prediction));
      }
      margin = std::max(margin, closing_rad);
      last_prediction = prediction;
      fresh = false;
      const bool closing = margin <= closing_rad && std::abs(side_th - prediction) <= 1.01 * margin;
      const double aim = closing ? prediction + toward_other * closing_rad : prediction - toward_other * margin;
      if (aim > lo && aim < hi) th = aim;
    }
    const EclipseGeometry here = srp.eclipse(th);
    const int shape = shape_of(here);
    const bool on_lo_side = shape == shape_lo;
    (on_lo_side ? lo : hi) = th;
    const bool on_extra_side = on_lo_side != extra_at_hi;
    if (on_extra_side) {
      // On the extra arc's side: a new length, or (a third shape there) a new start.
      const bool same_side_shape = shape == side_shape;
      have_previous = same_side_shape;
      fresh = same_side_shape;
      if (!same_side_shape) side_shape = shape, margin = 0.0;
      previous_th = side_th, previous_length_sq = side_length_sq;
      side_th = th, side_length_sq = length_sq(here);
    } else if (margin > 0.0) {
      margin *= 4.0;  // landed past the change: the prediction is worse than the margin allowed
    }
    if (hi - lo <= 0.5 * width_at_last_halving) {
      width_at_last_halving = hi - lo;
      steps_since_halving = 0;
    } else {
      ++steps_since_halving;
    }
  }
  return {lo, hi};
}

}  // namespace

ShadowPeakCharges shadow_peak_charges(const Orbit& orbit, const Environment& env, const SunWindow& window,
                                      ShadowModel shadow) {
  const LorentzRatesPerCharge<double> lorentz = secular_lorentz_rates_per_charge(orbit, env);
  const double per_h = 1.0 / std::abs(lorentz.hdot), per_g = 1.0 / std::abs(lorentz.gdot);
  const OrbitSrpRates srp(orbit, env, shadow);
  const auto charges = [&](const ElementRates& r) {
    return std::array<double, 2>{std::abs(r.h_rad_s) * per_h, std::abs(r.g_rad_s) * per_g};
  };
  const auto sample = [&](double th) {
    const OrbitSrpRates::WithEclipse at = srp.with_eclipse(th);
    return ShapedValues<2>{shape_of(at.eclipse), charges(at.result.rates)};
  };
  const auto change = [&](double lo, double hi, int shape_lo) { return bracket_shape_change(srp, lo, hi, shape_lo); };
  const auto values_in = [&](double th, int piece) { return charges(piece == 0 ? srp.sunlit(th) : srp.at(th).rates); };
  const auto peaks = window_peaks<2>(sample, change, values_in, window);
  const auto at = [&](const WindowPeak& p) {
    return ShadowPeak{p.value, p.theta_rad, srp.at(p.theta_rad).shadow_fraction};
  };
  return {at(peaks[0]), at(peaks[1])};
}

}  // namespace qbal

#pragma once
#include <string>
#include <optional>
// Exact peak over a window of the sun's true longitude. SRP rates are x(th) = c cos th + s sin th
// = A cos(th - phi) with A = hypot(c, s), so max |x| over [lo, hi] is A when the window holds a
// peak phi + k pi of |x| (always so when hi - lo >= 180 deg), and otherwise the larger end value.
// No sampling, and no atan2: x^2 = A^2 (1 + cos 2(th - phi)) / 2 has period 180 deg, and the sign
// of x dx/dth at the two ends says whether x^2 rises or falls there, which decides whether a
// maximum lies between them (see peak_magnitude).
#include <algorithm>
#include <cmath>
#include <limits>

#include "qbal/averaged_rates.hpp"
#include "qbal/units.hpp"

namespace qbal {

// A closed window of sun longitude, radians; lo == hi is a single date.
struct SunWindow {
  double lo_rad = 0.0;
  double hi_rad = 0.0;

  static SunWindow at(double theta_rad) { return {theta_rad, theta_rad}; }
  static SunWindow full_year() { return {0.0, 2.0 * units::pi}; }
};

// Throws InputError (field sun_longitude_deg, in degrees) for non-finite ends, lo > hi, or a
// window longer than 360 deg.
void validate(const SunWindow& window);
// The same check of a window's ends in degrees, for a front to make before converting what was
// typed: why [lo_deg, hi_deg] is no sun window, or nullopt.
std::optional<std::string> sun_window_refusal_deg(double lo_deg, double hi_deg);

// A window made ready for the peaks of several rates over it: the sines and cosines of its ends
// are computed once, and not at all for a window of half a year or more.
struct PreparedSunWindow {
  enum class Span { half_year_or_more, over_a_quarter, a_quarter_or_less };
  Span span = Span::half_year_or_more;
  double cos_lo = 1.0, sin_lo = 0.0, cos_hi = 1.0, sin_hi = 0.0;
};
PreparedSunWindow prepare(const SunWindow& window);

namespace peak_detail {

// hypot(c, s) without a call to it, so that loops vectorize: sqrt(c^2 + s^2), with c and s first
// scaled by a power of two (exact) where the sum of squares would overflow or underflow, the
// scale chosen by selection rather than by a branch.
inline double amplitude(const SunLinear<double>& x) {
  const double sum = x.cos_coeff * x.cos_coeff + x.sin_coeff * x.sin_coeff;
  const bool small = sum < 1e-300, large = sum > 1e300;
  const double scale = small ? 0x1p600 : large ? 0x1p-600 : 1.0;
  const double unscale = small ? 0x1p-600 : large ? 0x1p600 : 1.0;
  const double c = x.cos_coeff * scale, s = x.sin_coeff * scale;
  // As hypot: infinite when either coefficient is, even if the other is NaN (at i = 0, where the
  // node's SRP coefficients are 0/0 and 1/0).
  constexpr double inf = std::numeric_limits<double>::infinity();
  const bool cos_infinite = std::abs(x.cos_coeff) == inf, sin_infinite = std::abs(x.sin_coeff) == inf;
  return cos_infinite || sin_infinite ? inf : std::sqrt(c * c + s * s) * unscale;
}

// Whether x^2 strictly rises (or strictly falls) at a point where x = value and dx/dth = slope;
// signs, not the product, so that tiny rates cannot underflow to "flat". Bitwise, not
// short-circuit, operators: the signs are random from one orbit to the next, and a branch on
// each would be mispredicted half the time.
inline bool rising(double value, double slope) {
  return ((value > 0.0) & (slope > 0.0)) | ((value < 0.0) & (slope < 0.0));
}
inline bool falling(double value, double slope) {
  return ((value > 0.0) & (slope < 0.0)) | ((value < 0.0) & (slope > 0.0));
}

}  // namespace peak_detail

// max over th in the window of |x.cos_coeff cos th + x.sin_coeff sin th|. Inline and free of
// branches (every candidate is computed, then one is selected), so that loops over many orbits
// vectorize (batch_peak.cpp) and random signs cost no mispredicted branches.
inline double peak_magnitude(const SunLinear<double>& x, const PreparedSunWindow& w) {
  using peak_detail::falling;
  using peak_detail::rising;
  const double c = x.cos_coeff, s = x.sin_coeff;
  const double at_lo = c * w.cos_lo + s * w.sin_lo, slope_lo = s * w.cos_lo - c * w.sin_lo;
  const double at_hi = c * w.cos_hi + s * w.sin_hi, slope_hi = s * w.cos_hi - c * w.sin_hi;
  // Up to 90 deg (half a period of x^2) a maximum lies inside iff x^2 rises at lo and falls at hi.
  // Between 90 and 180 deg one lies inside unless the window sits in a single valley of x^2:
  // falling or flat at lo, rising or flat at hi. A maximum on an end is an end value.
  const bool rises_at_lo = rising(at_lo, slope_lo), falls_at_hi = falling(at_hi, slope_hi);
  const bool holds_maximum = (w.span == PreparedSunWindow::Span::half_year_or_more) |
                             ((w.span == PreparedSunWindow::Span::a_quarter_or_less) & rises_at_lo & falls_at_hi) |
                             ((w.span == PreparedSunWindow::Span::over_a_quarter) & (rises_at_lo | falls_at_hi));
  const double amplitude = peak_detail::amplitude(x);
  const double end_peak = std::max(std::abs(at_lo), std::abs(at_hi));
  return holds_maximum ? amplitude : end_peak;
}
inline double peak_magnitude(const SunLinear<double>& x, const SunWindow& window) {
  return peak_magnitude(x, prepare(window));
}

}  // namespace qbal

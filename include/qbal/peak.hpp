#pragma once
// Exact peak over a window of the sun's true longitude. SRP rates are x(th) = c cos th + s sin th
// = A cos(th - phi) with A = hypot(c, s), so max |x| over [lo, hi] is A when the window holds a
// peak phi + k pi of |x| (always so when hi - lo >= 180 deg), and otherwise the larger end value.
// No sampling, and no atan2: x^2 = A^2 (1 + cos 2(th - phi)) / 2 has period 180 deg, and the sign
// of x dx/dth at the two ends says whether x^2 rises or falls there, which decides whether a
// maximum lies between them (see peak.cpp).
#include <cmath>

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

// A window made ready for the peaks of several rates over it: the sines and cosines of its ends
// are computed once, and not at all for a window of half a year or more.
struct PreparedSunWindow {
  enum class Span { half_year_or_more, over_a_quarter, a_quarter_or_less };
  Span span = Span::half_year_or_more;
  double cos_lo = 1.0, sin_lo = 0.0, cos_hi = 1.0, sin_hi = 0.0;
};
PreparedSunWindow prepare(const SunWindow& window);

// max over th in the window of |x.cos_coeff cos th + x.sin_coeff sin th|.
double peak_magnitude(const SunLinear<double>& x, const PreparedSunWindow& window);
inline double peak_magnitude(const SunLinear<double>& x, const SunWindow& window) {
  return peak_magnitude(x, prepare(window));
}

}  // namespace qbal

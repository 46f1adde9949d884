#pragma once
// Exact peak over a window of the sun's true longitude. SRP rates are x(th) = c cos th + s sin th
// = A cos(th - phi) with A = hypot(c, s), phi = atan2(s, c), so max |x| over [lo, hi] is A when the
// window holds phi + k pi for some integer k (always so when hi - lo >= 180 deg), and otherwise the
// larger end value. No sampling.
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

// max over th in the window of |x.cos_coeff cos th + x.sin_coeff sin th|.
double peak_magnitude(const SunLinear<double>& x, const SunWindow& window);

}  // namespace qbal

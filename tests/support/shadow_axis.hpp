#pragma once
// A test's own measure of how close an orbit comes to the shadow's axis, for choosing and checking
// grazing cases: brute force over the orbit, sharing nothing with the eclipse locator.
#include <Eigen/Geometry>
#include <cmath>

#include "qbal/eclipse.hpp"
#include "qbal/orbit.hpp"
#include "qbal/units.hpp"

namespace qbal::test_support {

// The orbit's closest approach (m) to the shadow axis on the night side (r . S < 0): the best of
// `samples` points evenly spaced in eccentric anomaly, refined by golden section.
inline double closest_to_shadow_axis_m(const Orbit& o, const PerifocalFrame<double>& frame, const Eigen::Vector3d& sun,
                                       int samples) {
  const auto axis_distance = [&](double ecc) {
    const Eigen::Vector3d r = position_at_eccentric_anomaly(o, frame, ecc);
    return r.dot(sun) < 0.0 ? r.cross(sun).norm() : 1e300;
  };
  double best = 0.0;
  for (int k = 0; k < samples; ++k) {
    const double ecc = units::two_pi * k / samples;
    if (axis_distance(ecc) < axis_distance(best)) best = ecc;
  }
  double lo = best - units::two_pi / samples, hi = best + units::two_pi / samples;
  const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 200; ++it) {
    const double x1 = hi - ratio * (hi - lo), x2 = lo + ratio * (hi - lo);
    if (axis_distance(x1) < axis_distance(x2)) hi = x2; else lo = x1;
  }
  return axis_distance(0.5 * (lo + hi));
}

}  // namespace qbal::test_support

#pragma once
// Conversions between a Cartesian state (position, velocity in the geocentric equatorial frame)
// and Keplerian elements plus the mean anomaly, for closed two-body orbits. SI throughout:
// m, m/s, rad, mu in m^3/s^2.
#include <Eigen/Core>

#include "qbal/orbit.hpp"

namespace qbal {

struct CartesianState {
  Eigen::Vector3d position_m;
  Eigen::Vector3d velocity_m_s;
};

// The elements of an osculating orbit and where on it the body is.
struct KeplerElements {
  Orbit orbit;                    // h_rad, g_rad in [0, 2 pi); i_rad in (0, pi)
  double mean_anomaly_rad = 0.0;  // in [0, 2 pi)
};

// Below these, from_cartesian refuses the state: at e = 0 the argument of perigee g (and the
// mean anomaly, counted from perigee) is undefined, at sin i = 0 the node h is; just above,
// round-off of order 1e-16 / e or 1e-16 / sin i rad still leaves them good to about 1e-7 rad.
inline constexpr double min_defined_eccentricity = 1e-9;
inline constexpr double min_defined_sin_inclination = 1e-9;

// Solves Kepler's equation M = E - e sin E for the eccentric anomaly E (rad), returned in the
// same revolution as M. Throws InputError for non-finite M or e outside [0, 1).
double eccentric_anomaly_from_mean(double mean_anomaly_rad, double e);

// Position and velocity at mean anomaly M on the orbit `o`. Every valid orbit converts,
// including e = 0 and i = 0 or pi (there the elements' angles still fix a point, they are only
// not recoverable from it). Throws InputError (fields in edge units, as validate(Orbit) names
// them) for non-finite elements, a <= 0, e outside [0, 1), i outside [0, 180] deg, non-finite M,
// or mu not finite and > 0.
CartesianState to_cartesian(const Orbit& o, double mean_anomaly_rad, double mu_m3_s2);

// The osculating elements of the state (r, v). Throws InputError for non-finite input,
// mu not finite and > 0, r = 0, a state that is not a closed orbit (specific energy >= 0 or
// r parallel to v), e < min_defined_eccentricity (g undefined) or
// sin i < min_defined_sin_inclination (h undefined).
KeplerElements from_cartesian(const Eigen::Vector3d& r_m, const Eigen::Vector3d& v_m_s, double mu_m3_s2);

}  // namespace qbal

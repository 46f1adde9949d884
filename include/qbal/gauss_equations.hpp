#pragma once
// Gauss's form of the planetary equations (the paper's eq. 2): instantaneous rates of the
// elements under a perturbing acceleration, split into radial R, transverse T and normal W parts.
#include <Eigen/Core>

#include "qbal/elements.hpp"
#include "qbal/orbit.hpp"

namespace qbal {

// A point on the unperturbed Kepler orbit, with the local radial / transverse / normal frame.
struct OrbitPoint {
  double true_anomaly_rad;
  double eccentric_anomaly_rad;
  double radius_m;
  Eigen::Vector3d position_m;
  Eigen::Vector3d velocity_m_s;
  Eigen::Vector3d radial;      // R^ = r / |r|
  Eigen::Vector3d transverse;  // T^ = W^ x R^
};

OrbitPoint orbit_point_at_eccentric_anomaly(const Orbit& o, const PerifocalFrame<double>& frame,
                                            double eccentric_anomaly_rad, double mu_m3_s2);
OrbitPoint orbit_point_at_true_anomaly(const Orbit& o, const PerifocalFrame<double>& frame,
                                       double true_anomaly_rad, double mu_m3_s2);

// Rates caused by the acceleration `accel` (m/s^2, equatorial frame) at `point`.
// Singular places: g_rad_s has 1/e (infinite at e = 0); h_rad_s and g_rad_s have 1/sin i.
ElementRates gauss_rates(const Orbit& o, const PerifocalFrame<double>& frame, const OrbitPoint& point,
                         const Eigen::Vector3d& accel, double mu_m3_s2);

}  // namespace qbal

#pragma once
// The instantaneous perturbing accelerations, as vectors in the geocentric equatorial frame.
// These are what the `quadrature` law set and the propagation referee integrate; the closed-form
// law sets are averages of them.
#include <Eigen/Core>

#include "qbal/environment.hpp"

namespace qbal {

// Dipole field B(r) = (B0 / |r|^3) [3 (m.r^) r^ - m] with m = +-z (env.dipole), in tesla.
// Singular at r = 0.
Eigen::Vector3d dipole_field(const Eigen::Vector3d& r_m, const Environment& env);

// Lorentz acceleration per unit charge-to-mass ratio, (v - omega_E z x r) x B, in m/s^2 per C/kg.
// The velocity relative to the co-rotating field is what the charge sees.
Eigen::Vector3d lorentz_accel_per_charge(const Eigen::Vector3d& r_m, const Eigen::Vector3d& v_m_s,
                                         const Environment& env);

// Unit vector toward the sun, S(th) = (cos th, cos eps sin th, sin eps sin th).
Eigen::Vector3d sun_direction(double theta_rad, double obliquity_rad);

// SRP acceleration -R_c S(th), in m/s^2 (constant over an orbit, no eclipse).
Eigen::Vector3d srp_accel(double theta_rad, const Environment& env);

}  // namespace qbal

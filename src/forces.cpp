#include "qbal/forces.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace qbal {

Eigen::Vector3d dipole_field(const Eigen::Vector3d& r_m, const Environment& env) {
  const double r = r_m.norm();
  const Eigen::Vector3d r_hat = r_m / r;
  const Eigen::Vector3d m(0.0, 0.0, env.dipole_sign());
  return (env.dipole_T_m3 / (r * r * r)) * (3.0 * m.dot(r_hat) * r_hat - m);
}

Eigen::Vector3d lorentz_accel_per_charge(const Eigen::Vector3d& r_m, const Eigen::Vector3d& v_m_s,
                                         const Environment& env) {
  const Eigen::Vector3d omega(0.0, 0.0, env.earth_rotation_rad_s);
  const Eigen::Vector3d v_rel = v_m_s - omega.cross(r_m);
  return v_rel.cross(dipole_field(r_m, env));
}

Eigen::Vector3d sun_direction(double theta_rad, double obliquity_rad) {
  return {std::cos(theta_rad), std::cos(obliquity_rad) * std::sin(theta_rad),
          std::sin(obliquity_rad) * std::sin(theta_rad)};
}

Eigen::Vector3d srp_accel(double theta_rad, const Environment& env) {
  return -env.srp_accel_m_s2 * sun_direction(theta_rad, env.obliquity_rad);
}

}  // namespace qbal

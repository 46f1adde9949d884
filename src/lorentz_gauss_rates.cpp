#include "qbal/lorentz_gauss_rates.hpp"

#include <cmath>

#include "qbal/forces.hpp"
#include "qbal/gauss_equations.hpp"
#include "qbal/kepler.hpp"

namespace qbal {

ElementRates lorentz_gauss_rates_at_eccentric_anomaly(const Orbit& orbit, const PerifocalFrame<double>& frame,
                                                      const Environment& env, double eccentric_anomaly_rad) {
  const OrbitPoint point = orbit_point_at_eccentric_anomaly(orbit, frame, eccentric_anomaly_rad, env.mu_m3_s2);
  return gauss_rates(orbit, frame, point, lorentz_accel_per_charge(point.position_m, point.velocity_m_s, env),
                     env.mu_m3_s2);
}

ElementRates lorentz_gauss_rates(const Orbit& orbit, const Environment& env, double mean_anomaly_rad) {
  return lorentz_gauss_rates_at_eccentric_anomaly(orbit, perifocal_frame(orbit), env,
                                                  eccentric_anomaly_from_mean(mean_anomaly_rad, orbit.e));
}

EnergyMomentumRelation energy_momentum_relation(const Orbit& orbit, const Environment& env) {
  const double mu = env.mu_m3_s2, w = env.earth_rotation_rad_s, a = orbit.a_m, e = orbit.e;
  const double p = a * (1.0 - e * e);
  const double c = std::cos(orbit.i_rad), s = std::sin(orbit.i_rad);
  return {mu / (2.0 * a * a) - w * std::sqrt(mu) * c * (1.0 - e * e) / (2.0 * std::sqrt(p)),
          w * std::sqrt(mu) * c * a * e / std::sqrt(p), w * std::sqrt(mu * p) * s};
}

}  // namespace qbal

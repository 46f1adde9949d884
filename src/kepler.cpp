#include "qbal/kepler.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>

#include "qbal/errors.hpp"
#include "qbal/gauss_equations.hpp"

namespace qbal {

namespace {

void require_positive_mu(double mu) {
  if (!std::isfinite(mu) || mu <= 0.0) throw InputError("mu", mu, "a finite number > 0 (m^3/s^2)");
}

void require_finite(const Eigen::Vector3d& x, const char* field) {
  if (!x.allFinite())
    throw InputError(field, fmt::format("({}, {}, {})", x.x(), x.y(), x.z()), "three finite numbers");
}

double wrap_two_pi(double angle) {
  const double wrapped = std::fmod(angle, units::two_pi);
  if (wrapped < 0.0) {
    // fmod of a tiny negative angle plus 2 pi rounds to exactly 2 pi, outside [0, 2 pi).
    const double shifted = wrapped + units::two_pi;
    return shifted < units::two_pi ? shifted : 0.0;
  }
  return wrapped;
}

}  // namespace

double eccentric_anomaly_from_mean(double mean_anomaly_rad, double e) {
  if (!std::isfinite(mean_anomaly_rad))
    throw InputError("mean anomaly (rad)", mean_anomaly_rad, "a finite angle");
  if (!std::isfinite(e) || e < 0.0 || e >= 1.0) throw InputError("e", e, "a number in [0, 1)");
  if (e == 0.0) return mean_anomaly_rad;  // the bracket below would be empty
  // Solving in [-pi, pi) keeps the bracket small for any M; the turns are added back at the end.
  const double turns = std::floor((mean_anomaly_rad + units::pi) / units::two_pi);
  const double m = mean_anomaly_rad - turns * units::two_pi;
  const auto kepler = [&](double ecc) {
    return std::pair{ecc - e * std::sin(ecc) - m, 1.0 - e * std::cos(ecc)};
  };
  // |E - M| = e |sin E| <= e brackets the root. Newton converges quadratically, so stopping at
  // 2/3 of the double's digits leaves the last step exact to round-off.
  constexpr int digits = 2 * std::numeric_limits<double>::digits / 3;
  constexpr std::uintmax_t max_iterations = 100;
  std::uintmax_t iterations = max_iterations;
  const double ecc = boost::math::tools::newton_raphson_iterate(kepler, m + e * std::sin(m), m - e, m + e,
                                                                digits, iterations);
  if (iterations >= max_iterations)
    throw InternalError("Kepler's equation did not converge for M = " + format_number(mean_anomaly_rad) +
                        " rad, e = " + format_number(e));
  return ecc + turns * units::two_pi;
}

CartesianState to_cartesian(const Orbit& o, double mean_anomaly_rad, double mu_m3_s2) {
  require_positive_mu(mu_m3_s2);
  // Conversions need no central body surface: a zero radius turns validate's perigee check off.
  Environment no_surface;
  no_surface.earth_radius_m = 0.0;
  validate(o, no_surface);
  const double ecc = eccentric_anomaly_from_mean(mean_anomaly_rad, o.e);
  const OrbitPoint pt = orbit_point_at_eccentric_anomaly(o, perifocal_frame(o), ecc, mu_m3_s2);
  return {pt.position_m, pt.velocity_m_s};
}

KeplerElements from_cartesian(const Eigen::Vector3d& r_m, const Eigen::Vector3d& v_m_s, double mu_m3_s2) {
  require_positive_mu(mu_m3_s2);
  require_finite(r_m, "position r (m)");
  require_finite(v_m_s, "velocity v (m/s)");
  const double r = r_m.norm();
  if (r == 0.0) throw InputError("position |r| (m)", r, "a position away from the centre, |r| > 0");
  const double energy = 0.5 * v_m_s.squaredNorm() - mu_m3_s2 / r;
  if (energy >= 0.0)
    throw InputError("specific orbital energy v^2/2 - mu/r (J/kg)", energy,
                     "a negative number: a closed (elliptic) orbit");
  const Eigen::Vector3d ang_mom = r_m.cross(v_m_s);
  const double ang_mom_norm = ang_mom.norm();
  // A state with r parallel to v falls straight in: there is no orbit plane.
  if (ang_mom_norm <= 1e-14 * r * v_m_s.norm())
    throw InputError("angular momentum |r x v| (m^2/s)", ang_mom_norm,
                     "a number > 0: r and v must not be parallel");
  const Eigen::Vector3d w_hat = ang_mom / ang_mom_norm;
  const Eigen::Vector3d ecc_vector = v_m_s.cross(ang_mom) / mu_m3_s2 - r_m / r;

  KeplerElements out;
  Orbit& o = out.orbit;
  o.a_m = -mu_m3_s2 / (2.0 * energy);
  o.e = ecc_vector.norm();
  if (o.e >= 1.0) throw InputError("e", o.e, "a number in [0, 1): a closed orbit");
  if (o.e < min_defined_eccentricity)
    throw InputError("e", o.e,
                     "at least " + format_number(min_defined_eccentricity) +
                         ": below, the argument of perigee g is undefined (circular orbit)");
  const Eigen::Vector3d node(-w_hat.y(), w_hat.x(), 0.0);  // z x w, along the ascending node
  const double sin_i = node.norm();
  if (sin_i < min_defined_sin_inclination)
    throw InputError("sin i", sin_i,
                     "at least " + format_number(min_defined_sin_inclination) +
                         ": below, the node h is undefined (equatorial orbit)");
  o.i_rad = std::atan2(sin_i, w_hat.z());
  o.h_rad = wrap_two_pi(std::atan2(node.y(), node.x()));
  const Eigen::Vector3d node_hat = node / sin_i;
  const Eigen::Vector3d p_hat = ecc_vector / o.e;
  o.g_rad = wrap_two_pi(std::atan2(w_hat.dot(node_hat.cross(p_hat)), node_hat.dot(p_hat)));
  const double f = std::atan2(w_hat.dot(p_hat.cross(r_m)), p_hat.dot(r_m));
  const double eta = std::sqrt((1.0 - o.e) * (1.0 + o.e));
  const double ecc = std::atan2(eta * std::sin(f), o.e + std::cos(f));
  out.mean_anomaly_rad = wrap_two_pi(ecc - o.e * std::sin(ecc));
  return out;
}

}  // namespace qbal

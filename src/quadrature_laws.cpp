#include "qbal/quadrature_laws.hpp"

#include <algorithm>
#include <cmath>

#include "qbal/eclipse.hpp"
#include "qbal/errors.hpp"
#include "qbal/forces.hpp"
#include "qbal/gauss_legendre.hpp"
#include "qbal/gauss_equations.hpp"

namespace qbal {

int default_quadrature_nodes(double e) {
  // Trapezoid error ~ exp(-rho N) with rho = acosh(1/e) the half-width of the strip of analyticity;
  // rho N >= 60 leaves the error near 1e-26 of the integrand's size.
  constexpr int min_nodes = 64;
  if (e <= 0.0) return min_nodes;
  const double rho = std::acosh(1.0 / e);
  int nodes = min_nodes;
  while (rho * nodes < 60.0 && nodes < (1 << 20)) nodes *= 2;
  return nodes;
}

AveragedRates quadrature_rates(const Orbit& o, const Environment& env, const QuadratureOptions& options) {
  if (options.nodes != 0 && options.nodes < 8)
    throw InputError("quadrature nodes", static_cast<double>(options.nodes), "0 (automatic) or at least 8");
  const int nodes = options.nodes != 0 ? options.nodes : default_quadrature_nodes(o.e);
  const auto frame = perifocal_frame(o);
  const Eigen::Vector3d srp_cos = srp_accel(0.0, env);            // th = 0
  const Eigen::Vector3d srp_sin = srp_accel(units::pi / 2, env);  // th = 90 deg
  AveragedRates sum{};
  double weight_sum = 0.0;
  for (int k = 0; k < nodes; ++k) {
    const double angle = units::two_pi * k / nodes;
    const bool mean = options.over == AnomalyAverage::mean;
    const OrbitPoint pt = mean ? orbit_point_at_eccentric_anomaly(o, frame, angle, env.mu_m3_s2)
                               : orbit_point_at_true_anomaly(o, frame, angle, env.mu_m3_s2);
    // dM = (r / a) dE; uniform weight in f.
    const double weight = mean ? pt.radius_m / o.a_m : 1.0;
    const auto lorentz = gauss_rates(o, frame, pt, lorentz_accel_per_charge(pt.position_m, pt.velocity_m_s, env),
                                     env.mu_m3_s2);
    const auto sc = gauss_rates(o, frame, pt, srp_cos, env.mu_m3_s2);
    const auto ss = gauss_rates(o, frame, pt, srp_sin, env.mu_m3_s2);
    sum.lorentz_hdot_per_q += weight * lorentz.h_rad_s;
    sum.lorentz_gdot_per_q += weight * lorentz.g_rad_s;
    sum.srp_hdot.cos_coeff += weight * sc.h_rad_s;
    sum.srp_hdot.sin_coeff += weight * ss.h_rad_s;
    sum.srp_gdot.cos_coeff += weight * sc.g_rad_s;
    sum.srp_gdot.sin_coeff += weight * ss.g_rad_s;
    weight_sum += weight;
  }
  // The weights' exact mean is 1; dividing by their sum instead cancels the rule's tiny bias.
  const double inv = 1.0 / weight_sum;
  return {{sum.srp_hdot.cos_coeff * inv, sum.srp_hdot.sin_coeff * inv},
          {sum.srp_gdot.cos_coeff * inv, sum.srp_gdot.sin_coeff * inv},
          sum.lorentz_hdot_per_q * inv,
          sum.lorentz_gdot_per_q * inv};
}

}  // namespace qbal

namespace qbal {

namespace {

// Panels of at most min(0.5, acosh(1/e)) rad of eccentric anomaly: the Gauss integrands have poles
// where 1 - e cos E = 0, at |Im E| = acosh(1/e), so each panel's Bernstein ellipse reaches a ratio
// of at least 2 + sqrt(3), and 20 nodes leave an error near 1e-22 of the integrand's size.
constexpr int panel_nodes = 20;
int panel_count(double arc_rad, double e) {
  const double longest = e > 0.0 ? std::min(0.5, std::acosh(1.0 / e)) : 0.5;
  return std::max(1, static_cast<int>(std::ceil(arc_rad / longest)));
}

void accumulate(ElementRates& sum, const ElementRates& x, double weight) {
  sum.a_m_s += weight * x.a_m_s;
  sum.e_per_s += weight * x.e_per_s;
  sum.i_rad_s += weight * x.i_rad_s;
  sum.h_rad_s += weight * x.h_rad_s;
  sum.g_rad_s += weight * x.g_rad_s;
}

}  // namespace

SrpElementRatesResult quadrature_srp_element_rates(const Orbit& o, const Environment& env, double sun_longitude_rad,
                                                   ShadowModel shadow) {
  const auto frame = perifocal_frame(o);
  const Eigen::Vector3d accel = srp_accel(sun_longitude_rad, env);
  const Eigen::Vector3d sun = sun_direction(sun_longitude_rad, env.obliquity_rad);
  ElementRates sum;
  double lit_time = 0.0;  // integral of the sunlit fraction dM over the revolution
  const auto add_node = [&](double ecc, double w, double sunlit) {
    const OrbitPoint pt = orbit_point_at_eccentric_anomaly(o, frame, ecc, env.mu_m3_s2);
    const double dm = w * pt.radius_m / o.a_m;  // dM = (r / a) dE
    accumulate(sum, gauss_rates(o, frame, pt, accel, env.mu_m3_s2), sunlit * dm / units::two_pi);
    lit_time += sunlit * dm;
  };
  // The arcs come from the shared locator (eclipse.hpp, tested against sampling in test_eclipse);
  // the force, its Gauss rates and the quadrature are the referee's own.
  const EclipseGeometry eclipse = locate_eclipse(o, frame, sun, env, shadow);
  for (const LightArc& arc : eclipse.arcs()) {
    const double length = arc.end_E_rad - arc.begin_E_rad;
    if (arc.light == Illumination::lit) {
      for_each_gauss_node<panel_nodes>(arc.begin_E_rad, arc.end_E_rad, panel_count(length, o.e),
                                       [&](double ecc, double w) { add_node(ecc, w, 1.0); });
    } else if (arc.light == Illumination::penumbra) {
      for_each_penumbra_node(arc.begin_E_rad, arc.end_E_rad, [&](double ecc, double w) {
        const OrbitPoint pt = orbit_point_at_eccentric_anomaly(o, frame, ecc, env.mu_m3_s2);
        add_node(ecc, w, sunlit_fraction(pt.position_m, sun, env.earth_radius_m, shadow));
      });
    }
  }
  return {sum, shadow == ShadowModel::none ? 0.0 : 1.0 - lit_time / units::two_pi};
}

}  // namespace qbal

#include "qbal/quadrature_laws.hpp"

#include <cmath>

#include "qbal/errors.hpp"
#include "qbal/forces.hpp"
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

#include "qbal/gauss_equations.hpp"

#include <cmath>

namespace qbal {

namespace {
OrbitPoint make_point(const Orbit& o, const PerifocalFrame<double>& frame, double f, double ecc_anomaly,
                      double mu) {
  const double p = o.a_m * (1.0 - o.e * o.e);
  const double r = p / (1.0 + o.e * std::cos(f));
  const double v_scale = std::sqrt(mu / p);
  OrbitPoint pt;
  pt.true_anomaly_rad = f;
  pt.eccentric_anomaly_rad = ecc_anomaly;
  pt.radius_m = r;
  pt.radial = std::cos(f) * frame.p + std::sin(f) * frame.q;
  pt.transverse = -std::sin(f) * frame.p + std::cos(f) * frame.q;
  pt.position_m = r * pt.radial;
  pt.velocity_m_s = v_scale * (o.e * std::sin(f) * pt.radial + (1.0 + o.e * std::cos(f)) * pt.transverse);
  return pt;
}
}  // namespace

OrbitPoint orbit_point_at_eccentric_anomaly(const Orbit& o, const PerifocalFrame<double>& frame,
                                            double ecc_anomaly, double mu) {
  const double eta = std::sqrt(1.0 - o.e * o.e);
  const double f = std::atan2(eta * std::sin(ecc_anomaly), std::cos(ecc_anomaly) - o.e);
  return make_point(o, frame, f, ecc_anomaly, mu);
}

OrbitPoint orbit_point_at_true_anomaly(const Orbit& o, const PerifocalFrame<double>& frame, double f,
                                       double mu) {
  const double eta = std::sqrt(1.0 - o.e * o.e);
  const double ecc_anomaly = std::atan2(eta * std::sin(f), o.e + std::cos(f));
  return make_point(o, frame, f, ecc_anomaly, mu);
}

ElementRates gauss_rates(const Orbit& o, const PerifocalFrame<double>& frame, const OrbitPoint& pt,
                         const Eigen::Vector3d& accel, double mu) {
  const double R = accel.dot(pt.radial);
  const double T = accel.dot(pt.transverse);
  const double W = accel.dot(frame.w);
  const double n = mean_motion(o.a_m, mu);
  const double eta = std::sqrt(1.0 - o.e * o.e);
  const double p = o.a_m * eta * eta;
  const double r = pt.radius_m;
  const double f = pt.true_anomaly_rad;
  const double u = o.g_rad + f;
  const double sin_i = std::sin(o.i_rad);
  ElementRates rates;
  rates.a_m_s = 2.0 / (n * eta) * (R * o.e * std::sin(f) + T * p / r);
  rates.e_per_s = eta / (n * o.a_m) * (R * std::sin(f) + T * (std::cos(f) + std::cos(pt.eccentric_anomaly_rad)));
  rates.i_rad_s = r * std::cos(u) * W / (n * o.a_m * o.a_m * eta);
  rates.h_rad_s = r * std::sin(u) * W / (n * o.a_m * o.a_m * eta * sin_i);
  rates.g_rad_s = eta / (n * o.a_m * o.e) * (-R * std::cos(f) + T * (1.0 + r / p) * std::sin(f)) -
                  std::cos(o.i_rad) * rates.h_rad_s;
  return rates;
}

}  // namespace qbal

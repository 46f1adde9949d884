#pragma once
// Secular (time-averaged, i.e. uniform in mean anomaly) rates of h and g caused by solar
// radiation pressure: a constant acceleration -R_c S over one orbit, no eclipse.
//
//   <hdot_R> = (3/2) R_c e sin g (S.W) / (n a eta sin i)
//   <gdot_R> = (3/2) R_c eta (S.P) / (n a e) - cos i <hdot_R>
//
// with eta = sqrt(1 - e^2), P the unit vector to perigee and W the orbit normal. Both follow
// from <r cos f> = -3ae/2 and <r sin f> = 0 over mean anomaly.
//
// Singular places (the caller must check them; balance.hpp does): sin i = 0 (i = 0, 180 deg)
// makes hdot (and through it gdot) infinite; e = 0 makes gdot infinite.
#include "qbal/averaged_rates.hpp"
#include "qbal/orbit.hpp"

namespace qbal {

// S(th).X for a frame vector X, as a SunLinear in th.
template <class T>
SunLinear<T> sun_projection(const Eigen::Matrix<T, 3, 1>& x, double obliquity_rad) {
  return {x(0), std::cos(obliquity_rad) * x(1) + std::sin(obliquity_rad) * x(2)};
}

template <class T>
struct SrpRates {
  SunLinear<T> hdot;  // rad/s
  SunLinear<T> gdot;  // rad/s
};

template <class T>
SrpRates<T> secular_srp_rates(const OrbitT<T>& o, const Environment& env) {
  using std::sqrt;
  using std::sin;
  using std::cos;
  const auto frame = perifocal_frame(o);
  const T eta = sqrt(1.0 - o.e * o.e);
  const T n_a = mean_motion(o.a_m, env.mu_m3_s2) * o.a_m;
  const T s = sin(o.i_rad), c = cos(o.i_rad);
  const T hdot_scale = 1.5 * env.srp_accel_m_s2 * o.e * sin(o.g_rad) / (n_a * eta * s);
  const T gdot_scale = 1.5 * env.srp_accel_m_s2 * eta / (n_a * o.e);
  const SunLinear<T> sw = sun_projection(frame.w, env.obliquity_rad);
  const SunLinear<T> sp = sun_projection(frame.p, env.obliquity_rad);
  SrpRates<T> r;
  r.hdot = {hdot_scale * sw.cos_coeff, hdot_scale * sw.sin_coeff};
  r.gdot = {gdot_scale * sp.cos_coeff - c * r.hdot.cos_coeff, gdot_scale * sp.sin_coeff - c * r.hdot.sin_coeff};
  return r;
}

}  // namespace qbal

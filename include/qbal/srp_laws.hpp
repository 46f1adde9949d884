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

// S(th).X for a frame vector X, as a SunLinear in th, given cos and sin of the obliquity.
template <class T>
SunLinear<T> sun_projection(const Eigen::Matrix<T, 3, 1>& x, double cos_obliquity, double sin_obliquity) {
  return {x(0), cos_obliquity * x(1) + sin_obliquity * x(2)};
}

// cos and sin of the obliquity, which S(th) is made of: computed once by callers that evaluate
// many orbits (batch_peak.hpp), rather than once per orbit.
struct ObliquityTrig {
  double cos_eps = 1.0;
  double sin_eps = 0.0;
};
inline ObliquityTrig obliquity_trig(const Environment& env) {
  return {std::cos(env.obliquity_rad), std::sin(env.obliquity_rad)};
}

template <class T>
struct SrpRates {
  SunLinear<T> hdot;  // rad/s
  SunLinear<T> gdot;  // rad/s
};

// The law from what it is made of, for callers that share these with the Lorentz law
// (secular_rates): the orbit's angles, eta = sqrt(1 - e^2), the mean motion n and the
// obliquity's trigonometry.
template <class T>
SrpRates<T> secular_srp_rates(const OrbitT<T>& o, const OrbitAngles<T>& angles, const T& eta, const T& n,
                              const ObliquityTrig& obliquity, const Environment& env) {
  const auto frame = perifocal_frame(angles);
  const T n_a = n * o.a_m;
  const T hdot_scale = 1.5 * env.srp_accel_m_s2 * o.e * angles.sin_g / (n_a * eta * angles.sin_i);
  const T gdot_scale = 1.5 * env.srp_accel_m_s2 * eta / (n_a * o.e);
  const SunLinear<T> sw = sun_projection(frame.w, obliquity.cos_eps, obliquity.sin_eps);
  const SunLinear<T> sp = sun_projection(frame.p, obliquity.cos_eps, obliquity.sin_eps);
  const T& c = angles.cos_i;
  SrpRates<T> r;
  r.hdot = {hdot_scale * sw.cos_coeff, hdot_scale * sw.sin_coeff};
  r.gdot = {gdot_scale * sp.cos_coeff - c * r.hdot.cos_coeff, gdot_scale * sp.sin_coeff - c * r.hdot.sin_coeff};
  return r;
}

}  // namespace qbal

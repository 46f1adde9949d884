#pragma once
// The paper's closed forms exactly as printed (Mostafa et al. 2020): SRP eqs. (14), (17)-(18),
// Lorentz eqs. (22)-(23), (28)-(29). They are averages uniform in TRUE anomaly, not time
// averages, and carry the printing errors listed in docs/errata.md; use them to reproduce the
// publication, not to design a mission. The paper's signs follow from m = +z (DipolePolarity::paper);
// with DipolePolarity::earth the Lorentz rates change sign.
//
// Two rewritings change no value, only rounding: (1 - eta)/e is computed as e/(1 + eta), and the
// paper's E = (1 - sqrt((1-e)/(1+e)) - e sqrt((1-e)/(1+e)))/e^2 as 1/(1 + eta), so that both stay
// finite at e = 0. Singular places as for the secular laws: e = 0 (gdot infinite).
#include "qbal/averaged_rates.hpp"
#include "qbal/orbit.hpp"

namespace qbal {

template <class T>
AveragedRatesT<T> paper_rates(const OrbitT<T>& o, const Environment& env) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T e = o.e;
  const T eta = sqrt(1.0 - e * e);
  const T s = sin(o.i_rad), c = cos(o.i_rad);
  const T sh = sin(o.h_rad), ch = cos(o.h_rad);
  const T sg = sin(o.g_rad), cg = cos(o.g_rad);
  const double s1 = std::sin(env.obliquity_rad), c1 = std::cos(env.obliquity_rad);
  const double rc = env.srp_accel_m_s2;

  // Eq. (14): <hdot_R> = (R_c/e) sqrt(a/mu) (1 - eta) K sin g, K = sin h cos th - c1 cos h sin th + c1 sin th.
  const T hdot_scale = rc * sqrt(o.a_m / env.mu_m3_s2) * (e / (1.0 + eta)) * sg;
  const SunLinear<T> k_term{sh, c1 - c1 * ch};
  const SunLinear<T> hdot_r{hdot_scale * k_term.cos_coeff, hdot_scale * k_term.sin_coeff};

  // Eqs. (17)-(18): <gdot_R> = c <hdot_R> + (R_c/e) sqrt(a(1-e^2)/mu) [G1 - E G2].
  const T big_e = 1.0 / (1.0 + eta);
  const SunLinear<T> g1{-c * sh * sg + ch * cg, (s * s1 + c * c1 * ch) * sg + c1 * sh * cg};
  // cos(g + h + th) = cos(g + h) cos th - sin(g + h) sin th.
  const SunLinear<T> g2{(1.0 - c) * sh * sg + cos(o.g_rad + o.h_rad),
                        s * s1 * sg - (1.0 + c * c1) * ch * sg + (1.0 + c1) * sh * cg - sin(o.g_rad + o.h_rad)};
  const T gdot_scale = rc / e * sqrt(o.a_m * eta * eta / env.mu_m3_s2);
  const SunLinear<T> gdot_r{c * hdot_r.cos_coeff + gdot_scale * (g1.cos_coeff - big_e * g2.cos_coeff),
                            c * hdot_r.sin_coeff + gdot_scale * (g1.sin_coeff - big_e * g2.sin_coeff)};

  // Eqs. (22)-(23) and (28)-(29), with B the dipole strength and v the Earth's rotation rate.
  const T eta3 = eta * eta * eta;
  const T v_over_n = env.earth_rotation_rad_s / mean_motion(o.a_m, env.mu_m3_s2);
  const T a1 = env.dipole_sign() * env.dipole_T_m3 / (2.0 * o.a_m * o.a_m * o.a_m * eta3 * eta3);
  const T a2 = 2.0 * c * eta3 * v_over_n - (2.0 + 3.0 * e * e);
  const T b1 = (3.0 * s * s - 4.0) * eta3 * v_over_n + (8.0 + 7.0 * e * e) * c;
  const T b2 = s * s * eta3 * v_over_n - e * e * c;
  const T cos2g = cos(2.0 * o.g_rad);

  AveragedRatesT<T> r;
  r.srp_hdot = hdot_r;
  r.srp_gdot = gdot_r;
  r.lorentz_hdot_per_q = a1 * (a2 + e * e * cos2g);
  r.lorentz_gdot_per_q = a1 * (b1 + b2 * cos2g);
  return r;
}

}  // namespace qbal

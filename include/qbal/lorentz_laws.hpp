#pragma once
// Secular (time-averaged) rates of h and g caused by the Lorentz force q (v - omega_E z x r) x B
// in a non-tilted dipole field B = (B0 / r^3) [3 (m.r) r - m] co-rotating with the Earth.
// With K = sigma B0 / a^3 (sigma = +1 for m = +z, -1 for m = -z), eta = sqrt(1 - e^2),
// w = omega_E / n, c = cos i:
//
//   <hdot_L>/q = K [ -1/eta^3 + w (c/eta) (1 - ((1 - eta)/(1 + eta)) cos 2g) ]
//   <gdot_L>/q = K [ 3c/eta^3 - (w/eta) (c^2 + ((c^2 (eta^2 - eta - 1) + eta)/(1 + eta)^2) cos 2g) ]
//
// Both are regular at e = 0 and at i = 0, 180 deg. They vanish on a surface of (a, e, i, g)
// where co-rotation cancels the orbital motion; there the force has no authority over that
// element (balance.hpp reports it).
#include "qbal/orbit.hpp"

namespace qbal {

template <class T>
struct LorentzRatesPerCharge {
  T hdot;  // rad/s per C/kg
  T gdot;  // rad/s per C/kg
};

// The law from what it is made of, for callers that share these with the SRP law (secular_rates):
// eta = sqrt(1 - e^2), the mean motion n, cos i and cos 2g.
template <class T>
LorentzRatesPerCharge<T> secular_lorentz_rates_per_charge(const T& a_m, const T& eta, const T& n, const T& cos_i,
                                                          const T& cos_2g, const Environment& env) {
  const T eta2 = eta * eta;
  const T inv_eta = 1.0 / eta;
  const T inv_eta3 = inv_eta * inv_eta * inv_eta;
  const T w = env.earth_rotation_rad_s / n;
  const T k = env.dipole_sign() * env.dipole_T_m3 / (a_m * a_m * a_m);
  const T& c = cos_i;
  const T c2 = c * c;
  const T inv_one_plus_eta = 1.0 / (1.0 + eta);
  LorentzRatesPerCharge<T> r;
  r.hdot = k * (-inv_eta3 + w * (c * inv_eta) * (1.0 - (1.0 - eta) * inv_one_plus_eta * cos_2g));
  r.gdot = k * (3.0 * c * inv_eta3 -
                (w * inv_eta) * (c2 + (c2 * (eta2 - eta - 1.0) + eta) * (inv_one_plus_eta * inv_one_plus_eta) * cos_2g));
  return r;
}

template <class T>
LorentzRatesPerCharge<T> secular_lorentz_rates_per_charge(const OrbitT<T>& o, const Environment& env) {
  using std::cos;
  using std::sqrt;
  return secular_lorentz_rates_per_charge(o.a_m, T(sqrt(1.0 - o.e * o.e)), mean_motion(o.a_m, env.mu_m3_s2),
                                          T(cos(o.i_rad)), T(cos(2.0 * o.g_rad)), env);
}

}  // namespace qbal

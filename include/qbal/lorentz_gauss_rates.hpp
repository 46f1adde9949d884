#pragma once
// Gamma_x: the instantaneous Gauss-equation rate of each element x in {a, e, i, h, g} caused by
// the Lorentz force per unit charge, at one point of the unperturbed orbit. A charge history q(M)
// drives element x at <q Gamma_x> on average (charge_profile.hpp). Made of the actual force
// (forces.hpp) and the one copy of the Gauss equations (gauss_equations.hpp). SI: m/s, 1/s and
// rad/s per C/kg.
#include "qbal/elements.hpp"
#include "qbal/environment.hpp"
#include "qbal/orbit.hpp"

namespace qbal {

// At eccentric anomaly E (rad) on the orbit whose perifocal frame is `frame`. The charge-profile
// solver works in E: M = E - e sin E needs no Kepler solve, and dM = (1 - e cos E) dE.
// Singular places as gauss_rates: Gamma_g has 1/e, Gamma_h and Gamma_g have 1/sin i.
ElementRates lorentz_gauss_rates_at_eccentric_anomaly(const Orbit& orbit, const PerifocalFrame<double>& frame,
                                                      const Environment& env, double eccentric_anomaly_rad);

// At mean anomaly M (rad). Throws InputError for a non-finite M or e outside [0, 1).
ElementRates lorentz_gauss_rates(const Orbit& orbit, const Environment& env, double mean_anomaly_rad);

// The co-rotating field does work F . v = omega_E z . (r x F) for any charge history, so
// E - omega_E L_z (specific energy minus omega_E times the z angular momentum) is conserved and
// c_a Gamma_a + c_e Gamma_e + c_i Gamma_i = 0 at every point of the orbit, with
//   c_a = mu / (2 a^2) - omega_E sqrt(mu) cos i (1 - e^2) / (2 sqrt(p)),
//   c_e = omega_E sqrt(mu) cos i a e / sqrt(p),   c_i = omega_E sqrt(mu p) sin i,   p = a (1 - e^2).
// This is why a, e and i cannot be held together (charge_profile.hpp).
struct EnergyMomentumRelation {
  double c_a;  // J/kg per m: d(E - omega_E L_z) = c_a da + c_e de + c_i di
  double c_e;  // J/kg
  double c_i;  // J/kg per rad
};
EnergyMomentumRelation energy_momentum_relation(const Orbit& orbit, const Environment& env);

}  // namespace qbal

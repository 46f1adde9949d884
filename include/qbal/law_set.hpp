#pragma once
// The three law sets behind one interface.
#include <string_view>

#include "qbal/averaged_rates.hpp"
#include "qbal/orbit.hpp"
#include "qbal/quadrature_laws.hpp"

namespace qbal {

enum class LawSet {
  secular,     // closed-form time averages (srp_laws.hpp, lorentz_laws.hpp): the default
  paper,       // the paper's printed equations (paper_laws.hpp)
  quadrature,  // numerical averages of the actual forces (quadrature_laws.hpp): the referee
};

std::string_view to_string(LawSet law_set);
// Throws InputError naming `field` for anything but "secular", "paper" or "quadrature".
LawSet parse_law_set(std::string_view text, std::string_view field = "model");

// Averaged rates of the chosen law set. Does not validate: callers validate the orbit first
// (evaluation.hpp does). `quadrature` selects the average of the quadrature law set only.
AveragedRates averaged_rates(LawSet law_set, const Orbit& orbit, const Environment& env,
                             const QuadratureOptions& quadrature = {});

// The secular law set alone, templated for automatic differentiation.
template <class T>
AveragedRatesT<T> secular_rates(const OrbitT<T>& orbit, const Environment& env);

}  // namespace qbal

#include "qbal/lorentz_laws.hpp"
#include "qbal/srp_laws.hpp"

namespace qbal {

// The secular law set from the orbit's angles (orbit_angles(orbit)) and the obliquity's
// trigonometry (obliquity_trig(env)), for callers that compute those for many orbits at once
// (batch_peak.hpp). The two laws share their trigonometry, eta and n: this is the hot path of
// maps and solvers.
template <class T>
AveragedRatesT<T> secular_rates(const OrbitT<T>& orbit, const OrbitAngles<T>& angles, const ObliquityTrig& obliquity,
                                const Environment& env) {
  using std::sqrt;
  const T eta = sqrt(1.0 - orbit.e * orbit.e);
  const T n = mean_motion(orbit.a_m, env.mu_m3_s2);
  const T cos_2g = (angles.cos_g - angles.sin_g) * (angles.cos_g + angles.sin_g);
  const auto srp = secular_srp_rates(orbit, angles, eta, n, obliquity, env);
  const auto lorentz = secular_lorentz_rates_per_charge(orbit.a_m, eta, n, angles.cos_i, cos_2g, env);
  return {srp.hdot, srp.gdot, lorentz.hdot, lorentz.gdot};
}

}  // namespace qbal

template <class T>
qbal::AveragedRatesT<T> qbal::secular_rates(const OrbitT<T>& orbit, const Environment& env) {
  return secular_rates(orbit, orbit_angles(orbit), obliquity_trig(env), env);
}

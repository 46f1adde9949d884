#pragma once
// The size of the terms an SRP rate is made of, per element: the bound of the instantaneous Gauss
// rate under an acceleration of magnitude R_c (every direction cosine replaced by 1). With a
// shadow the averages are integrals over arcs, which need not shrink with e or sin g the way the
// sunlit averages do, so errors are measured against these bounds.
#include <cmath>

#include "qbal/elements.hpp"
#include "qbal/environment.hpp"
#include "qbal/orbit.hpp"

namespace qbal::test_support {

inline ElementRates srp_term_scales(const Orbit& o, const Environment& env) {
  const double eta = std::sqrt(1.0 - o.e * o.e);
  const double n = mean_motion(o.a_m, env.mu_m3_s2);
  const double rc = env.srp_accel_m_s2;
  ElementRates s;
  s.a_m_s = 2.0 * rc * (1.0 + o.e) / (n * eta);
  s.e_per_s = 3.0 * rc * eta / (n * o.a_m);
  s.i_rad_s = rc * (1.0 + o.e) / (n * o.a_m * eta);
  s.h_rad_s = s.i_rad_s / std::abs(std::sin(o.i_rad));
  s.g_rad_s = rc * eta * (2.0 + 1.0 / (1.0 - o.e)) / (n * o.a_m * o.e) + std::abs(std::cos(o.i_rad)) * s.h_rad_s;
  return s;
}

// max over the elements of |x - y| / scale.
inline double worst_scaled_difference(const ElementRates& x, const ElementRates& y, const ElementRates& scale) {
  double worst = 0.0;
  for (const Element el : all_elements) worst = std::max(worst, std::abs(x[el] - y[el]) / scale[el]);
  return worst;
}

}  // namespace qbal::test_support

#pragma once
// Orbits where the secular Lorentz rate per q of one element vanishes (no authority, balance.hpp),
// found by root-finding in i: one definition for the tests of each path that classifies them.
#include <boost/math/tools/roots.hpp>
#include <cstdint>

#include "qbal/environment.hpp"
#include "qbal/lorentz_laws.hpp"
#include "qbal/orbit.hpp"

namespace qbal::test_support {

// The inclination (deg) in [lo_deg, hi_deg] where the rate of h (node) or g vanishes, h = 10 deg.
inline double inclination_of_no_authority(double a_km, double e, double g_deg, bool node, double lo_deg,
                                          double hi_deg) {
  const Environment env;
  const auto rate = [&](double i_deg) {
    const auto r = secular_lorentz_rates_per_charge(orbit_from_km_deg(a_km, e, i_deg, 10.0, g_deg), env);
    return node ? r.hdot : r.gdot;
  };
  boost::uintmax_t iterations = 200;
  const auto bracket = boost::math::tools::toms748_solve(rate, lo_deg, hi_deg,
                                                         boost::math::tools::eps_tolerance<double>(), iterations);
  return 0.5 * (bracket.first + bracket.second);
}

}  // namespace qbal::test_support

#pragma once
// The charge profiles' worked point (the reference figures): a = 7100 km, e = 0.05,
// i = 45 deg, h = 0.7 rad, g = 1.1 rad, the paper's dipole polarity (m = +z).
#include "qbal/environment.hpp"
#include "qbal/orbit.hpp"
#include "qbal/units.hpp"

namespace qbal::testing {

inline const Orbit worked_orbit{7100e3, 0.05, units::deg_to_rad(45.0), 0.7, 1.1};

inline Environment paper_env() {
  Environment env;
  env.dipole = DipolePolarity::paper;
  return env;
}

}  // namespace qbal::testing

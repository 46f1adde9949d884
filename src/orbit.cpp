#include "qbal/orbit.hpp"

#include <fmt/format.h>

#include "qbal/errors.hpp"

namespace qbal {

Orbit orbit_from_km_deg(double a_km, double e, double i_deg, double h_deg, double g_deg) {
  return {units::km_to_m(a_km), e, units::deg_to_rad(i_deg), units::deg_to_rad(h_deg),
          units::deg_to_rad(g_deg)};
}

void validate(const Orbit& o, const Environment& env) {
  const double a_km = units::m_to_km(o.a_m);
  if (!std::isfinite(o.a_m) || o.a_m <= 0.0) throw InputError("a_km", a_km, "a finite number > 0 (km)");
  if (!std::isfinite(o.e) || o.e < 0.0 || o.e >= 1.0)
    throw InputError("e", o.e, "a number in [0, 1): qbal treats closed orbits only");
  const double i_deg = units::rad_to_deg(o.i_rad);
  if (!std::isfinite(o.i_rad) || o.i_rad < 0.0 || o.i_rad > units::pi)
    throw InputError("i_deg", i_deg, "a number in [0, 180] deg");
  if (!std::isfinite(o.h_rad)) throw InputError("h_deg", units::rad_to_deg(o.h_rad), "a finite angle (deg)");
  if (!std::isfinite(o.g_rad)) throw InputError("g_deg", units::rad_to_deg(o.g_rad), "a finite angle (deg)");
  const double perigee_m = o.a_m * (1.0 - o.e);
  if (perigee_m < env.earth_radius_m)
    throw InputError("a_km", a_km,
                     fmt::format("a perigee radius a(1 - e) of at least the Earth's radius {} km; "
                                 "with e = {} it is {} km",
                                 units::m_to_km(env.earth_radius_m), o.e, units::m_to_km(perigee_m)));
}

}  // namespace qbal

#include "qbal/orbit.hpp"

#include <fmt/format.h>

#include "qbal/elements.hpp"
#include "qbal/errors.hpp"

namespace qbal {

Orbit orbit_from_km_deg(double a_km, double e, double i_deg, double h_deg, double g_deg) {
  return {units::km_to_m(a_km), e, units::deg_to_rad(i_deg), units::deg_to_rad(h_deg),
          units::deg_to_rad(g_deg)};
}

void validate(const Orbit& o, const Environment& env) {
  const std::array<double, element_count> elements{o.a_m, o.e, o.i_rad, o.h_rad, o.g_rad};
  for (const Element el : all_elements) validate_element(el, elements[index(el)], elements[index(el)]);
  const double a_km = units::m_to_km(o.a_m);
  const double perigee_m = o.a_m * (1.0 - o.e);
  if (perigee_m < env.earth_radius_m)
    throw InputError("a_km", a_km,
                     fmt::format("a perigee radius a(1 - e) of at least the Earth's radius {} km; "
                                 "with e = {} it is {} km",
                                 units::m_to_km(env.earth_radius_m), o.e, units::m_to_km(perigee_m)));
}

}  // namespace qbal

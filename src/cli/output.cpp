#include "output.hpp"

#include <fmt/format.h>

#include "qbal/errors.hpp"
#include "qbal/number_text.hpp"

namespace qbal::cli {

SunWindow parse_sun_window_deg(std::string_view text, std::string_view field) {
  const auto degrees = parse_number_or_range(text);
  if (!degrees)
    throw InputError(std::string(field), std::string(text), "a number T or a window LO:HI in degrees, e.g. 0 or 0:360");
  // Judged in degrees as typed, as batch rows and Python judge theirs: the flag and the text the user typed.
  if (const auto why = sun_window_refusal_deg(degrees->first, degrees->second))
    throw InputError(std::string(field), std::string(text), *why);
  return {units::deg_to_rad(degrees->first), units::deg_to_rad(degrees->second)};
}

nlohmann::json json_or_null(const std::optional<double>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

nlohmann::json environment_json(const Environment& env) {
  return {{"mu_km3_s2", env.mu_m3_s2 / 1e9},
          {"dipole_T_km3", env.dipole_T_m3 / 1e9},
          {"earth_rotation_rad_s", env.earth_rotation_rad_s},
          {"obliquity_deg", degrees_shown(env.obliquity_rad)},
          {"earth_radius_km", units::m_to_km(env.earth_radius_m)},
          {"srp_accel_m_s2", env.srp_accel_m_s2},
          {"dipole", std::string(to_string(env.dipole))}};
}

std::string format_optional(const std::optional<double>& value) {
  return value ? fmt::format("{:.6e}", without_negative_zero(*value)) : std::string("undefined");
}

std::string format_charge(const Charge& charge) {
  return charge.q_C_kg ? format_optional(charge.q_C_kg) : std::string(to_string(charge.status));
}

double deg_per_year(double rate_rad_s) { return without_negative_zero(units::rad_to_deg(rate_rad_s) * seconds_per_year); }

RateUnit rate_unit(Element x) {
  switch (x) {
    case Element::a: return {"m/s", "m_s"};
    case Element::e: return {"1/s", "per_s"};
    case Element::i:
    case Element::h:
    case Element::g: return {"rad/s", "rad_s"};
  }
  return {};
}

std::string orbit_text(const Orbit& orbit) {
  return fmt::format("a = {} km, e = {}, i = {} deg, h = {} deg, g = {} deg", units::m_to_km(orbit.a_m),
                     without_negative_zero(orbit.e), degrees_shown(orbit.i_rad), degrees_shown(orbit.h_rad),
                     degrees_shown(orbit.g_rad));
}

nlohmann::json orbit_json(const Orbit& orbit) {
  const std::array<double, element_count> si{orbit.a_m, orbit.e, orbit.i_rad, orbit.h_rad, orbit.g_rad};
  nlohmann::json out = nlohmann::json::object();
  for (const Element x : all_elements) out[std::string(element_key(x))] = edge_units_shown(x, si[index(x)]);
  return out;
}

UserRate user_rate(Element x, double rate_si) {
  switch (x) {
    case Element::a: return {without_negative_zero(rate_si * seconds_per_day), "m/day"};
    case Element::e: return {without_negative_zero(rate_si * seconds_per_year), "1/yr"};
    case Element::i:
    case Element::h:
    case Element::g: return {deg_per_year(rate_si), "deg/yr"};
  }
  return {};
}

std::string drift_text(Element x, double rate_si) {
  const UserRate user = user_rate(x, rate_si);
  return fmt::format("{:.6e} {:<5} ({:.6g} {})", without_negative_zero(rate_si), rate_unit(x).text, user.value, user.unit);
}

}  // namespace qbal::cli

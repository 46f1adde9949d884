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

namespace {
constexpr double seconds_per_day = 86400.0;
constexpr double seconds_per_year = 365.25 * seconds_per_day;
}  // namespace

double deg_per_year(double rate_rad_s) { return without_negative_zero(units::rad_to_deg(rate_rad_s) * seconds_per_year); }

std::string drift_text(Element x, double rate_si) {
  rate_si = without_negative_zero(rate_si);
  switch (x) {
    case Element::a: return fmt::format("{:.6e} m/s   ({:.6g} m/day)", rate_si, rate_si * seconds_per_day);
    case Element::e: return fmt::format("{:.6e} 1/s   ({:.6g} 1/yr)", rate_si, rate_si * seconds_per_year);
    case Element::i:
    case Element::h:
    case Element::g: return fmt::format("{:.6e} rad/s ({:.6g} deg/yr)", rate_si, deg_per_year(rate_si));
  }
  return "";
}

}  // namespace qbal::cli

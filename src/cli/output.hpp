#pragma once
// Shared pieces of the command-line front: number parsing with field-naming errors, JSON helpers
// and the exit-status contract (0 result produced, 2 bad input, 3 solver or internal failure).
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "qbal/balance.hpp"
#include "qbal/elements.hpp"
#include "qbal/environment.hpp"
#include "qbal/number_text.hpp"
#include "qbal/orbit.hpp"
#include "qbal/peak.hpp"

namespace qbal::cli {

inline constexpr int exit_ok = 0;
inline constexpr int exit_bad_input = 2;
inline constexpr int exit_failure = 3;

// Parses "T" or "LO:HI" (degrees) into a window; throws InputError naming `field`.
SunWindow parse_sun_window_deg(std::string_view text, std::string_view field);

// null for an empty optional, the number otherwise.
nlohmann::json json_or_null(const std::optional<double>& value);

// `j` as text (nlohmann's dump with `indent`), every -0 written as 0 (number_text.hpp's rule): the
// one writer of qbal's JSON, so that no output reads "-0.0" whatever computed the zero.
template <class Json>
std::string json_text(Json j, int indent = -1) {
  const auto positive_zeros = [](auto& self, Json& node) -> void {
    if (node.is_number_float()) node = without_negative_zero(node.template get<double>());
    else if (node.is_structured())
      for (auto& child : node) self(self, child);
  };
  positive_zeros(positive_zeros, j);
  return j.dump(indent);
}

// The constants in force, in edge units, for every output's record.
nlohmann::json environment_json(const Environment& env);

// "1.234567e-05" style, or the status token where a charge is undefined.
std::string format_charge(const Charge& charge);
std::string format_optional(const std::optional<double>& value);

inline constexpr double seconds_per_day = 86400.0;
inline constexpr double seconds_per_year = 365.25 * seconds_per_day;  // a Julian year

// An angle's drift (rad/s) in deg/yr (a Julian year), the unit a designer reads.
double deg_per_year(double rate_rad_s);

// The SI unit of an element's rate: for people ("m/s", "1/s", "rad/s") and in column names
// ("m_s", "per_s", "rad_s", as in ElementRates' fields).
struct RateUnit {
  std::string_view text;
  std::string_view key;
};
RateUnit rate_unit(Element x);

// "a = 6878 km, e = 0.001, i = 45 deg, h = 181.3944467 deg, g = 89.18342452 deg".
std::string orbit_text(const Orbit& orbit);
// {"a_km": 6878, "e": 0.001, "i_deg": 45, "h_deg": 180, "g_deg": 270}: the element table's keys and
// edge units (edge_units_shown), as eval, figures and propagate write an orbit they were given.
// An optimum is written unrounded instead (orbit_json(const Summary&), summary_json.hpp).
nlohmann::json orbit_json(const Orbit& orbit);

// A rate of one element in the unit a designer reads: m/day for a, 1/yr for e, deg/yr for the
// angles (a Julian year).
struct UserRate {
  double value;
  std::string_view unit;
};
UserRate user_rate(Element x, double rate_si);

// A drift of one element in SI and in the unit a designer reads: m/day for a, 1/yr for e,
// deg/yr for the angles, e.g. "-5.686371e-03 m/s   (-491.302 m/day)".
std::string drift_text(Element x, double rate_si);

}  // namespace qbal::cli

#pragma once
// The five Keplerian elements by index, and a rate of each: the one small header every law,
// solver and output names them through (in this order everywhere: a, e, i, h, g).
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string_view>

#include "qbal/units.hpp"

namespace qbal {

enum class Element : std::size_t { a = 0, e = 1, i = 2, h = 3, g = 4 };
inline constexpr std::size_t element_count = 5;
inline constexpr std::array<Element, element_count> all_elements{Element::a, Element::e, Element::i, Element::h,
                                                                 Element::g};

constexpr std::size_t index(Element element) { return static_cast<std::size_t>(element); }

// The values an element may take, in its user unit (km, deg, or none for e).
struct ElementDomain {
  double min = -std::numeric_limits<double>::infinity();
  bool min_open = false;
  double max = std::numeric_limits<double>::infinity();
  bool max_open = false;
  double max_span = std::numeric_limits<double>::infinity();  // the widest free range [lo, hi] allowed

  bool contains(double user) const {
    return std::isfinite(user) && (min_open ? user > min : user >= min) && (max_open ? user < max : user <= max);
  }
};

// What every front (problem file, eval flags, batch columns) and every output says of an element.
struct ElementInfo {
  Element element;
  std::string_view key;       // in files, columns and JSON: "a_km", "e", "i_deg", "h_deg", "g_deg"
  std::string_view symbol;    // in text and plot labels: "a", "e", "i", "h", "g"
  std::string_view name;      // for readers from other tools: h is the RAAN, g the argument of perigee
  std::string_view unit;      // the user unit: "km", "" or "deg"
  double (*to_user)(double);  // SI -> user unit (units.hpp's conversions, bit for bit)
  double (*to_si)(double);    // user unit -> SI
  ElementDomain domain;       // in the user unit
  std::string_view allowed;   // the domain in words, as every error message says it
};

namespace element_units {
constexpr double same(double value) { return value; }
}  // namespace element_units

inline constexpr std::array<ElementInfo, element_count> element_table{{
    {Element::a, "a_km", "a", "semi-major axis", "km", units::m_to_km, units::km_to_m,
     // 1e9 km is 600 times the Earth's Hill sphere: above it n a^3 overflows the laws' arithmetic.
     {.min = 0.0, .min_open = true, .max = 1e9}, "a number in (0, 1e9] (km)"},
    {Element::e, "e", "e", "eccentricity", "", element_units::same, element_units::same,
     {.min = 0.0, .max = 1.0, .max_open = true}, "a number in [0, 1): qbal treats closed orbits only"},
    {Element::i, "i_deg", "i", "inclination", "deg", units::rad_to_deg, units::deg_to_rad,
     {.min = 0.0, .max = 180.0}, "a number in [0, 180] deg"},
    {Element::h, "h_deg", "h", "RAAN (right ascension of the ascending node)", "deg", units::rad_to_deg,
     units::deg_to_rad, {.max_span = 360.0}, "a finite angle (deg)"},
    {Element::g, "g_deg", "g", "argument of perigee", "deg", units::rad_to_deg, units::deg_to_rad,
     {.max_span = 360.0}, "a finite angle (deg)"},
}};

constexpr const ElementInfo& element_info(Element element) { return element_table[index(element)]; }
constexpr std::string_view element_key(Element element) { return element_info(element).key; }

// SI value <-> user-unit value (km, deg) of one element.
// (Not named si_value: <signal.h> defines that as a macro.)
constexpr double to_edge_units(Element element, double value_si) { return element_info(element).to_user(value_si); }
constexpr double from_edge_units(Element element, double value_edge) { return element_info(element).to_si(value_edge); }
// An element in edge units for output, the same in every front (CLI, Python): angles through
// degrees_shown (number_text.hpp), so that 45 deg prints as 45; the others as to_edge_units.
double edge_units_shown(Element element, double value_si);

// The element whose key is `key`; throws InputError naming `field` for an unknown key.
Element parse_element(std::string_view key, std::string_view field);

// The one check of an element's domain: throws InputError (field: the element's key, the value in
// user units, allowed: ElementInfo::allowed) unless [lo_si, hi_si] lies in the domain, with
// lo <= hi and at most max_span wide. A fixed element has lo == hi.
void validate_element(Element element, double lo_si, double hi_si);
// The same check of [lo, hi] in user units (km, deg), for a front to call before converting: a
// value the conversion would overflow (1e308 km) is shown as given, not as inf.
void validate_element_edge(Element element, double lo, double hi);

// A rate of each element, SI: da/dt in m/s, de/dt in 1/s, di/dt, dh/dt and dg/dt in rad/s.
struct ElementRates {
  double a_m_s = 0.0;
  double e_per_s = 0.0;
  double i_rad_s = 0.0;
  double h_rad_s = 0.0;
  double g_rad_s = 0.0;

  double operator[](Element element) const {
    switch (element) {
      case Element::a: return a_m_s;
      case Element::e: return e_per_s;
      case Element::i: return i_rad_s;
      case Element::h: return h_rad_s;
      case Element::g: return g_rad_s;
    }
    return 0.0;  // unreachable: every enumerator is handled
  }
};

}  // namespace qbal

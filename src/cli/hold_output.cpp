#include "hold_output.hpp"

#include <fmt/format.h>

#include <string>

namespace qbal::cli {

namespace {

constexpr double seconds_per_day = 86400.0;
constexpr double seconds_per_year = 365.25 * seconds_per_day;

// A drift in SI and in the unit a designer reads: m/day for a, 1/yr for e, deg/yr for the angles.
std::string drift_text(Element x, double rate_si) {
  switch (x) {
    case Element::a: return fmt::format("{:.6e} m/s   ({:.6g} m/day)", rate_si, rate_si * seconds_per_day);
    case Element::e: return fmt::format("{:.6e} 1/s   ({:.6g} 1/yr)", rate_si, rate_si * seconds_per_year);
    case Element::i:
    case Element::h:
    case Element::g:
      return fmt::format("{:.6e} rad/s ({:.6g} deg/yr)", rate_si, units::rad_to_deg(rate_si) * seconds_per_year);
  }
  return "";
}

}  // namespace

void print_hold_profile(const ChargeProfile& p) {
  fmt::print("\nhold {} with a {} charge (sun longitude {:.6g} deg):\n", p.held.to_string(), to_string(p.family),
             units::rad_to_deg(p.sun_longitude_rad));
  if (p.status != ProfileStatus::ok) {
    fmt::print("  unholdable ({}): {}\n", to_string(p.status), p.reason);
    return;
  }
  fmt::print("  least peak |q|          {:.7g} C/kg\n", p.peak_C_kg);
  if (p.switch_mean_anomalies_rad.empty()) {
    fmt::print("  charge                  {:.7g} C/kg, constant along the orbit\n", p.sign_at_perigee * p.peak_C_kg);
  } else {
    std::string switches;
    for (const double m : p.switch_mean_anomalies_rad)
      switches += fmt::format("{}{:.4f}", switches.empty() ? "" : ", ", units::rad_to_deg(m));
    fmt::print("  switches at M           {} deg (q = {:+.7g} C/kg at perigee)\n", switches,
               p.sign_at_perigee * p.peak_C_kg);
    fmt::print("  fraction of orbit at +t {:.6f}\n", p.fraction_positive);
  }
  fmt::print("  drift that remains (Lorentz + SRP):\n");
  for (const Element x : all_elements)
    fmt::print("    {} {}{}\n", element_info(x).symbol, drift_text(x, p.residual_rates[x]),
               p.held.contains(x) ? "   held" : "");
}

}  // namespace qbal::cli

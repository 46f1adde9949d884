#include "hold_output.hpp"

#include <fmt/format.h>

#include <string>

#include "output.hpp"

namespace qbal::cli {

void print_hold_profile(const ChargeProfile& p) {
  // The shadow is named only when modelled, so that the sunlit block reads as before.
  const std::string shadow = p.shadow == ShadowModel::none ? "" : fmt::format(", {} shadow", to_string(p.shadow));
  fmt::print("\nhold {} with a {} charge (sun longitude {:.6g} deg{}):\n", p.held.to_string(), to_string(p.family),
             degrees_shown(p.sun_longitude_rad), shadow);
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

#include "qbal/vanishing_drift.hpp"

#include <fmt/format.h>

#include "qbal/peak.hpp"

namespace qbal {

std::optional<double> srp_charge_scale_C_kg(const Objective& objective, LawSet law_set, ShadowModel shadow,
                                            const Orbit& orbit, const Environment& env) {
  return objective_peak(objective, law_set, shadow, orbit, env, SunWindow::full_year()).charge.q_C_kg;
}

bool srp_drift_vanishes(const std::optional<double>& peak_C_kg, const std::optional<double>& scale_C_kg) {
  // A zero scale (R_c = 0, or h at h = 0 under the paper's laws) is a charge zero at every date:
  // its own scale, not a zero of a drift that a window of dates would escape.
  return peak_C_kg && scale_C_kg && *scale_C_kg > 0.0 && *peak_C_kg <= srp_noise_floor_C_kg(*scale_C_kg);
}

std::string describe_vanishing_drift(double peak_C_kg, double scale_C_kg, std::string_view window_spelling) {
  return fmt::format(
      "the SRP drift vanishes here: {:.4g} C/kg is at or below the noise floor {:.4g} C/kg ({:g} of this orbit's SRP "
      "scale, {:.4g} C/kg, the same charge's peak over a full year of sun longitudes), so at this date no charge "
      "is needed and the value is rounding and tolerance; a window of dates ({}) asks the meaningful question",
      peak_C_kg, srp_noise_floor_C_kg(scale_C_kg), srp_drift_vanishes_fraction, scale_C_kg, window_spelling);
}

}  // namespace qbal

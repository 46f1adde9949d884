#include "summary_json.hpp"

#include <array>
#include <string>

#include "output.hpp"
#include "qbal/vanishing_drift.hpp"

namespace qbal::cli {

// Unrounded, unlike the degrees of typed inputs: the optimum is data, and evaluating it again
// must give its objective bit for bit. The batch and limits outputs print the same numbers.
nlohmann::json orbit_json(const Summary& s) {
  nlohmann::json orbit;
  for (const Element element : all_elements)
    orbit[std::string(element_key(element))] = s.orbit_edge_units[index(element)];
  return orbit;
}

nlohmann::json peaks_json(const PeakBalancingCharges& peaks) {
  return {{"q_h", json_or_null(peaks.q_h.q_C_kg)}, {"q_g", json_or_null(peaks.q_g.q_C_kg)}, {"q", json_or_null(peaks.q.q_C_kg)}};
}

nlohmann::json constraints_json(const std::vector<ConstraintReport>& constraints) {
  nlohmann::json out = nlohmann::json::array();
  for (const ConstraintReport& c : constraints)
    out.push_back({{"name", c.name}, {"units", c.units}, {"value", json_or_null(c.value)}, {"limit", c.limit},
                   {"active", c.active}, {"satisfied", c.satisfied}});
  return out;
}

nlohmann::json verification_json(const Verification& v) {
  const bool ran = v.skipped.empty();
  return {{"status", verification_status(v)},
          {"model", ran ? nlohmann::json(to_string(v.law_set)) : nlohmann::json(nullptr)},
          {"objective_C_kg", json_or_null(v.objective_C_kg)},
          {"difference_C_kg", json_or_null(v.difference_C_kg)},
          {"relative_difference", json_or_null(v.relative_difference)},
          {"skipped", ran ? nlohmann::json(nullptr) : nlohmann::json(v.skipped)}};
}

nlohmann::json srp_drift_json(bool vanishes, const std::optional<double>& scale_C_kg) {
  const std::optional<double> floor =
      scale_C_kg ? std::optional<double>(srp_noise_floor_C_kg(*scale_C_kg)) : std::nullopt;
  return {{"vanishes", vanishes}, {"scale_C_kg", json_or_null(scale_C_kg)}, {"noise_floor_C_kg", json_or_null(floor)}};
}

}  // namespace qbal::cli

#pragma once
// The parts of an optimization Summary (optimizer.hpp) that `qbal optimize --json` and the
// limits records both print, so that the two spell them alike: edge units, C/kg, null where a
// value is undefined.
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "qbal/optimizer.hpp"

namespace qbal::cli {

// {"a_km", "e", "i_deg", "h_deg", "g_deg"} of the reported orbit.
nlohmann::json orbit_json(const Summary& s);
// {"q_h", "q_g", "q"} in C/kg, null where undefined.
nlohmann::json peaks_json(const PeakBalancingCharges& peaks);
// One object per constraint: name, units, value, limit, active, satisfied.
nlohmann::json constraints_json(const std::vector<ConstraintReport>& constraints);
// {"status", "model", "objective_C_kg", "difference_C_kg", "relative_difference", "skipped"}: the
// optimum re-evaluated by the referee, and how far that is from the reported objective. status is
// "ran", or "skipped" (model and the numbers null, skipped saying why) where no referee ran: a
// charge profile is the same under every law set, so naming one would claim a check never made.
nlohmann::json verification_json(const Verification& v);
// {"vanishes", "scale_C_kg", "noise_floor_C_kg"}: whether a least charge or peak is a zero of the
// SRP drift (vanishing_drift.hpp), against the orbit's SRP scale and its noise floor (null where
// the scale is undefined). eval prints it for its peak, optimize, limits and batch for the optimum.
nlohmann::json srp_drift_json(bool vanishes, const std::optional<double>& scale_C_kg);

}  // namespace qbal::cli

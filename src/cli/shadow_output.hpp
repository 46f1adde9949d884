#pragma once
// The shadow block of `qbal eval --shadow cylindrical|conical`: the charges of
// qbal::shadow_charges (shadow_evaluation.hpp: SRP's drift of all five elements and the constant
// balancing charges at the window's first date, the peaks of |q_h| and |q_g| over the window),
// and where the orbit enters and leaves the shadow at that date. Always from the secular laws,
// whatever --model says of the sunlit table.
#include <nlohmann/json.hpp>
#include <vector>

#include "qbal/eclipse.hpp"
#include "qbal/evaluation.hpp"
#include "qbal/shadow_evaluation.hpp"

namespace qbal::cli {

// One shadow boundary in the anomalies counted from perigee (deg, in [0, 360)).
struct ShadowBoundary {
  double eccentric_anomaly_deg = 0.0;
  double true_anomaly_deg = 0.0;
  double mean_anomaly_deg = 0.0;
};

// One run of umbra or of penumbra along the orbit.
struct ShadowArc {
  Illumination light = Illumination::umbra;
  ShadowBoundary entry;
  ShadowBoundary exit;
};

struct ShadowEvaluation : ShadowCharges {
  Orbit orbit;
  std::vector<ShadowArc> arcs;  // at the window's first date, in orbit order; empty: always lit
  int tangencies = 0;           // grazing contacts (no arc)
};

// Computes everything the block prints; the request must be valid (evaluate() validated it).
ShadowEvaluation evaluate_shadow(const EvaluationRequest& request, ShadowModel model);

void print_shadow_block(const ShadowEvaluation& shadow);  // text, to stdout
nlohmann::json shadow_json(const ShadowEvaluation& shadow);

}  // namespace qbal::cli

#pragma once
// The shadow block of `qbal eval --shadow cylindrical|conical`: at the window's first date, the
// shadow fraction, where the orbit enters and leaves the shadow, SRP's drift of all five elements
// and the constant balancing charges with the shadow; over the window, the peaks of |q_h| and
// |q_g| with the shadow. Always from the secular SRP laws over the lit arcs (srp_rates.hpp) and
// the secular Lorentz law, whatever --model says of the sunlit table.
#include <nlohmann/json.hpp>
#include <vector>

#include "qbal/balance.hpp"
#include "qbal/eclipse.hpp"
#include "qbal/evaluation.hpp"
#include "qbal/shadow.hpp"
#include "qbal/shadow_peak.hpp"
#include "qbal/srp_rates.hpp"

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

struct ShadowEvaluation {
  ShadowModel model = ShadowModel::none;
  Orbit orbit;
  double sun_longitude_rad = 0.0;  // the window's first date
  SrpElementRatesResult srp;       // rates and shadow fraction at that date
  std::vector<ShadowArc> arcs;        // in orbit order; empty: always lit
  int tangencies = 0;                 // grazing contacts (no arc)
  BalancingCharges at_lo;             // constant q_h, q_g at that date, with statuses
  ShadowPeakCharges peak;             // over the window; read only where at_lo's status is ok
};

// Computes everything the block prints; the request must be valid (evaluate() validated it).
ShadowEvaluation evaluate_shadow(const EvaluationRequest& request, ShadowModel model);

void print_shadow_block(const ShadowEvaluation& shadow);  // text, to stdout
nlohmann::json shadow_json(const ShadowEvaluation& shadow);

}  // namespace qbal::cli

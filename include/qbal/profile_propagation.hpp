#pragma once
// A charge profile applied in the propagation referee as a designer would fly it: planned from the
// osculating elements, applied as a function of the osculating mean anomaly, and re-planned every
// few orbits as the elements drift and the sun moves. What `qbal propagate` runs and the
// verification tests referee. SI: m, s, rad, C/kg.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "qbal/charge_profile.hpp"
#include "qbal/environment.hpp"
#include "qbal/orbit.hpp"
#include "qbal/propagation.hpp"
#include "qbal/shadow.hpp"

namespace qbal {

// The sun's mean motion in longitude: one turn per Julian year, rad/s.
inline constexpr double sun_mean_motion_rad_s = units::two_pi / (365.25 * 86400.0);

struct ProfilePropagationSetup {
  Orbit initial;                          // osculating elements at t = 0
  double initial_mean_anomaly_rad = 0.0;  // at t = 0
  Environment env;
  // The elements the charge holds; nullopt for SRP alone (no charge), the run to compare with.
  std::optional<HeldSet> held;
  ChargeFamily family = ChargeFamily::switched;
  double sun_longitude_rad = 0.0;         // th at t = 0
  // dth/dt: sun_mean_motion_rad_s for the sun as it moves, 0 to hold it fixed. The propagation's
  // sun moves smoothly; each plan's history and predicted rates are for the sun at its middle.
  double sun_longitude_rate_rad_s = 0.0;
  ShadowModel shadow = ShadowModel::none;
  int orbits = 0;                         // the run: a whole number of plans
  // The history is planned at the osculating elements where each plan begins: every 2 orbits by
  // default, since SRP moves e and g enough over tens of orbits (e = 0.01 by 15% in 20 LEO
  // orbits) that a history planned once for the first orbit no longer holds the last.
  int orbits_per_plan = 2;
  int samples_per_orbit = 1;              // as in PropagationSetup
  double tolerance = 1e-12;               // as in PropagationSetup
  std::function<void()> plan_done;        // called after each plan's orbits, for progress; may be empty
};

// One plan: from when, the sun's longitude, and what was predicted for it.
struct ProfilePlan {
  double start_time_s = 0.0;
  double sun_longitude_rad = 0.0;        // where the sun stands at the plan's middle: what it is planned for
  Orbit planned_at;                       // the osculating elements the plan starts from
  std::optional<ChargeProfile> profile;   // with a held set; its status is ok
  ElementRates srp_rates;                 // SRP's secular drift at planned_at, th, the shadow
};

struct ProfilePropagation {
  // The osculating elements, samples_per_orbit per orbit of each plan (a plan's orbits are periods
  // of the a it starts from), t from 0.
  std::vector<ElementSample> samples;
  int samples_per_orbit = 1;
  std::vector<ProfilePlan> plans;
  // The plans' predictions, measured as the run is: each plan's secular rates held over it make a
  // path, and these are the slopes of the least-squares line through it at orbit_averages()'
  // times (with a fixed sun and steady elements, the plans' mean). SRP's drift, and the drift that
  // remains (Lorentz + SRP with a held set; SRP's alone without).
  ElementRates predicted_srp;
  ElementRates predicted_residual;

  // One sample per orbit (the first of each): what the referee measured on before orbit averages.
  std::vector<ElementSample> once_per_orbit() const;
  // Each orbit's time average of the osculating elements: the mean of its samples_per_orbit
  // samples (uniform in time), at the orbit's middle, h and g continued across 0 and 2 pi (so they
  // may leave [0, 2 pi)); mean_anomaly_rad is 0. With samples_per_orbit = 1 they are the samples
  // themselves. With 8 or more, a line through them does not see the sampling phase: at e = 0.7 the osculating a at perigee drifts by -8.7e-5 m/s under SRP alone, as the
  // orbit turns under the constant force, while its orbit average moves by -8e-9 m/s.
  std::vector<ElementSample> orbit_averages() const;
};

// Throws InputError as propagate_osculating_elements and solve_charge_profile do; for orbits
// above 100000 or orbits times samples_per_orbit above 1e7 (the run keeps every sample); for
// orbits_per_plan below 2 (the propagator runs two periods at least) or orbits not a positive
// multiple of it; for a non-finite sun longitude or rate; and for a plan whose profile is not ok,
// naming its status, the reason and when: no history holds the set at those elements.
ProfilePropagation propagate_with_profile(const ProfilePropagationSetup& setup);

}  // namespace qbal

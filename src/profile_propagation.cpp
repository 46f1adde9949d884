#include "qbal/profile_propagation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "qbal/errors.hpp"
#include "qbal/number_text.hpp"
#include "qbal/srp_rates.hpp"

namespace qbal {

namespace {

void validate_plan_setup(const ProfilePropagationSetup& s) {
  check_propagation_size(s.orbits, s.samples_per_orbit);  // the propagator checks one plan's; the run keeps all
  if (s.orbits_per_plan < 2)
    throw InputError("orbits per plan", static_cast<double>(s.orbits_per_plan),
                     "an integer of at least 2: the propagator runs two periods at least");
  if (s.orbits < s.orbits_per_plan || s.orbits % s.orbits_per_plan != 0)
    throw InputError("orbits", static_cast<double>(s.orbits),
                     "a positive multiple of the orbits per plan (" + std::to_string(s.orbits_per_plan) + ")");
  if (!std::isfinite(s.sun_longitude_rad))
    throw InputError("sun longitude th (rad)", s.sun_longitude_rad, "a finite angle");
  if (!std::isfinite(s.sun_longitude_rate_rad_s))
    throw InputError("sun longitude rate (rad/s)", s.sun_longitude_rate_rad_s, "a finite number");
}

// The drift the plans predict, measured as the run's is: each plan's rates (`rates`, or without it
// the drift that remains: the profile's residual, or SRP's alone) held over the plan make a path
// of the elements, and the same least-squares line is fitted through it at the orbit averages'
// times. With every plan alike that is the plans' rate; otherwise it weights them as the fit
// weights the run's orbits, the middle ones most.
ElementRates predicted_drift(const ProfilePropagation& run, double end_s, ElementRates ProfilePlan::*rates) {
  const auto rate_of = [&](const ProfilePlan& plan) {
    if (rates != nullptr) return plan.*rates;
    return plan.profile ? plan.profile->residual_rates : plan.srp_rates;
  };
  std::vector<ElementSample> path;
  for (const ElementSample& sample : run.orbit_averages()) {
    std::array<double, element_count> moved{};
    for (std::size_t p = 0; p < run.plans.size(); ++p) {
      const double begin = run.plans[p].start_time_s;
      const double end = p + 1 < run.plans.size() ? run.plans[p + 1].start_time_s : end_s;
      const double held_s = std::clamp(sample.time_s, begin, end) - begin;
      const ElementRates r = rate_of(run.plans[p]);
      // By index, not by a range-for over all_elements: GCC 12 at -O2 with the sanitizers sees a
      // sixth iteration there and refuses the build (-Warray-bounds, a false positive).
      for (std::size_t j = 0; j < element_count; ++j) moved[j] += r[all_elements[j]] * held_s;
    }
    // fit_secular_drift reads the path as elements: h and g move far less than pi between samples,
    // so its unwrapping leaves them alone.
    path.push_back({sample.time_s, {{moved[0], moved[1], moved[2], moved[3], moved[4]}, 0.0}});
  }
  return fit_secular_drift(path).rates();
}

}  // namespace

std::vector<ElementSample> ProfilePropagation::once_per_orbit() const {
  if (samples_per_orbit < 1) throw InternalError("a propagation with samples_per_orbit below 1");
  std::vector<ElementSample> out;
  for (std::size_t k = 0; k < samples.size(); k += static_cast<std::size_t>(samples_per_orbit)) out.push_back(samples[k]);
  return out;
}

std::vector<ElementSample> ProfilePropagation::orbit_averages() const {
  if (samples_per_orbit < 1) throw InternalError("a propagation with samples_per_orbit below 1");
  const auto per_orbit = static_cast<std::size_t>(samples_per_orbit);
  std::vector<ElementSample> out;
  std::array<double, element_count> previous{};
  for (std::size_t begin = 0; begin + per_orbit < samples.size(); begin += per_orbit) {
    std::array<double, element_count> mean{};
    for (std::size_t k = begin; k < begin + per_orbit; ++k) {
      const Orbit& o = samples[k].elements.orbit;
      std::array<double, element_count> v{o.a_m, o.e, o.i_rad, o.h_rad, o.g_rad};
      // h and g continued from the sample before, so that an orbit's mean does not straddle 2 pi.
      if (k > 0)
        for (const std::size_t j : {index(Element::h), index(Element::g)})
          v[j] = units::continued_angle(v[j], previous[j]);
      previous = v;
      for (std::size_t j = 0; j < element_count; ++j) mean[j] += v[j] / static_cast<double>(per_orbit);
    }
    const double middle_s = 0.5 * (samples[begin].time_s + samples[begin + per_orbit].time_s);
    out.push_back({middle_s, {{mean[0], mean[1], mean[2], mean[3], mean[4]}, 0.0}});
  }
  return out;
}

ProfilePropagation propagate_with_profile(const ProfilePropagationSetup& setup) {
  validate_plan_setup(setup);
  ProfilePropagation run;
  run.samples_per_orbit = setup.samples_per_orbit;
  const int plans = setup.orbits / setup.orbits_per_plan;
  run.plans.reserve(static_cast<std::size_t>(plans));
  KeplerElements now{setup.initial, setup.initial_mean_anomaly_rad};
  double elapsed_s = 0.0;
  for (int k = 0; k < plans; ++k) {
    PropagationSetup leg;
    leg.initial = now.orbit;
    leg.initial_mean_anomaly_rad = now.mean_anomaly_rad;
    leg.env = setup.env;
    leg.srp = true;
    leg.shadow = setup.shadow;
    leg.orbits = setup.orbits_per_plan;
    leg.samples_per_orbit = setup.samples_per_orbit;
    leg.tolerance = setup.tolerance;
    // The sun moves on smoothly through the leg; the plan is for where it stands at the middle.
    const double leg_s = setup.orbits_per_plan * units::two_pi / mean_motion(now.orbit.a_m, setup.env.mu_m3_s2);
    leg.sun_longitude_rad = setup.sun_longitude_rad + setup.sun_longitude_rate_rad_s * elapsed_s;
    leg.sun_longitude_rate_rad_s = setup.sun_longitude_rate_rad_s;
    // Before the plan: an orbit the propagator refuses is named as such, not as a plan that failed,
    // and the SRP rates below do not validate.
    validate(leg);
    const double planned_sun_rad = leg.sun_longitude_rad + setup.sun_longitude_rate_rad_s * 0.5 * leg_s;
    run.plans.push_back({elapsed_s, planned_sun_rad, now.orbit, std::nullopt,
                         secular_srp_element_rates(now.orbit, setup.env, planned_sun_rad, setup.shadow).rates});
    ProfilePlan& plan = run.plans.back();
    if (setup.held) {
      plan.profile =
          solve_charge_profile(now.orbit, setup.env, *setup.held, setup.family, planned_sun_rad, setup.shadow);
      const ChargeProfile& planned = *plan.profile;
      if (planned.status != ProfileStatus::ok)
        throw InputError("hold", setup.held->to_string(),
                         "a set that a history holds all along the run: at t = " + format_number(elapsed_s) +
                             " s the plan is " + std::string(to_string(planned.status)) + " (" + planned.reason + ")");
      leg.charge_switches_mean_anomaly_rad = planned.switch_mean_anomalies_rad;
      // Used by this leg's propagation only, before the next plan is added to run.plans.
      leg.charge_history_C_kg = [&planned](double m, double) { return planned.charge_C_kg(m); };
    }
    const std::vector<ElementSample> samples = propagate_osculating_elements(leg);
    for (std::size_t j = k == 0 ? 0 : 1; j < samples.size(); ++j)
      run.samples.push_back({elapsed_s + samples[j].time_s, samples[j].elements});
    elapsed_s += samples.back().time_s;
    now = samples.back().elements;
    if (setup.plan_done) setup.plan_done();
  }
  run.predicted_srp = predicted_drift(run, elapsed_s, &ProfilePlan::srp_rates);
  run.predicted_residual = predicted_drift(run, elapsed_s, nullptr);
  return run;
}

}  // namespace qbal

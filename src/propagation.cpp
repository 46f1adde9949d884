#include "qbal/propagation.hpp"

#include <algorithm>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <string>

#include "qbal/eclipse.hpp"
#include "qbal/errors.hpp"
#include "qbal/forces.hpp"

namespace qbal {

namespace {

namespace odeint = boost::numeric::odeint;

// Position then velocity, in units of the initial a and a n0: every component is of order one,
// so one tolerance serves both and the gravity term is -x / |x|^3. A std::vector rather than a
// std::array: odeint copies its default-constructed temporaries, which for an array would be
// copies of indeterminate values.
using ScaledState = std::vector<double>;

}  // namespace

void check_propagation_size(int orbits, int samples_per_orbit) {
  if (orbits > max_propagation_orbits)
    throw InputError("orbits", static_cast<double>(orbits), "at most " + std::to_string(max_propagation_orbits));
  if (samples_per_orbit >= 1 && static_cast<long>(orbits) * samples_per_orbit > max_propagation_samples)
    throw InputError("samples per orbit", static_cast<double>(samples_per_orbit),
                     "at most " + std::to_string(max_propagation_samples / orbits) + " with " + std::to_string(orbits) +
                         " orbits: at most 1e7 samples in all");
}

void validate(const PropagationSetup& s) {
  validate(s.env);
  validate(s.initial, s.env);
  if (s.initial.e < min_defined_eccentricity)
    throw InputError("e", s.initial.e,
                     "at least " + format_number(min_defined_eccentricity) +
                         ": the argument of perigee g, whose drift the referee measures, is undefined at e = 0");
  if (std::sin(s.initial.i_rad) < min_defined_sin_inclination)
    throw InputError("i_deg", units::rad_to_deg(s.initial.i_rad),
                     "an inclination strictly between 0 and 180 deg: the node h, whose drift the referee "
                     "measures, is undefined for an equatorial orbit");
  if (!std::isfinite(s.initial_mean_anomaly_rad))
    throw InputError("initial mean anomaly (rad)", s.initial_mean_anomaly_rad, "a finite angle");
  if (!std::isfinite(s.charge_C_kg)) throw InputError("q (C/kg)", s.charge_C_kg, "a finite number");
  if (s.charge_history_C_kg && s.charge_C_kg != 0.0)
    throw InputError("q (C/kg)", s.charge_C_kg, "0 when a charge history is given: the history sets the charge");
  for (const double m : s.charge_switches_mean_anomaly_rad) {
    if (!s.charge_history_C_kg)
      throw InputError("charge switches (rad)", m, "none without a charge history: they are where the history switches");
    if (!std::isfinite(m)) throw InputError("charge switches (rad)", m, "finite mean anomalies");
  }
  if (!std::isfinite(s.sun_longitude_rad))
    throw InputError("sun longitude th (rad)", s.sun_longitude_rad, "a finite angle");
  if (!std::isfinite(s.sun_longitude_rate_rad_s))
    throw InputError("sun longitude rate (rad/s)", s.sun_longitude_rate_rad_s, "a finite number");
  if (s.orbits < 2 || s.orbits > max_propagation_orbits)
    throw InputError("orbits", static_cast<double>(s.orbits),
                     "an integer in [2, " + std::to_string(max_propagation_orbits) +
                         "]: a line needs two periods at least");
  constexpr int max_samples_per_orbit = 1000;
  if (s.samples_per_orbit < 1 || s.samples_per_orbit > max_samples_per_orbit)
    throw InputError("samples per orbit", static_cast<double>(s.samples_per_orbit),
                     "an integer in [1, " + std::to_string(max_samples_per_orbit) + "]");
  check_propagation_size(s.orbits, s.samples_per_orbit);
  if (!(s.tolerance >= 1e-14 && s.tolerance <= 1e-6))
    throw InputError("tolerance", s.tolerance, "a number in [1e-14, 1e-6]: below, round-off stalls the steps");
}

std::vector<ElementSample> propagate_osculating_elements(const PropagationSetup& setup) {
  validate(setup);
  const Environment& env = setup.env;
  const double length_m = setup.initial.a_m;
  const double n0 = mean_motion(length_m, env.mu_m3_s2);
  const double speed_m_s = length_m * n0;
  const double accel_m_s2 = speed_m_s * n0;
  // The sun's longitude and direction, and SRP in scaled units, at a scaled time; SRP is computed
  // once for a fixed sun.
  const bool sun_moves = setup.sun_longitude_rate_rad_s != 0.0;
  const auto sun_longitude_at = [&](double scaled_time) {
    return setup.sun_longitude_rad + setup.sun_longitude_rate_rad_s * scaled_time / n0;
  };
  const auto sun_at = [&](double scaled_time) { return sun_direction(sun_longitude_at(scaled_time), env.obliquity_rad); };
  const auto srp_scaled_at = [&](double scaled_time) -> Eigen::Vector3d {
    return srp_accel(sun_longitude_at(scaled_time), env) / accel_m_s2;
  };
  const Eigen::Vector3d fixed_srp_scaled = srp_scaled_at(0.0);
  // What holds on the current segment: the light (SRP in full, scaled by the lit part of the sun's
  // disk, or off) and the charge. Both change only between steps, at a located crossing
  // (integrate_by_segments below), so that no step straddles a jump of the force. With them, the
  // osculating mean anomaly where the segment (or its last step) began.
  struct Segment {
    Illumination light = Illumination::lit;
    double charge_C_kg = 0.0;
    bool operator==(const Segment&) const = default;
  };
  struct Seen {
    Segment segment;
    double mean_anomaly_rad = 0.0;
  };
  Seen now{{Illumination::lit, setup.charge_C_kg}};
  const auto srp_share = [&](const Eigen::Vector3d& r_m, double scaled_time) {
    return now.segment.light == Illumination::lit     ? 1.0
           : now.segment.light == Illumination::umbra ? 0.0
                                                      : sunlit_fraction(r_m, sun_at(scaled_time), env.earth_radius_m,
                                                                        setup.shadow);
  };

  const auto rhs = [&](const ScaledState& x, ScaledState& dxdt, double scaled_time) {
    const Eigen::Vector3d r(x[0], x[1], x[2]);
    const Eigen::Vector3d v(x[3], x[4], x[5]);
    const double rn = r.norm();
    const Eigen::Vector3d r_m = length_m * r, v_m_s = speed_m_s * v;
    Eigen::Vector3d accel = -r / (rn * rn * rn);
    if (setup.srp) accel += srp_share(r_m, scaled_time) * (sun_moves ? srp_scaled_at(scaled_time) : fixed_srp_scaled);
    const double q = now.segment.charge_C_kg;
    if (q != 0.0) accel += (q / accel_m_s2) * lorentz_accel_per_charge(r_m, v_m_s, env);
    for (int k = 0; k < 3; ++k) {
      dxdt[k] = v[k];
      dxdt[k + 3] = accel[k];
    }
  };

  const CartesianState start = to_cartesian(setup.initial, setup.initial_mean_anomaly_rad, env.mu_m3_s2);
  ScaledState x(6);
  for (int k = 0; k < 3; ++k) {
    x[k] = start.position_m[k] / length_m;
    x[k + 3] = start.velocity_m_s[k] / speed_m_s;
  }
  const int per_orbit = setup.samples_per_orbit;
  std::vector<double> scaled_times(static_cast<std::size_t>(setup.orbits) * per_orbit + 1);
  for (std::size_t k = 0; k < scaled_times.size(); ++k)
    scaled_times[k] = units::two_pi * static_cast<double>(k) / per_orbit;

  std::vector<ElementSample> samples;
  samples.reserve(scaled_times.size());
  const auto observe = [&](const ScaledState& state, double scaled_time) {
    const Eigen::Vector3d r(state[0], state[1], state[2]);
    const Eigen::Vector3d v(state[3], state[4], state[5]);
    if (!r.allFinite() || !v.allFinite())
      throw InternalError("propagation produced a non-finite state at t = " + format_number(scaled_time / n0) + " s");
    samples.push_back({scaled_time / n0, from_cartesian(length_m * r, speed_m_s * v, env.mu_m3_s2)});
  };

  auto stepper = odeint::make_controlled(setup.tolerance, setup.tolerance, odeint::runge_kutta_fehlberg78<ScaledState>());
  // A first step of 1/100 of a period; the controller adapts it at once.
  const double first_step = units::two_pi / 100.0;
  // Steps allowed between two samples: far above what even e = 0.95 at a tolerance of 1e-14 takes
  // in a period.
  constexpr int max_steps_per_orbit = 1000000;
  // The light and the charge at a state (the charge history at the state's osculating mean
  // anomaly), and that mean anomaly.
  const bool shadowed = setup.srp && setup.shadow != ShadowModel::none;
  const auto seen_at = [&](const ScaledState& state, double scaled_time) {
    const Eigen::Vector3d r_m = Eigen::Vector3d(state[0], state[1], state[2]) * length_m;
    Seen out{{Illumination::lit, setup.charge_C_kg}};
    if (shadowed) out.segment.light = illumination(r_m, sun_at(scaled_time), env.earth_radius_m, setup.shadow);
    if (setup.charge_history_C_kg) {
      const Eigen::Vector3d v_m_s = Eigen::Vector3d(state[3], state[4], state[5]) * speed_m_s;
      out.mean_anomaly_rad = from_cartesian(r_m, v_m_s, env.mu_m3_s2).mean_anomaly_rad;
      out.segment.charge_C_kg = setup.charge_history_C_kg(out.mean_anomaly_rad, scaled_time / n0);
      if (!std::isfinite(out.segment.charge_C_kg))
        throw InputError("charge history q(M, t) (C/kg)", out.segment.charge_C_kg, "a finite number at every M and t");
    }
    return out;
  };
  // Whether the way from mean anomaly `from` forward to `to` (less than a turn: a step is shorter
  // than a period) passes one of the history's listed switches. The osculating M may also step
  // back a little (round-off, or a perturbed dM/dt at small e): no switch is passed then, and one
  // passed backwards still shows as a change of charge.
  const auto passes_switch = [&](double from, double to) {
    const double way = std::remainder(to - from, units::two_pi);
    if (!(way > 0.0)) return false;
    return std::any_of(setup.charge_switches_mean_anomaly_rad.begin(), setup.charge_switches_mean_anomaly_rad.end(),
                       [&](double s) {
                         const double to_switch = std::remainder(s - from, units::two_pi);
                         return to_switch > 0.0 && to_switch <= way;
                       });
  };
  // Step by step, each accepted step checked for a change of light or charge at its end, and for a
  // listed switch passed on the way; a step that has either is redone up to the first crossing,
  // found by bisection on its length (one uncontrolled step of the same Runge-Kutta-Fehlberg rule
  // per trial, no longer than the step the controller accepted). Steps are kept below 1/400 of a
  // period, so that an eclipse longer than that cannot fall inside one; a charge arc shorter than
  // a step is caught by its listed switches.
  const auto integrate_by_segments = [&] {
    odeint::runge_kutta_fehlberg78<ScaledState> single;
    ScaledState trial(6), probe(6);
    now = seen_at(x, 0.0);
    const auto unchanged = [&](const Seen& end) {
      return end.segment == now.segment && !passes_switch(now.mean_anomaly_rad, end.mean_anomaly_rad);
    };
    observe(x, 0.0);
    double t = 0.0, dt = first_step;
    // A history that varies smoothly would be cut at every step, each cut some 40 trial steps.
    // Only changes of the charge count: a shadowed run has a few boundaries an orbit besides.
    constexpr int max_changes_per_orbit = 10000;
    int changes = 0;
    for (std::size_t k = 1; k < scaled_times.size(); ++k) {
      const double target = scaled_times[k];
      if ((k - 1) % per_orbit == 0) changes = 0;  // counted per period, whatever the sampling
      for (int steps = 0; target - t > 1e-12 * target; ++steps) {
        if (steps > max_steps_per_orbit)
          throw InternalError("propagation: too many steps between two samples with the shadow or the charge history");
        dt = std::min({dt, target - t, units::two_pi / 400.0});
        trial = x;
        double t_trial = t;
        if (stepper.try_step(rhs, trial, t_trial, dt) == odeint::fail) continue;
        const Seen end = seen_at(trial, t_trial);
        if (unchanged(end)) {
          x.swap(trial);
          t = t_trial;
          now = end;
          continue;
        }
        double lo = 0.0, hi = t_trial - t;
        while (hi - lo > 1e-12) {
          const double mid = 0.5 * (lo + hi);
          single.do_step(rhs, x, t, probe, mid);
          (unchanged(seen_at(probe, t + mid)) ? lo : hi) = mid;
        }
        single.do_step(rhs, x, t, probe, hi);
        x.swap(probe);
        t += hi;
        const double charge_before = now.segment.charge_C_kg;
        now = seen_at(x, t);
        if (now.segment.charge_C_kg != charge_before && ++changes > max_changes_per_orbit)
          throw InputError("charge history q(M, t) (C/kg)", "changing at every step",
                           "a piecewise constant history: it changed more than " +
                               std::to_string(max_changes_per_orbit) + " times in the period before t = " +
                               format_number(t / n0) + " s");
      }
      observe(x, target);
    }
  };
  try {
    if (shadowed || setup.charge_history_C_kg)
      integrate_by_segments();
    else
      odeint::integrate_times(stepper, rhs, x, scaled_times.begin(), scaled_times.end(), first_step, observe,
                              odeint::max_step_checker(max_steps_per_orbit));
  } catch (const odeint::odeint_error& err) {
    throw InternalError(std::string("propagation could not meet the tolerance: ") + err.what());
  }
  if (samples.size() != scaled_times.size())
    throw InternalError("propagation returned " + std::to_string(samples.size()) + " samples, expected " +
                        std::to_string(scaled_times.size()));
  return samples;
}

namespace {

// Adds whole turns so that consecutive values differ by less than pi.
std::vector<double> unwrapped(std::vector<double> angles) {
  for (std::size_t k = 1; k < angles.size(); ++k)
    angles[k] = units::continued_angle(angles[k], angles[k - 1]);
  return angles;
}

double least_squares_slope(const std::vector<double>& t, const std::vector<double>& y) {
  const auto count = static_cast<double>(t.size());
  double t_mean = 0.0, y_mean = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    t_mean += t[k] / count;
    y_mean += y[k] / count;
  }
  double cross = 0.0, spread = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    cross += (t[k] - t_mean) * (y[k] - y_mean);
    spread += (t[k] - t_mean) * (t[k] - t_mean);
  }
  return cross / spread;
}

}  // namespace

SecularDrift fit_secular_drift(std::span<const ElementSample> samples) {
  if (samples.size() < 2)
    throw InputError("samples", static_cast<double>(samples.size()), "at least 2: a line needs two points");
  std::vector<double> t, a, e, i, h, g;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const ElementSample& s = samples[k];
    if (!std::isfinite(s.time_s) || (k > 0 && !(s.time_s > samples[k - 1].time_s)))
      throw InputError("sample time (s)", s.time_s, "finite and strictly increasing from sample to sample");
    const Orbit& o = s.elements.orbit;
    for (const double value : {o.a_m, o.e, o.i_rad, o.h_rad, o.g_rad})
      if (!std::isfinite(value))
        throw InputError("sample elements", value, "finite numbers, as from_cartesian returns them");
    t.push_back(s.time_s);
    a.push_back(o.a_m);
    e.push_back(o.e);
    i.push_back(o.i_rad);
    h.push_back(o.h_rad);
    g.push_back(o.g_rad);
  }
  return {least_squares_slope(t, a), least_squares_slope(t, e), least_squares_slope(t, i),
          least_squares_slope(t, unwrapped(std::move(h))), least_squares_slope(t, unwrapped(std::move(g)))};
}

}  // namespace qbal

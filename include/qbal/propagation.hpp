#pragma once
// The propagation referee: integrates the Cartesian equations of motion under two-body gravity,
// the Lorentz force q (v - omega_E z x r) x B of the co-rotating dipole and, optionally, SRP
// (forces.hpp), and measures the secular drift of the elements from the osculating elements it
// samples. It checks the averaged law sets against the forces themselves, with no averaging
// theory in between. SI throughout: m, s, rad, C/kg.
#include <functional>
#include <span>
#include <vector>

#include "qbal/elements.hpp"
#include "qbal/environment.hpp"
#include "qbal/kepler.hpp"
#include "qbal/orbit.hpp"
#include "qbal/shadow.hpp"

namespace qbal {

// How large a run may be: periods, and samples in all (56 bytes each: 560 MB).
inline constexpr int max_propagation_orbits = 100000;
inline constexpr long max_propagation_samples = 10000000;

// Throws InputError naming "orbits" above max_propagation_orbits, or "samples per orbit" when
// `orbits` periods of `samples_per_orbit` samples (at least 1) exceed max_propagation_samples.
void check_propagation_size(int orbits, int samples_per_orbit);

struct PropagationSetup {
  Orbit initial;                          // osculating elements at t = 0 (SI)
  double initial_mean_anomaly_rad = 0.0;  // at t = 0
  Environment env;                        // mu, B0, omega_E, dipole polarity, R_c, obliquity
  double charge_C_kg = 0.0;               // q, charge per unit mass (C/kg); 0 turns the Lorentz force off
  // A charge that varies along the orbit, q(M, t) in C/kg, evaluated at the osculating mean
  // anomaly M (rad, [0, 2 pi)) of the current state and the time t (s). When set, it replaces
  // charge_C_kg (which must then be 0). A history must return a finite number, and it must be
  // piecewise constant (as the constant and switched charge profiles are): the run holds the
  // charge over each step and cuts a step that changes it back to the switch, located as a shadow
  // boundary is, so that no step straddles the jump. (Letting the adaptive step shrink across
  // a switch left errors that moved a's measured drift at e = 0.7 by 3e-5 m/s from run to run.)
  std::function<double(double mean_anomaly_rad, double time_s)> charge_history_C_kg;
  // Where the history switches, when known (a ChargeProfile's switch_mean_anomalies_rad): a step
  // that passes one is cut back to it too. Without them an arc shorter than a step (at most 1/400
  // of a period) can fall inside one with the same charge at both ends, and go unapplied.
  std::vector<double> charge_switches_mean_anomaly_rad;
  bool srp = false;                       // whether -R_c S(th) acts
  double sun_longitude_rad = 0.0;         // th at t = 0 (used only with srp)
  // dth/dt (rad/s): 0 holds the sun at th all run; the sun's mean motion (profile_propagation.hpp)
  // moves it as the year does, smoothly, so that SRP does not jump (a jump at a plan's start, at
  // the same phase each time, moved a's orbit average by 2.8 m/day at LEO).
  double sun_longitude_rate_rad_s = 0.0;
  // The Earth's shadow on SRP (eclipse.hpp's sunlit_fraction). With a shadow (or a charge history)
  // the run is integrated segment by segment: each step that crosses a shadow boundary (or a
  // switch) is cut back to the crossing, located by bisection on the step length.
  ShadowModel shadow = ShadowModel::none;
  int orbits = 0;                         // N: the run lasts N T0
  // S: samples are taken at t_k = k T0 / S, k = 0..N S. One per period (S = 1) for a secular fit
  // at low e; more to see the osculating elements move within an orbit, or to average over it
  // (profile_propagation.hpp's orbit averages, which do not depend on the sampling phase).
  int samples_per_orbit = 1;
  // Relative and absolute error bound per step of the adaptive Runge-Kutta-Fehlberg 7(8)
  // integrator, in units where the initial a is 1 and the initial mean motion n0 is 1.
  double tolerance = 1e-12;
};

// One osculating sample.
struct ElementSample {
  double time_s = 0.0;
  KeplerElements elements;
};

// Integrates for N initial Kepler periods T0 = 2 pi / n0 (n0 from the initial a) and returns the
// N S + 1 osculating element sets at t_k = k T0 / S, k = 0..N S. Sampling once per period (S = 1)
// at nearly the same mean anomaly lets the short-period terms fall out of the secular fit as a
// near-constant offset, as long as the orbit's shape holds still: at e = 0.7 under SRP the
// osculating a at perigee drifts -8.7e-5 m/s while its orbit average moves -8.3e-9 m/s. The Earth's surface is not modelled; the shadow is, when setup.shadow says so.
//
// Throws InputError for: an orbit that validate(Orbit, env) rejects; e < min_defined_eccentricity
// (g undefined at e = 0) or sin i < min_defined_sin_inclination (h undefined at i = 0, 180 deg);
// an invalid env (validate(Environment)); non-finite q, M0, th or dth/dt; both a nonzero charge_C_kg and
// a charge history; N outside [2, 100000]; S outside [1, 1000], or N S above 1e7; a tolerance outside [1e-14, 1e-6]; switches without a
// history, or not finite. Throws InputError if the charge history returns a non-finite charge, or
// changes more than 10000 times in one period (it is not piecewise constant). Also throws
// InputError (from from_cartesian) if the perturbation drives a sample to an unbound orbit or to a
// singular place. Throws InternalError
// if the integrator cannot meet the tolerance.
std::vector<ElementSample> propagate_osculating_elements(const PropagationSetup& setup);

// The checks propagate_osculating_elements makes before it integrates (the InputErrors above but
// those of the charge history's values and the perturbed samples), for a caller that plans before
// it propagates.
void validate(const PropagationSetup& setup);

// Secular drift rates, slopes of straight lines fitted by least squares to samples.
struct SecularDrift {
  double a_m_s = 0.0;    // da/dt, m/s (diagnostic: zero on average for the Lorentz force)
  double e_per_s = 0.0;  // de/dt, 1/s (diagnostic)
  double i_rad_s = 0.0;  // di/dt, rad/s (diagnostic)
  double h_rad_s = 0.0;  // dh/dt, rad/s
  double g_rad_s = 0.0;  // dg/dt, rad/s

  ElementRates rates() const { return {a_m_s, e_per_s, i_rad_s, h_rad_s, g_rad_s}; }
};

// Least-squares slopes of a, e, i, h and g against time. h and g are unwrapped first, which
// assumes that neither moves by pi or more between consecutive samples. Throws InputError for
// fewer than two samples or times that are not finite and strictly increasing.
SecularDrift fit_secular_drift(std::span<const ElementSample> samples);

}  // namespace qbal

// The propagation referee against the averaged laws. Done-criterion of the physics core:
// quadrature (the time average of the Gauss equations with the actual forces) agrees with
// Cartesian propagation on the secular drift of h and g from the Lorentz force to within 0.5% on
// at least six orbits, LEO and GSO among them.
#include "qbal/propagation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "qbal/errors.hpp"
#include "qbal/paper_laws.hpp"
#include "qbal/quadrature_laws.hpp"

namespace {

using qbal::units::deg_to_rad;
using qbal::units::two_pi;

struct LorentzCase {
  std::string name;
  qbal::Orbit orbit;
  qbal::DipolePolarity dipole;
};

qbal::Environment environment(qbal::DipolePolarity dipole) {
  qbal::Environment env;
  env.dipole = dipole;
  return env;
}

double kepler_period_s(const qbal::Orbit& o, const qbal::Environment& env) {
  return two_pi / qbal::mean_motion(o.a_m, env.mu_m3_s2);
}

constexpr int lorentz_orbits = 30;
// The largest of |dh|, |dg| over the run. Small enough that the rates, which depend on g through
// cos 2g, change by a few 1e-4 of themselves during the run (first-order theory holds), large
// enough to stand far above the integrator's error (about 1e-10 rad over the run).
constexpr double lorentz_total_change_rad = 5e-4;

struct LorentzMeasurement {
  double q_C_kg;
  qbal::SecularDrift drift;        // propagated, rad/s
  qbal::AveragedRates prediction;  // quadrature, rad/s per C/kg
};

LorentzMeasurement measure_lorentz(const qbal::Orbit& orbit, const qbal::Environment& env) {
  const auto prediction = qbal::quadrature_rates(orbit, env);
  const double largest = std::max(std::abs(prediction.lorentz_hdot_per_q), std::abs(prediction.lorentz_gdot_per_q));
  const double run_s = lorentz_orbits * kepler_period_s(orbit, env);
  qbal::PropagationSetup setup;
  setup.initial = orbit;
  setup.initial_mean_anomaly_rad = 0.3;
  setup.env = env;
  setup.charge_C_kg = lorentz_total_change_rad / (largest * run_s);
  setup.orbits = lorentz_orbits;
  const auto samples = qbal::propagate_osculating_elements(setup);
  return {setup.charge_C_kg, qbal::fit_secular_drift(samples), prediction};
}

std::vector<LorentzCase> lorentz_cases() {
  using qbal::DipolePolarity;
  const auto orbit = qbal::orbit_from_km_deg;
  return {
      // The paper's worked point (physics.md), h = 0.7 rad, g = 1.1 rad.
      {"LEO worked point", {7100e3, 0.05, deg_to_rad(45.0), 0.7, 1.1}, DipolePolarity::paper},
      {"GSO", orbit(42160.0, 0.3, 45.0, 30.0, 200.0), DipolePolarity::earth},
      {"GSO retrograde", orbit(42160.0, 0.1, 150.0, 300.0, 20.0), DipolePolarity::paper},
      {"LEO near-circular low-i", orbit(7500.0, 0.01, 10.0, 120.0, 75.0), DipolePolarity::earth},
      {"MEO polar-ish", orbit(12000.0, 0.4, 100.0, 250.0, 140.0), DipolePolarity::paper},
      {"Molniya-like", orbit(26560.0, 0.7, 63.4, 40.0, 270.0), DipolePolarity::earth},
      {"retrograde 170 deg", orbit(9000.0, 0.2, 170.0, 10.0, 330.0), DipolePolarity::paper},
      {"135 deg", orbit(20000.0, 0.1, 135.0, 200.0, 50.0), DipolePolarity::earth},
  };
}

TEST(PropagationReferee, QuadratureLorentzDriftOfHAndGAgreesToHalfAPercent) {
  int checked = 0;
  for (const auto& c : lorentz_cases()) {
    SCOPED_TRACE(c.name);
    const auto env = environment(c.dipole);
    const auto m = measure_lorentz(c.orbit, env);
    const double hdot_expected = m.q_C_kg * m.prediction.lorentz_hdot_per_q;
    const double gdot_expected = m.q_C_kg * m.prediction.lorentz_gdot_per_q;
    const double h_rel = (m.drift.h_rad_s - hdot_expected) / std::abs(hdot_expected);
    const double g_rel = (m.drift.g_rad_s - gdot_expected) / std::abs(gdot_expected);
    std::cout << c.name << " (dipole " << qbal::to_string(c.dipole) << ", q = " << m.q_C_kg
              << " C/kg): hdot/q propagated " << m.drift.h_rad_s / m.q_C_kg << " vs quadrature "
              << m.prediction.lorentz_hdot_per_q << " rad/s per C/kg, relative difference " << h_rel
              << "; gdot/q propagated " << m.drift.g_rad_s / m.q_C_kg << " vs quadrature "
              << m.prediction.lorentz_gdot_per_q << ", relative difference " << g_rel << "\n";
    EXPECT_LE(std::abs(h_rel), 0.005);
    EXPECT_LE(std::abs(g_rel), 0.005);
    // The time average of a is exactly zero for the Lorentz force; the fitted slope of the
    // osculating a must be tiny next to what a single orbit's short-period wobble could fake.
    EXPECT_LT(std::abs(m.drift.a_m_s) * lorentz_orbits * kepler_period_s(c.orbit, env), 1e-6 * c.orbit.a_m);
    ++checked;
  }
  EXPECT_GE(checked, 6);
}

// physics.md records a 40-orbit propagation at the worked point: <hdot_L>/q = -2.13464e-05 and
// <gdot_L>/q = 4.69393e-05 rad/s per C/kg (m = +z). An independent integrator must land there too,
// to the 1e-4 that separates that run from the exact time average.
TEST(PropagationReferee, ReproducesTheWorkedPointOfThePhysicsNotes) {
  const qbal::Orbit worked{7100e3, 0.05, deg_to_rad(45.0), 0.7, 1.1};
  const auto m = measure_lorentz(worked, environment(qbal::DipolePolarity::paper));
  EXPECT_NEAR(m.drift.h_rad_s / m.q_C_kg, -2.13464e-05, 2e-4 * 2.13464e-05);
  EXPECT_NEAR(m.drift.g_rad_s / m.q_C_kg, 4.69393e-05, 2e-4 * 4.69393e-05);
}

// The paper's closed forms average over true anomaly, not time; propagation disagrees with them.
TEST(PropagationReferee, RefutesThePapersTrueAnomalyAverageForGdot) {
  const qbal::Orbit worked{7100e3, 0.05, deg_to_rad(45.0), 0.7, 1.1};
  const auto env = environment(qbal::DipolePolarity::paper);
  const auto m = measure_lorentz(worked, env);
  const double propagated = m.drift.g_rad_s / m.q_C_kg;
  const double paper = qbal::paper_rates(worked, env).lorentz_gdot_per_q;
  std::cout << "worked point gdot/q: propagated " << propagated << ", paper " << paper
            << " rad/s per C/kg (dipole paper)\n";
  EXPECT_GT(std::abs(propagated - paper), 0.2 * std::abs(propagated));
}

// SRP alone. The real R_c changes e by several percent over a run (physics.md: 5.49e-10 vs
// 5.29e-10 rad/s for hdot) and the g rate goes as 1/e, so the first-order rate is compared with
// R_c scaled down 1000x: the rates are linear in R_c and e then moves by 2e-4 of itself at most.
// The same 0.5% bound applies.
TEST(PropagationReferee, QuadratureSrpDriftOfHAndGAgrees) {
  struct SrpCase {
    std::string name;
    qbal::Orbit orbit;
    double srp_accel_m_s2;
    double theta_rad;
  };
  const std::vector<SrpCase> cases = {
      {"LEO worked point", {7100e3, 0.05, deg_to_rad(45.0), 0.7, 1.1}, 9.2e-8, 0.0},
      {"MEO, th = 0.7 rad", qbal::orbit_from_km_deg(10000.0, 0.3, 60.0, 100.0, 30.0), 9.2e-8, 0.7},
      {"GSO, th = 2 rad", qbal::orbit_from_km_deg(42160.0, 0.3, 45.0, 90.0, 45.0), 4.2e-8, 2.0},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    qbal::PropagationSetup setup;
    setup.initial = c.orbit;
    setup.env.srp_accel_m_s2 = c.srp_accel_m_s2;
    setup.srp = true;
    setup.sun_longitude_rad = c.theta_rad;
    setup.orbits = lorentz_orbits;
    const auto drift = qbal::fit_secular_drift(qbal::propagate_osculating_elements(setup));
    const auto prediction = qbal::quadrature_rates(c.orbit, setup.env);
    const double hdot_expected = prediction.srp_hdot.at(c.theta_rad);
    const double gdot_expected = prediction.srp_gdot.at(c.theta_rad);
    const double h_rel = (drift.h_rad_s - hdot_expected) / std::abs(hdot_expected);
    const double g_rel = (drift.g_rad_s - gdot_expected) / std::abs(gdot_expected);
    std::cout << "SRP " << c.name << ": hdot propagated " << drift.h_rad_s << " vs quadrature " << hdot_expected
              << " rad/s, relative difference " << h_rel << "; gdot propagated " << drift.g_rad_s
              << " vs quadrature " << gdot_expected << ", relative difference " << g_rel << "\n";
    EXPECT_LE(std::abs(h_rel), 0.005);
    EXPECT_LE(std::abs(g_rel), 0.005);
  }
}

// Without perturbations the elements are constants of motion and the samples, one Kepler period
// apart, all fall on the initial mean anomaly, so their scatter is the integrator's own error.
// It must shrink with the tolerance (the integration converges) and, at the default tolerance,
// stay a thousand times below the 0.5% of the smallest change (about 1e-4 rad) the Lorentz check
// above has to resolve. The eccentric Molniya-like orbit is the hardest of its cases.
struct KeplerScatter {
  double a_relative = 0.0, e = 0.0, i_rad = 0.0, h_rad = 0.0, g_rad = 0.0, mean_anomaly_rad = 0.0;
};

KeplerScatter unperturbed_scatter(double tolerance) {
  qbal::PropagationSetup setup;
  setup.initial = qbal::orbit_from_km_deg(26560.0, 0.7, 63.4, 40.0, 270.0);
  setup.initial_mean_anomaly_rad = 1.0;
  setup.orbits = 20;
  setup.tolerance = tolerance;
  const auto samples = qbal::propagate_osculating_elements(setup);
  EXPECT_EQ(samples.size(), 21u);
  EXPECT_NEAR(samples.back().time_s, 20.0 * kepler_period_s(setup.initial, setup.env), 1e-6);
  const qbal::Orbit& o0 = setup.initial;
  KeplerScatter worst;
  const auto widen = [](double& bound, double deviation) { bound = std::max(bound, std::abs(deviation)); };
  for (const auto& s : samples) {
    const qbal::Orbit& o = s.elements.orbit;
    widen(worst.a_relative, o.a_m / o0.a_m - 1.0);
    widen(worst.e, o.e - o0.e);
    widen(worst.i_rad, o.i_rad - o0.i_rad);
    widen(worst.h_rad, std::remainder(o.h_rad - o0.h_rad, two_pi));
    widen(worst.g_rad, std::remainder(o.g_rad - o0.g_rad, two_pi));
    widen(worst.mean_anomaly_rad, std::remainder(s.elements.mean_anomaly_rad - setup.initial_mean_anomaly_rad, two_pi));
  }
  return worst;
}

TEST(PropagationReferee, KeepsKeplerOrbitsFixedToWithinTheTolerance) {
  const KeplerScatter standard = unperturbed_scatter(qbal::PropagationSetup{}.tolerance);
  std::cout << "unperturbed scatter over 20 orbits at the default tolerance: a " << standard.a_relative
            << " (relative), e " << standard.e << ", i " << standard.i_rad << " rad, h " << standard.h_rad
            << " rad, g " << standard.g_rad << " rad, M " << standard.mean_anomaly_rad << " rad\n";
  EXPECT_LT(standard.a_relative, 1e-10);
  EXPECT_LT(standard.e, 1e-9);
  EXPECT_LT(standard.i_rad, 1e-9);
  EXPECT_LT(standard.h_rad, 1e-9);
  EXPECT_LT(standard.g_rad, 1e-9);
  // The along-track phase accumulates the error in the period: it is the loosest.
  EXPECT_LT(standard.mean_anomaly_rad, 1e-8);
  const KeplerScatter tight = unperturbed_scatter(qbal::PropagationSetup{}.tolerance / 100.0);
  EXPECT_LT(tight.g_rad, standard.g_rad / 10.0);
  EXPECT_LT(tight.mean_anomaly_rad, standard.mean_anomaly_rad / 10.0);
}

TEST(PropagationReferee, RejectsInputsWhereTheDriftIsUndefined) {
  qbal::PropagationSetup good;
  good.initial = qbal::orbit_from_km_deg(7100.0, 0.05, 45.0, 40.0, 60.0);
  good.charge_C_kg = 1e-6;
  good.orbits = 2;
  auto bad = good;
  bad.initial.e = 0.0;  // g undefined
  EXPECT_THROW(qbal::propagate_osculating_elements(bad), qbal::InputError);
  bad = good;
  bad.initial.i_rad = 0.0;  // h undefined
  EXPECT_THROW(qbal::propagate_osculating_elements(bad), qbal::InputError);
  bad = good;
  bad.initial.i_rad = qbal::units::pi;
  EXPECT_THROW(qbal::propagate_osculating_elements(bad), qbal::InputError);
  bad = good;
  bad.orbits = 1;
  EXPECT_THROW(qbal::propagate_osculating_elements(bad), qbal::InputError);
  bad = good;
  bad.charge_C_kg = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(qbal::propagate_osculating_elements(bad), qbal::InputError);
  bad = good;
  bad.srp = true;
  bad.sun_longitude_rad = std::numeric_limits<double>::infinity();
  EXPECT_THROW(qbal::propagate_osculating_elements(bad), qbal::InputError);
  bad = good;
  bad.tolerance = 0.0;
  EXPECT_THROW(qbal::propagate_osculating_elements(bad), qbal::InputError);
  bad = good;
  bad.initial.a_m = 6000e3;  // perigee under the surface
  EXPECT_THROW(qbal::propagate_osculating_elements(bad), qbal::InputError);
  EXPECT_NO_THROW(qbal::propagate_osculating_elements(good));
}

qbal::ElementSample synthetic_sample(double t, double h, double g) {
  qbal::ElementSample s;
  s.time_s = t;
  s.elements.orbit = {7e6 + 2.0 * t, 0.1 - 1e-6 * t, 1.0 + 3e-7 * t, std::fmod(h, two_pi), std::fmod(g, two_pi)};
  return s;
}

// Lines through exact data, with h wrapping through 2 pi and g moving backwards through 0.
TEST(SecularDriftFit, RecoversSlopesAcrossTheAngleWrap) {
  std::vector<qbal::ElementSample> samples;
  for (int k = 0; k < 12; ++k) {
    const double t = 100.0 * k;
    samples.push_back(synthetic_sample(t, 6.0 + 1e-3 * t, two_pi + 0.2 - 2e-3 * t));
  }
  const auto drift = qbal::fit_secular_drift(samples);
  EXPECT_NEAR(drift.a_m_s, 2.0, 1e-9);
  EXPECT_NEAR(drift.e_per_s, -1e-6, 1e-15);
  EXPECT_NEAR(drift.i_rad_s, 3e-7, 1e-15);
  EXPECT_NEAR(drift.h_rad_s, 1e-3, 1e-13);
  EXPECT_NEAR(drift.g_rad_s, -2e-3, 1e-13);
}

TEST(SecularDriftFit, RejectsTooFewOrUnorderedSamples) {
  const std::vector<qbal::ElementSample> one = {synthetic_sample(0.0, 1.0, 1.0)};
  EXPECT_THROW(qbal::fit_secular_drift(one), qbal::InputError);
  const std::vector<qbal::ElementSample> unordered = {synthetic_sample(10.0, 1.0, 1.0), synthetic_sample(5.0, 1.0, 1.0)};
  EXPECT_THROW(qbal::fit_secular_drift(unordered), qbal::InputError);
}

}  // namespace

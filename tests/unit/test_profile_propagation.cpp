// profile_propagation.hpp: the plans (when, at which sun longitude, from which elements), the
// samples stitched across them, and the refusals. Whether the histories hold what they promise is
// refereed in tests/verification/test_charge_profile_propagation_slow.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>

#include "qbal/errors.hpp"
#include "qbal/profile_propagation.hpp"

namespace {

using qbal::Element;
using qbal::HeldSet;

// The worked point of docs/charge_profiles.md, at a loose tolerance: these tests check the
// bookkeeping, not the drift.
qbal::ProfilePropagationSetup worked_point() {
  qbal::ProfilePropagationSetup s;
  s.initial = {7100e3, 0.05, qbal::units::deg_to_rad(45.0), 0.7, 1.1};
  s.initial_mean_anomaly_rad = 0.3;
  s.env.dipole = qbal::DipolePolarity::paper;
  s.held = HeldSet{Element::h, Element::g};
  s.orbits = 4;
  s.orbits_per_plan = 2;
  s.samples_per_orbit = 3;
  s.tolerance = 1e-9;
  return s;
}

TEST(ProfilePropagation, PlansFollowTheElementsAndTheSun) {
  qbal::ProfilePropagationSetup s = worked_point();
  s.sun_longitude_rad = 0.2;
  s.sun_longitude_rate_rad_s = qbal::sun_mean_motion_rad_s;
  const qbal::ProfilePropagation run = qbal::propagate_with_profile(s);
  ASSERT_EQ(run.samples.size(), 4u * 3u + 1u);
  ASSERT_EQ(run.plans.size(), 2u);
  EXPECT_EQ(run.plans[0].start_time_s, 0.0);
  // The second plan starts at the sample that ends the first, from its osculating elements.
  const qbal::ElementSample& joint = run.samples[2 * 3];
  EXPECT_EQ(run.plans[1].start_time_s, joint.time_s);
  EXPECT_EQ(run.plans[1].planned_at.a_m, joint.elements.orbit.a_m);
  EXPECT_EQ(run.plans[1].planned_at.g_rad, joint.elements.orbit.g_rad);
  const auto period_s = [&](double a_m) { return 2.0 * qbal::units::pi * std::sqrt(a_m * a_m * a_m / s.env.mu_m3_s2); };
  // Each plan's sun stands where the sun is at the plan's middle: two periods of the a it starts from.
  for (const auto& plan : run.plans)
    EXPECT_NEAR(plan.sun_longitude_rad,
                0.2 + qbal::sun_mean_motion_rad_s * (plan.start_time_s + period_s(plan.planned_at.a_m)), 1e-14);
  EXPECT_GT(run.plans[1].sun_longitude_rad - run.plans[0].sun_longitude_rad, 1e-3);  // 2 LEO orbits: 0.13 deg
  for (std::size_t k = 1; k < run.samples.size(); ++k)
    EXPECT_NEAR(run.samples[k].time_s - run.samples[k - 1].time_s, period_s(7100e3) / 3.0, 1e-4 * period_s(7100e3)) << k;
  for (const auto& plan : run.plans) {
    ASSERT_TRUE(plan.profile.has_value());
    EXPECT_EQ(plan.profile->status, qbal::ProfileStatus::ok);
    EXPECT_EQ(plan.profile->sun_longitude_rad, plan.sun_longitude_rad);
  }
  // Two plans of (nearly) one length, fitted at the orbits' middles T/2 .. 7T/2: the line through
  // the predicted path has the plans' mean slope (exactly, for equal lengths: the path is
  // symmetric about 2T).
  const auto mean = [&](auto rate) { return 0.5 * (rate(run.plans[0]) + rate(run.plans[1])); };
  const double residual_a = mean([](const qbal::ProfilePlan& p) { return p.profile->residual_rates.a_m_s; });
  const double srp_g = mean([](const qbal::ProfilePlan& p) { return p.srp_rates.g_rad_s; });
  EXPECT_NE(run.plans[0].srp_rates.g_rad_s, run.plans[1].srp_rates.g_rad_s);
  EXPECT_NEAR(run.predicted_residual.a_m_s, residual_a, 1e-6 * std::abs(residual_a));
  EXPECT_NEAR(run.predicted_srp.g_rad_s, srp_g, 1e-6 * std::abs(srp_g));
  const auto once = run.once_per_orbit();
  ASSERT_EQ(once.size(), 5u);
  EXPECT_EQ(once[2].time_s, joint.time_s);
}

// Without a held set: SRP alone, no profile, and what remains is SRP's drift.
TEST(ProfilePropagation, SrpAloneHasNoProfile) {
  qbal::ProfilePropagationSetup s = worked_point();
  s.held.reset();
  const qbal::ProfilePropagation run = qbal::propagate_with_profile(s);
  ASSERT_EQ(run.plans.size(), 2u);
  EXPECT_FALSE(run.plans[0].profile.has_value());
  EXPECT_EQ(run.predicted_residual.h_rad_s, run.predicted_srp.h_rad_s);
  EXPECT_NE(run.predicted_srp.h_rad_s, 0.0);
  // A fixed sun (rate 0) stands at th for every plan.
  EXPECT_EQ(run.plans[1].sun_longitude_rad, s.sun_longitude_rad);
}

// The propagation's sun moves with the plan's: SRP alone over one plan of 4 orbits with the sun
// turning 40 deg, the measured drift of g is the one predicted for the sun at the plan's middle,
// and far from the drift with the sun held where it started.
TEST(ProfilePropagation, TheSunMovesThroughTheRun) {
  qbal::ProfilePropagationSetup s = worked_point();
  s.held.reset();
  s.orbits = 4;
  s.orbits_per_plan = 4;
  s.samples_per_orbit = 8;
  const double period_s = 2.0 * qbal::units::pi * std::sqrt(std::pow(7100e3, 3) / s.env.mu_m3_s2);
  s.sun_longitude_rate_rad_s = qbal::units::deg_to_rad(40.0) / (4.0 * period_s);
  const qbal::ProfilePropagation moving = qbal::propagate_with_profile(s);
  s.sun_longitude_rate_rad_s = 0.0;
  const qbal::ProfilePropagation fixed = qbal::propagate_with_profile(s);
  const double measured_moving = qbal::fit_secular_drift(moving.orbit_averages()).g_rad_s;
  const double measured_fixed = qbal::fit_secular_drift(fixed.orbit_averages()).g_rad_s;
  std::cout << "g drift, sun moving: " << measured_moving << " rad/s (predicted " << moving.predicted_srp.g_rad_s
            << "); fixed: " << measured_fixed << " (predicted " << fixed.predicted_srp.g_rad_s << ")\n";
  EXPECT_NEAR(moving.plans[0].sun_longitude_rad, qbal::units::deg_to_rad(20.0), 1e-4);
  // SRP's g rates at th = 0 and 20 deg differ by a factor of about 5; the moving run measures the
  // middle sun's to a few percent (the rate is not linear in th over 40 deg), the fixed run its own
  // to 1%.
  const double apart = std::abs(moving.predicted_srp.g_rad_s - fixed.predicted_srp.g_rad_s);
  ASSERT_GT(apart, std::abs(fixed.predicted_srp.g_rad_s));
  EXPECT_NEAR(measured_moving, moving.predicted_srp.g_rad_s, 0.1 * apart);
  EXPECT_NEAR(measured_fixed, fixed.predicted_srp.g_rad_s, 0.01 * std::abs(fixed.predicted_srp.g_rad_s));
}

// Plans chain the osculating state and the sun on: one plan of 4 orbits and two of 2, the sun
// moving 100 times its pace (0.24 rad a plan), end at the same elements (SRP alone: a re-plan
// changes no force). The second plan's orbits are periods of the a it starts from, so the runs
// end 0.09 s apart: the tolerances are what the elements' wobble moves in that time; a sun that
// restarted at the plan moves g by 1e-3 rad.
TEST(ProfilePropagation, PlansChainTheStateOn) {
  qbal::ProfilePropagationSetup s = worked_point();
  s.held.reset();
  s.sun_longitude_rate_rad_s = 100.0 * qbal::sun_mean_motion_rad_s;
  s.orbits_per_plan = 4;
  const auto one = qbal::propagate_with_profile(s);
  s.orbits_per_plan = 2;
  const auto two = qbal::propagate_with_profile(s);
  ASSERT_EQ(one.samples.size(), two.samples.size());
  const qbal::Orbit& a = one.samples.back().elements.orbit;
  const qbal::Orbit& b = two.samples.back().elements.orbit;
  EXPECT_NEAR(one.samples.back().time_s, two.samples.back().time_s, 0.2);
  EXPECT_NEAR(a.a_m, b.a_m, 0.1);
  EXPECT_NEAR(a.e, b.e, 1e-8);
  EXPECT_NEAR(a.g_rad, b.g_rad, 1e-7);
  EXPECT_NEAR(a.h_rad, b.h_rad, 1e-8);
}

// An orbit's average continues h and g across 2 pi rather than averaging 6.28 and 0.01 to 3.1.
TEST(ProfilePropagation, OrbitAveragesContinueAnglesAcrossATurn) {
  qbal::ProfilePropagation run;
  run.samples_per_orbit = 2;
  for (const double g : {6.27, 6.28, 0.01 /* 2 pi + 0.0068 */}) {
    qbal::ElementSample sample;
    sample.time_s = static_cast<double>(run.samples.size());
    sample.elements.orbit = {7100e3, 0.05, 0.7, 1.0, g};
    run.samples.push_back(sample);
  }
  const auto averages = run.orbit_averages();
  ASSERT_EQ(averages.size(), 1u);
  EXPECT_DOUBLE_EQ(averages[0].elements.orbit.g_rad, 6.275);
  EXPECT_DOUBLE_EQ(averages[0].time_s, 1.0);
  run.samples[1].elements.orbit.g_rad = 6.28 - qbal::units::two_pi;  // the same angle, a turn below
  EXPECT_NEAR(run.orbit_averages()[0].elements.orbit.g_rad, 6.275, 1e-12);
}

// One sample per orbit of a denser run is the sparse run's sample, to the integrator's tolerance.
TEST(ProfilePropagation, DenserSamplesKeepThePerOrbitOnes) {
  qbal::ProfilePropagationSetup dense = worked_point(), sparse = worked_point();
  sparse.samples_per_orbit = 1;
  const auto a = qbal::propagate_with_profile(dense).once_per_orbit();
  const auto b = qbal::propagate_with_profile(sparse).once_per_orbit();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_NEAR(a[k].time_s, b[k].time_s, 1e-9 * b.back().time_s) << k;
    EXPECT_NEAR(a[k].elements.orbit.a_m, b[k].elements.orbit.a_m, 1e-3) << k;  // 7100 km to 1 mm
    EXPECT_NEAR(a[k].elements.orbit.g_rad, b[k].elements.orbit.g_rad, 1e-8) << k;
  }
}

TEST(ProfilePropagation, Refusals) {
  const auto refused = [](qbal::ProfilePropagationSetup s, const std::string& field) {
    try {
      qbal::propagate_with_profile(s);
      ADD_FAILURE() << field << ": not refused";
    } catch (const qbal::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  qbal::ProfilePropagationSetup s = worked_point();
  s.orbits = 3;  // not a multiple of 2
  refused(s, "orbits");
  s = worked_point();
  s.orbits_per_plan = 1;
  refused(s, "orbits per plan");
  s = worked_point();
  s.sun_longitude_rate_rad_s = std::nan("");
  refused(s, "sun longitude rate");
  s = worked_point();
  s.samples_per_orbit = 0;
  refused(s, "samples per orbit");
  s = worked_point();
  s.orbits = 20000;
  s.samples_per_orbit = 1000;  // 2e7 samples, though each plan's 2000 would do
  refused(s, "at most 1e7 samples in all");
  s = worked_point();
  s.held = HeldSet{Element::a, Element::e, Element::i, Element::h, Element::g};
  refused(s, "energy_momentum");
  s = worked_point();
  s.initial.e = 0.0;
  refused(s, "the argument of perigee g");
}

}  // namespace

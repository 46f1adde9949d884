// profile_propagation.hpp: the plans (when, at which sun longitude, from which elements), the
// samples stitched across them, and the refusals. Whether the histories hold what they promise is
// refereed in tests/verification/test_charge_profile_propagation_slow.cpp.
#include <gtest/gtest.h>

#include <cmath>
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
  // Two plans of (nearly) one length, fitted at 0, T, .., 4T: the line through the predicted path
  // has the plans' mean slope (exactly, for equal lengths: the path is symmetric about 2T).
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
  s.held = HeldSet{Element::a, Element::e, Element::i, Element::h, Element::g};
  refused(s, "energy_momentum");
  s = worked_point();
  s.initial.e = 0.0;
  refused(s, "e");
}

}  // namespace

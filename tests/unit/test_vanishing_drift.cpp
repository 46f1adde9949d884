// Where the SRP drift a charge cancels vanishes (vanishing_drift.hpp): the scale is the objective's
// own full-year peak, judged here against evaluate() over SunWindow::full_year(), an evaluation of
// its own; a single date at a zero of the drift is flagged, a window is not.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>

#include "qbal/evaluation.hpp"
#include "qbal/units.hpp"
#include "qbal/vanishing_drift.hpp"

namespace {

// The worked point of docs/physics.md with e = 1e-6: q_g (~1/e) is then far above q_h.
qbal::Orbit nearly_circular() { return qbal::orbit_from_km_deg(7100, 1e-6, 45, qbal::units::rad_to_deg(0.7), 63); }

// The scale is the objective's own charge over a full year, evaluate()'s full-year peak of it:
// q_h for constant:h, not the larger of q_h and q_g, whose 1/e would set a floor above q_h.
TEST(SrpChargeScale, IsTheObjectivesOwnFullYearPeak) {
  qbal::Environment env;
  env.srp_accel_m_s2 = 9.2e-5;
  qbal::EvaluationRequest year;
  year.orbit = nearly_circular();
  year.env = env;
  year.window = qbal::SunWindow::full_year();
  const qbal::Evaluation ev = qbal::evaluate(year);
  ASSERT_TRUE(ev.peak.q_h.q_C_kg && ev.peak.q_g.q_C_kg);
  ASSERT_GT(*ev.peak.q_g.q_C_kg, 1e3 * *ev.peak.q_h.q_C_kg);
  const auto scale = [&](const qbal::Objective& objective) {
    return qbal::srp_charge_scale_C_kg(objective, qbal::LawSet::secular, qbal::ShadowModel::none, year.orbit, env);
  };
  EXPECT_EQ(scale(qbal::Objective::constant(qbal::Element::h)), ev.peak.q_h.q_C_kg);
  EXPECT_EQ(scale(qbal::Objective::constant(qbal::Element::g)), ev.peak.q_g.q_C_kg);
  EXPECT_EQ(scale(qbal::Objective::larger_single_element()), ev.peak.q.q_C_kg);
  EXPECT_EQ(ev.srp_scale_C_kg, ev.peak.q.q_C_kg);
  // The switched history's scale is at least its least peak at any one date.
  const qbal::Objective switched = qbal::Objective::switched({qbal::Element::h, qbal::Element::g});
  const std::optional<double> switched_scale = scale(switched);
  ASSERT_TRUE(switched_scale.has_value());
  for (int deg = 0; deg < 360; deg += 30) {
    const auto at = qbal::objective_peak(switched, qbal::LawSet::secular, qbal::ShadowModel::none, year.orbit, env,
                                         qbal::SunWindow::at(qbal::units::deg_to_rad(deg)));
    ASSERT_TRUE(at.charge.q_C_kg.has_value()) << deg;
    EXPECT_LE(*at.charge.q_C_kg, *switched_scale * (1 + 1e-9)) << deg;
  }
  // Undefined where the objective is: e = 0 leaves q_g, and so the larger charge, unbounded.
  EXPECT_FALSE(qbal::srp_charge_scale_C_kg(qbal::Objective::larger_single_element(), qbal::LawSet::secular,
                                           qbal::ShadowModel::none, qbal::orbit_from_km_deg(7100, 0, 45, 40, 63), env)
                   .has_value());
}

TEST(SrpDriftVanishes, TheSentenceGivesThePeakTheFloorTheScaleAndTheWindowToAsk) {
  const std::string text = qbal::describe_vanishing_drift(1.157e-11, 2.706e-3, "--theta-deg LO:HI");
  for (const char* part : {"1.157e-11 C/kg", "noise floor 2.706e-09 C/kg", "1e-06 of this orbit's SRP scale",
                           "scale, 0.002706 C/kg", "(--theta-deg LO:HI)"})
    EXPECT_NE(text.find(part), std::string::npos) << part << " in " << text;
}

TEST(SrpDriftVanishes, AtMostTheNoiseFloorOfTheScale) {
  const double scale = 2.5e-3, floor = qbal::srp_noise_floor_C_kg(scale);
  EXPECT_DOUBLE_EQ(floor, 2.5e-9);
  EXPECT_TRUE(qbal::srp_drift_vanishes(0.0, scale));
  EXPECT_TRUE(qbal::srp_drift_vanishes(floor, scale));
  EXPECT_FALSE(qbal::srp_drift_vanishes(std::nextafter(floor, 1.0), scale));
  EXPECT_FALSE(qbal::srp_drift_vanishes(1e-4, scale));
  // SRP that drifts the element at no date (R_c = 0): no window escapes it, so it is not flagged.
  EXPECT_FALSE(qbal::srp_drift_vanishes(0.0, 0.0));
  // A singular place is a status of its own.
  EXPECT_FALSE(qbal::srp_drift_vanishes(std::nullopt, scale));
  EXPECT_FALSE(qbal::srp_drift_vanishes(1e-20, std::nullopt));
}

// The README's second eval example: GSO, e = 0.3, h = 90 deg, g = 0, the paper's laws and dipole,
// the sun at 0. g's SRP rate there is 1.3e-24 rad/s, a rounded zero, and the peak 4.3e-18 C/kg.
qbal::EvaluationRequest readme_gso_point(qbal::SunWindow window) {
  qbal::EvaluationRequest rq;
  rq.law_set = qbal::LawSet::paper;
  rq.env.dipole = qbal::DipolePolarity::paper;
  rq.env.srp_accel_m_s2 = 4.2e-5;
  rq.orbit = qbal::orbit_from_km_deg(42160, 0.3, 45, 90, 0);
  rq.window = window;
  return rq;
}

TEST(EvaluateSrpDrift, ASingleDateAtAZeroOfTheDriftIsFlagged) {
  const qbal::Evaluation at_zero = qbal::evaluate(readme_gso_point(qbal::SunWindow::at(0.0)));
  const qbal::Evaluation year = qbal::evaluate(readme_gso_point(qbal::SunWindow::full_year()));
  ASSERT_TRUE(at_zero.peak.q.q_C_kg && year.peak.q.q_C_kg && at_zero.srp_scale_C_kg);
  EXPECT_EQ(*at_zero.srp_scale_C_kg, *year.peak.q.q_C_kg);
  EXPECT_GT(*at_zero.srp_scale_C_kg, 1e-3);
  EXPECT_LT(*at_zero.peak.q.q_C_kg, 1e-15);
  EXPECT_TRUE(at_zero.srp_drift_vanishes);
  EXPECT_TRUE(at_zero.feasible);  // no charge is needed: that is within any q_max
  EXPECT_FALSE(year.srp_drift_vanishes);
}

// Without SRP (R_c = 0) every charge is 0 at every date: not a zero of a drift that a window escapes.
TEST(EvaluateSrpDrift, NoSrpAtAllIsNotFlagged) {
  qbal::EvaluationRequest rq = readme_gso_point(qbal::SunWindow::at(0.0));
  rq.env.srp_accel_m_s2 = 0.0;
  const qbal::Evaluation ev = qbal::evaluate(rq);
  ASSERT_TRUE(ev.peak.q.q_C_kg && ev.srp_scale_C_kg);
  EXPECT_EQ(*ev.srp_scale_C_kg, 0.0);
  EXPECT_FALSE(ev.srp_drift_vanishes);
}

TEST(EvaluateSrpDrift, AWindowOfDatesIsNotAZero) {
  const qbal::Evaluation month = qbal::evaluate(readme_gso_point({0.0, qbal::units::deg_to_rad(30.0)}));
  ASSERT_TRUE(month.peak.q.q_C_kg && month.srp_scale_C_kg);
  EXPECT_GT(*month.peak.q.q_C_kg, 0.1 * *month.srp_scale_C_kg);
  EXPECT_FALSE(month.srp_drift_vanishes);
}

}  // namespace

// The optimizer's final re-check (optimizer.hpp): the reported orbit lies in the box and meets
// the perigee limit exactly, and the constraint report judges it as the optimizer did. On the
// LEO problem the optimum lies on the perigee limit (q_g ~ 1/e pushes e up until it binds).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fmt/format.h>
#include <string>

#include "qbal/optimizer.hpp"
#include "qbal/problem.hpp"
#include "qbal/units.hpp"
#include "qbal/vanishing_drift.hpp"

namespace {

// The bundled LEO problem with another box in a and e (km and [lo, hi]) and perigee limit (km).
qbal::Problem leo_with(qbal::ElementRange a_km, qbal::ElementRange e, double perigee_km) {
  qbal::Problem p = qbal::load_problem(std::filesystem::path(QBAL_SOURCE_DIR) / "problems" / "leo_least_peak.toml");
  p.range(qbal::Element::a) = {a_km.lo * 1e3, a_km.hi * 1e3};
  p.range(qbal::Element::e) = e;
  p.constraints.perigee_altitude_min_m = perigee_km * 1e3;
  return p;
}

const qbal::ConstraintReport& report(const qbal::Summary& s, const std::string& name) {
  const auto it = std::find_if(s.constraints.begin(), s.constraints.end(),
                               [&](const qbal::ConstraintReport& c) { return c.name == name; });
  if (it == s.constraints.end()) throw std::runtime_error("no constraint " + name);
  return *it;
}

void expect_in_box_on_the_limit(const qbal::Problem& problem, const std::string& label) {
  const qbal::Summary s = qbal::optimize(problem);
  ASSERT_TRUE(s.usable) << label << ": " << s.message;
  const double elements[] = {s.orbit.a_m, s.orbit.e, s.orbit.i_rad, s.orbit.h_rad, s.orbit.g_rad};
  for (std::size_t k = 0; k < qbal::element_count; ++k)
    EXPECT_TRUE(problem.orbit[k].lo <= elements[k] && elements[k] <= problem.orbit[k].hi)
        << label << fmt::format(": element {} = {:.17g} outside [{:.17g}, {:.17g}]", k, elements[k],
                                problem.orbit[k].lo, problem.orbit[k].hi);
  EXPECT_GE(s.orbit.a_m * (1.0 - s.orbit.e), qbal::perigee_radius_min_m(problem)) << label;
  const qbal::ConstraintReport& perigee = report(s, "perigee_altitude_min");
  EXPECT_TRUE(perigee.satisfied) << label << ": " << *perigee.value << " km against " << perigee.limit << " km";
  EXPECT_TRUE(perigee.active) << label;
  EXPECT_NE(s.status, qbal::Termination::infeasible) << label;
}

// Altitudes typed with decimals do not round to "unsatisfied" on the limit (km differences of
// rounded radii did, for 300.0001 km).
TEST(OptimizerRecheck, APerigeeLimitWithDecimalsIsMetExactly) {
  for (const double km : {300.0, 300.0001, 123.4567, 299.9999, 410.25})
    expect_in_box_on_the_limit(leo_with({6878, 7378}, {0.001, 0.1}, km), fmt::format("perigee {} km", km));
}

// The perigee limit cuts the e range close to its lower end at the largest a (e <= 0.09486 at
// a = 7378 km): projecting onto the limit must not push e below its range nor a above its.
TEST(OptimizerRecheck, TheProjectionOntoThePerigeeLimitStaysInTheBox) {
  expect_in_box_on_the_limit(leo_with({6878, 7378}, {0.094, 0.2}, 300), "e from 0.094");
  // e's range starts exactly where the limit cuts it at a = 7378 km: projecting through e alone
  // would step below e_lo by rounding (the projection before daad7d3 returned e_lo - 1.6e-14).
  const double e_at_limit = 1.0 - (qbal::Environment{}.earth_radius_m + 300e3) / 7378e3;
  expect_in_box_on_the_limit(leo_with({6878, 7378}, {e_at_limit, 0.2}, 300), "e from the limit");
  expect_in_box_on_the_limit(leo_with({7000, 7378}, {0.09, 0.0949}, 300), "e up to 0.0949");
  expect_in_box_on_the_limit(leo_with({7378, 7378}, {0.001, 0.3}, 300), "a fixed");
  expect_in_box_on_the_limit(leo_with({6700, 9000}, {0.05, 0.05}, 300), "e fixed");
}

// A usable result never reads "infeasible" next to "feasible": the solver's epigraph view of
// infeasibility becomes "did not converge"; every other ending stands.
TEST(OptimizerRecheck, AUsableResultIsNeverReportedInfeasible) {
  using qbal::Termination;
  EXPECT_EQ(qbal::usable_summary_status(Termination::infeasible), Termination::failure);
  for (const Termination t : {Termination::converged, Termination::roundoff_limited, Termination::evaluation_limit,
                              Termination::time_limit, Termination::failure})
    EXPECT_EQ(qbal::usable_summary_status(t), t) << to_string(t);
}

TEST(OptimizerRecheck, TheChargeLimitReportJudgesAPeakAgainstQMax) {
  const qbal::ConstraintReport below = qbal::charge_limit_report(0.01, 0.03);
  EXPECT_TRUE(below.satisfied);
  EXPECT_FALSE(below.active);
  const qbal::ConstraintReport on = qbal::charge_limit_report(0.03 * (1.0 - 1e-7), 0.03);
  EXPECT_TRUE(on.satisfied);
  EXPECT_TRUE(on.active);
  const qbal::ConstraintReport above = qbal::charge_limit_report(0.031, 0.03);
  EXPECT_FALSE(above.satisfied);
  EXPECT_TRUE(above.active);
  const qbal::ConstraintReport undefined = qbal::charge_limit_report(std::nullopt, 0.03);
  EXPECT_FALSE(undefined.satisfied);
  EXPECT_TRUE(undefined.active);
  EXPECT_EQ(undefined.units, "C/kg");
}

// The augmented Lagrangians optimizer.hpp names as polishes (around LD_SLSQP) reach auto's
// optimum on the LEO problem, alone and after a global search.
TEST(OptimizerPipelines, AugmentedLagrangianPolishesAgreeWithAuto) {
  const qbal::Problem p = leo_with({6878, 7378}, {0.001, 0.1}, 300);
  const qbal::Summary reference = qbal::optimize(p);
  ASSERT_TRUE(reference.usable && reference.objective_value.q_C_kg) << reference.message;
  for (const char* pipeline : {"AUGLAG", "AUGLAG_EQ", "GN_DIRECT_L+AUGLAG"}) {
    qbal::OptimizeOptions options;
    options.pipeline = qbal::parse_pipeline(pipeline);
    const qbal::Summary s = qbal::optimize(p, options);
    ASSERT_TRUE(s.usable && s.objective_value.q_C_kg) << pipeline << ": " << s.message;
    EXPECT_NEAR(*s.objective_value.q_C_kg / *reference.objective_value.q_C_kg, 1.0, 1e-9)
        << pipeline << ": " << s.message;
    EXPECT_NE(s.message.find("AUGLAG"), std::string::npos) << pipeline << ": " << s.message;
  }
}

// At a single date the paper's GSO box holds an orbit where g's SRP drift vanishes (and h's, at
// h = 0, under the paper's laws): the least charge is zero there, and the optimizer says so
// instead of reporting its 1e-11 C/kg of tolerance as an optimum with a relative verification
// difference of 38. Over a quarter year of dates the same box has a real least charge.
TEST(OptimizerSrpDrift, AZeroOfTheDriftAtASingleDateIsNamedAndItsRelativeDifferenceLeftUndefined) {
  const qbal::Problem problem = qbal::load_problem(std::filesystem::path(QBAL_SOURCE_DIR) / "problems" / "gso_paper.toml");
  const qbal::Summary s = qbal::optimize(problem);
  ASSERT_TRUE(s.usable) << s.message;
  ASSERT_TRUE(s.objective_value.q_C_kg && s.srp_scale_C_kg);
  EXPECT_TRUE(s.srp_drift_vanishes) << *s.objective_value.q_C_kg << " against " << *s.srp_scale_C_kg;
  EXPECT_LE(*s.objective_value.q_C_kg, qbal::srp_noise_floor_C_kg(*s.srp_scale_C_kg));
  EXPECT_NE(s.message.find("the SRP drift vanishes here"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("a window of dates"), std::string::npos) << s.message;
  EXPECT_TRUE(s.verification.difference_C_kg.has_value());
  EXPECT_FALSE(s.verification.relative_difference.has_value());

  qbal::Problem quarter = problem;
  quarter.window = {0.0, qbal::units::deg_to_rad(90.0)};
  const qbal::Summary q = qbal::optimize(quarter);
  ASSERT_TRUE(q.usable && q.objective_value.q_C_kg) << q.message;
  EXPECT_FALSE(q.srp_drift_vanishes) << *q.objective_value.q_C_kg;
  EXPECT_EQ(q.message.find("vanishes"), std::string::npos) << q.message;
  EXPECT_TRUE(q.verification.relative_difference.has_value());
}

// runs_agreeing counts the polish runs at the least peak, on either side within
// run_agreement_tolerance relative, usable and meeting the perigee limit; at a zero of the SRP
// drift, every polish within the noise floor.
TEST(OptimizerRunsAgreeing, CountsThePolishRunsAtTheLeastPeak) {
  qbal::Summary s;
  s.usable = true;
  s.objective_value.q_C_kg = 2e-3;
  const auto run = [](const char* stage, bool usable, bool perigee, std::optional<double> q) {
    qbal::RunReport r;
    r.stage = stage;
    r.usable = usable;
    r.meets_perigee = perigee;
    r.objective_C_kg = q;
    return r;
  };
  s.runs = {run("polish 1/7", true, true, 2e-3),         run("polish 2/7", true, true, 2e-3 * (1 + 0.5e-6)),
            run("polish 3/7", true, true, 2e-3 * (1 - 0.5e-6)), run("polish 4/7", true, true, 2e-3 * (1 + 2e-6)),
            run("polish 5/7", false, true, 2e-3),        run("polish 6/7", true, false, 1.9e-3),
            run("polish 7/7", true, true, std::nullopt), run("global", true, true, 2e-3)};
  EXPECT_EQ(qbal::runs_agreeing(s), 3u);
  s.usable = false;
  EXPECT_EQ(qbal::runs_agreeing(s), 0u);
  // A zero of the drift: 1e-11 and 3e-10 both found it, under a noise floor of 1e-9.
  s.usable = true;
  s.objective_value.q_C_kg = 1e-11;
  s.srp_scale_C_kg = 1e-3;
  s.srp_drift_vanishes = true;
  s.runs = {run("polish 1/3", true, true, 1e-11), run("polish 2/3", true, true, 3e-10),
            run("polish 3/3", true, true, 5e-5)};
  EXPECT_EQ(qbal::runs_agreeing(s), 2u);
  // On the bundled problem, at least the run that gave the optimum agrees with it.
  const qbal::Summary leo = qbal::optimize(qbal::load_problem(std::filesystem::path(QBAL_SOURCE_DIR) / "problems" / "leo_least_peak.toml"));
  EXPECT_GE(qbal::runs_agreeing(leo), 1u);
}

}  // namespace

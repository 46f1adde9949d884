// The balance (balance.hpp) and the evaluation built on it (evaluation.hpp): the charges, their
// statuses at every singular place, and that no NaN leaves evaluate() for any law set there.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <limits>
#include <numbers>
#include <optional>

#include "qbal/balance.hpp"
#include "qbal/errors.hpp"
#include "qbal/evaluation.hpp"
#include "qbal/law_set.hpp"
#include "qbal/lorentz_laws.hpp"
#include "support/no_authority.hpp"

namespace {

using qbal::AveragedRates;
using qbal::ChargeStatus;
using qbal::Environment;
using qbal::LawSet;
using qbal::Orbit;
using qbal::orbit_from_km_deg;
using qbal::SunWindow;
using qbal::test_support::inclination_of_no_authority;

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double inf = std::numeric_limits<double>::infinity();
constexpr LawSet all_law_sets[] = {LawSet::secular, LawSet::paper, LawSet::quadrature};

const Orbit regular = orbit_from_km_deg(7100.0, 0.05, 45.0, 40.0, 63.0);

TEST(ChargeStatus, TokensAndSentences) {
  EXPECT_EQ(qbal::to_string(ChargeStatus::ok), "ok");
  EXPECT_EQ(qbal::to_string(ChargeStatus::circular_orbit), "circular_orbit");
  EXPECT_EQ(qbal::to_string(ChargeStatus::equatorial_orbit), "equatorial_orbit");
  EXPECT_EQ(qbal::to_string(ChargeStatus::no_authority), "no_authority");
  EXPECT_NE(qbal::describe(ChargeStatus::circular_orbit, "g").find("q_g"), std::string::npos);
  EXPECT_NE(qbal::describe(ChargeStatus::equatorial_orbit, "h").find("sin i"), std::string::npos);
  EXPECT_NE(qbal::describe(ChargeStatus::no_authority, "h").find("Lorentz rate of h"), std::string::npos);
}

TEST(SingularPlaces, ExactZerosOfEAndSinI) {
  EXPECT_TRUE(qbal::singular_places(orbit_from_km_deg(7100.0, 0.0, 45.0, 0.0, 0.0)).circular);
  EXPECT_FALSE(qbal::singular_places(orbit_from_km_deg(7100.0, 1e-12, 45.0, 0.0, 0.0)).circular);
  for (const double i_deg : {0.0, 180.0})
    EXPECT_TRUE(qbal::singular_places(orbit_from_km_deg(7100.0, 0.1, i_deg, 0.0, 0.0)).equatorial) << i_deg;
  EXPECT_TRUE(qbal::singular_places(Orbit{7.1e6, 0.1, std::numbers::pi, 0.0, 0.0}).equatorial);
  EXPECT_FALSE(qbal::singular_places(orbit_from_km_deg(7100.0, 0.1, 1e-6, 0.0, 0.0)).equatorial);
  EXPECT_FALSE(qbal::singular_places(orbit_from_km_deg(7100.0, 0.1, 180.0 - 1e-6, 0.0, 0.0)).equatorial);
}

// ---------------------------------------------------------------------------------------------

TEST(BalancingCharges, CancelTheSrpRateAtTheDate) {
  const Environment env;
  const AveragedRates rates = qbal::secular_rates(regular, env);
  for (const double th : {0.0, 1.0, 4.0}) {
    const auto q = qbal::balancing_charges(rates, regular, env, th);
    ASSERT_EQ(q.q_h.status, ChargeStatus::ok);
    ASSERT_EQ(q.q_g.status, ChargeStatus::ok);
    EXPECT_NEAR(rates.srp_hdot.at(th) + *q.q_h.q_C_kg * rates.lorentz_hdot_per_q, 0.0,
                1e-15 * std::abs(rates.srp_hdot.at(th)));
    EXPECT_NEAR(rates.srp_gdot.at(th) + *q.q_g.q_C_kg * rates.lorentz_gdot_per_q, 0.0,
                1e-15 * std::abs(rates.srp_gdot.at(th)));
  }
}

TEST(BalancingCharges, FlipSignWithThePolarity) {
  Environment earth, paper;
  paper.dipole = qbal::DipolePolarity::paper;
  const auto qe = qbal::balancing_charges(qbal::secular_rates(regular, earth), regular, earth, 0.3);
  const auto qp = qbal::balancing_charges(qbal::secular_rates(regular, paper), regular, paper, 0.3);
  EXPECT_DOUBLE_EQ(*qe.q_h.q_C_kg, -*qp.q_h.q_C_kg);
  EXPECT_DOUBLE_EQ(*qe.q_g.q_C_kg, -*qp.q_g.q_C_kg);
}

TEST(PeakBalancingCharges, OverallPeakIsTheLargerOfTheTwo) {
  const Environment env;
  const AveragedRates rates = qbal::secular_rates(regular, env);
  const auto peak = qbal::peak_balancing_charges(rates, regular, env, SunWindow::full_year());
  const auto raw = qbal::peak_charges(rates, SunWindow::full_year());
  EXPECT_EQ(*peak.q_h.q_C_kg, raw.q_h);
  EXPECT_EQ(*peak.q_g.q_C_kg, raw.q_g);
  EXPECT_EQ(*peak.q.q_C_kg, std::max(raw.q_h, raw.q_g));
  EXPECT_EQ(peak.q.status, ChargeStatus::ok);
}

TEST(BalancingCharges, NonFiniteChargeOnARegularOrbitIsAnInternalError) {
  const Environment env;
  AveragedRates broken = qbal::secular_rates(regular, env);
  broken.srp_hdot.cos_coeff = nan;
  EXPECT_THROW(qbal::balancing_charges(broken, regular, env, 0.0), qbal::InternalError);
  EXPECT_THROW(qbal::peak_balancing_charges(broken, regular, env, SunWindow::full_year()), qbal::InternalError);
  broken = qbal::secular_rates(regular, env);
  broken.srp_gdot.sin_coeff = inf;
  EXPECT_THROW(qbal::balancing_charges(broken, regular, env, 1.0), qbal::InternalError);
}

// ---------------------------------------------------------------------------------------------
// Singular places through the whole evaluation, for every law set.

qbal::Evaluation evaluate(LawSet law_set, const Orbit& o, const Environment& env = {},
                          SunWindow window = SunWindow::full_year()) {
  qbal::EvaluationRequest rq;
  rq.law_set = law_set;
  rq.orbit = o;
  rq.env = env;
  rq.window = window;
  return qbal::evaluate(rq);
}

void expect_no_nan(const std::optional<double>& v, const char* what) {
  if (v) {
    EXPECT_TRUE(std::isfinite(*v)) << what << " = " << *v;
  }
}

void expect_no_nan(const qbal::Evaluation& ev) {
  expect_no_nan(ev.srp_hdot_rad_s, "SRP hdot");
  expect_no_nan(ev.srp_gdot_rad_s, "SRP gdot");
  expect_no_nan(ev.lorentz_hdot_rad_s_per_C_kg, "Lorentz hdot");
  expect_no_nan(ev.lorentz_gdot_rad_s_per_C_kg, "Lorentz gdot");
  for (const qbal::Charge* c : {&ev.at_lo.q_h, &ev.at_lo.q_g, &ev.peak.q_h, &ev.peak.q_g, &ev.peak.q}) {
    expect_no_nan(c->q_C_kg, "charge");
    EXPECT_EQ(c->q_C_kg.has_value(), c->status == ChargeStatus::ok);
  }
  EXPECT_EQ(ev.feasible, ev.peak.q.q_C_kg.has_value() && *ev.peak.q.q_C_kg <= ev.request.q_max_C_kg);
}

TEST(EvaluateAtSingularPlaces, CircularOrbitLeavesQgUnboundedAndQhDefined) {
  for (const LawSet law : all_law_sets) {
    SCOPED_TRACE(qbal::to_string(law));
    const auto ev = evaluate(law, orbit_from_km_deg(7100.0, 0.0, 45.0, 40.0, 63.0));
    expect_no_nan(ev);
    EXPECT_EQ(ev.at_lo.q_g.status, ChargeStatus::circular_orbit);
    EXPECT_EQ(ev.peak.q_g.status, ChargeStatus::circular_orbit);
    EXPECT_EQ(ev.peak.q.status, ChargeStatus::circular_orbit);
    EXPECT_FALSE(ev.srp_gdot_rad_s.has_value());
    EXPECT_FALSE(ev.lorentz_gdot_rad_s_per_C_kg.has_value());
    EXPECT_FALSE(ev.feasible);
    // q_h is defined, and zero: the SRP node rate is proportional to e.
    ASSERT_EQ(ev.peak.q_h.status, ChargeStatus::ok);
    EXPECT_NEAR(*ev.peak.q_h.q_C_kg, 0.0, 1e-18);
    ASSERT_TRUE(ev.lorentz_hdot_rad_s_per_C_kg.has_value());
    EXPECT_NE(*ev.lorentz_hdot_rad_s_per_C_kg, 0.0);
  }
}

TEST(EvaluateAtSingularPlaces, EquatorialOrbitsLeaveBothChargesUndefined) {
  for (const LawSet law : all_law_sets) {
    for (const double i_deg : {0.0, 180.0}) {
      for (const double e : {0.0, 0.1}) {
        SCOPED_TRACE(testing::Message() << qbal::to_string(law) << ", i = " << i_deg << " deg, e = " << e);
        const auto ev = evaluate(law, orbit_from_km_deg(7100.0, e, i_deg, 40.0, 63.0));
        expect_no_nan(ev);
        EXPECT_EQ(ev.at_lo.q_h.status, ChargeStatus::equatorial_orbit);
        EXPECT_EQ(ev.at_lo.q_g.status, ChargeStatus::equatorial_orbit);
        EXPECT_EQ(ev.peak.q.status, ChargeStatus::equatorial_orbit);
        EXPECT_FALSE(ev.srp_hdot_rad_s || ev.srp_gdot_rad_s || ev.lorentz_hdot_rad_s_per_C_kg ||
                     ev.lorentz_gdot_rad_s_per_C_kg);
        EXPECT_FALSE(ev.feasible);
      }
    }
  }
}

void expect_no_authority(double a_km, double e, double i_deg, double g_deg, bool node) {
  const Environment env;
  const Orbit o = orbit_from_km_deg(a_km, e, i_deg, 10.0, g_deg);
  const auto secular = evaluate(LawSet::secular, o);
  expect_no_nan(secular);
  const qbal::Charge& element = node ? secular.peak.q_h : secular.peak.q_g;
  const qbal::Charge& other = node ? secular.peak.q_g : secular.peak.q_h;
  EXPECT_EQ(element.status, ChargeStatus::no_authority);
  EXPECT_EQ((node ? secular.at_lo.q_h : secular.at_lo.q_g).status, ChargeStatus::no_authority);
  EXPECT_EQ(other.status, ChargeStatus::ok);
  EXPECT_EQ(secular.peak.q.status, ChargeStatus::no_authority);
  EXPECT_FALSE(secular.feasible);
  // The rate itself is still reported (it is defined, merely zero).
  const auto& rate = node ? secular.lorentz_hdot_rad_s_per_C_kg : secular.lorentz_gdot_rad_s_per_C_kg;
  ASSERT_TRUE(rate.has_value());
  EXPECT_LT(std::abs(*rate), qbal::no_authority_threshold * env.dipole_T_m3 / std::pow(o.a_m, 3));
  // The other law sets: the referee agrees to rounding, the paper's laws put the zero elsewhere; no NaN either way.
  for (const LawSet law : {LawSet::paper, LawSet::quadrature}) {
    SCOPED_TRACE(qbal::to_string(law));
    expect_no_nan(evaluate(law, o));
  }
  EXPECT_EQ((node ? evaluate(LawSet::quadrature, o).peak.q_h : evaluate(LawSet::quadrature, o).peak.q_g).status,
            ChargeStatus::no_authority);
}

// Beyond GSO w = omega_E / n > 1, and near e = 0 <hdot_L>/q ~ K (w cos i - 1) vanishes at cos i = 1/w.
TEST(EvaluateAtSingularPlaces, NoAuthorityOverTheNode) {
  const double i_deg = inclination_of_no_authority(45000.0, 0.01, 30.0, true, 1.0, 60.0);
  const Environment env;
  const double w = env.earth_rotation_rad_s / qbal::mean_motion(45000e3, env.mu_m3_s2);
  EXPECT_NEAR(std::cos(qbal::units::deg_to_rad(i_deg)), 1.0 / w, 1e-3);
  expect_no_authority(45000.0, 0.01, i_deg, 30.0, true);
}

// In LEO <gdot_L>/q ~ K (3 cos i - w (cos^2 i + sin^2 i cos 2g / 4)) vanishes near i = 90 deg.
TEST(EvaluateAtSingularPlaces, NoAuthorityOverThePerigee) {
  const double i_deg = inclination_of_no_authority(7100.0, 0.05, 20.0, false, 80.0, 100.0);
  EXPECT_GT(i_deg, 85.0);
  EXPECT_LT(i_deg, 95.0);
  expect_no_authority(7100.0, 0.05, i_deg, 20.0, false);
}

// Just off the zero the charge is defined again, and large.
TEST(EvaluateAtSingularPlaces, AuthorityReturnsJustOffTheZero) {
  const double i_deg = inclination_of_no_authority(45000.0, 0.01, 30.0, true, 1.0, 60.0);
  const auto ev = evaluate(LawSet::secular, orbit_from_km_deg(45000.0, 0.01, i_deg + 1e-3, 10.0, 30.0));
  ASSERT_EQ(ev.peak.q_h.status, ChargeStatus::ok);
  EXPECT_GT(*ev.peak.q_h.q_C_kg, 1.0);
}

// ---------------------------------------------------------------------------------------------
// evaluate() validates everything it is given.

qbal::InputError evaluation_error(const qbal::EvaluationRequest& rq) {
  try {
    qbal::evaluate(rq);
  } catch (const qbal::InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError";
  return {"", "", ""};
}

TEST(EvaluateValidation, RejectsBadChargeLimit) {
  for (const double bad : {0.0, -0.03, nan, inf}) {
    qbal::EvaluationRequest rq;
    rq.orbit = regular;
    rq.q_max_C_kg = bad;
    const auto e = evaluation_error(rq);
    EXPECT_EQ(e.field(), "q_max_C_kg");
    EXPECT_EQ(e.value(), qbal::format_number(bad));
    EXPECT_NE(e.allowed().find("> 0 (C/kg)"), std::string::npos);
  }
}

TEST(EvaluateValidation, ValidatesOrbitEnvironmentAndWindow) {
  qbal::EvaluationRequest rq;
  rq.orbit = orbit_from_km_deg(7100.0, 1.2, 45.0, 0.0, 0.0);
  EXPECT_EQ(evaluation_error(rq).field(), "e");
  rq.orbit = orbit_from_km_deg(7100.0, 0.2, 45.0, 0.0, 0.0);
  EXPECT_EQ(evaluation_error(rq).field(), "a_km");
  rq.orbit = regular;
  rq.env.srp_accel_m_s2 = -1.0;
  EXPECT_EQ(evaluation_error(rq).field(), "srp acceleration R_c");
  rq.env = {};
  rq.window = {1.0, 0.5};
  EXPECT_EQ(evaluation_error(rq).field(), "sun_longitude_deg");
  rq.window = SunWindow::full_year();
  rq.law_set = LawSet::quadrature;
  rq.quadrature.nodes = 4;
  EXPECT_EQ(evaluation_error(rq).field(), "quadrature nodes");
}

TEST(EvaluateFeasibility, ComparesThePeakWithTheLimit) {
  qbal::EvaluationRequest rq;
  rq.orbit = regular;
  rq.window = SunWindow::full_year();
  const auto ev = qbal::evaluate(rq);
  ASSERT_TRUE(ev.peak.q.q_C_kg.has_value());
  rq.q_max_C_kg = *ev.peak.q.q_C_kg;
  EXPECT_TRUE(qbal::evaluate(rq).feasible);
  rq.q_max_C_kg = std::nextafter(*ev.peak.q.q_C_kg, 0.0);
  EXPECT_FALSE(qbal::evaluate(rq).feasible);
}

}  // namespace

// The paper's laws (paper_laws.hpp) against a literal transcription of the printed equations,
// evaluated at the sun longitude directly instead of through SunLinear, with E and (1 - eta)/e in
// their printed forms. Whether the printed laws are right is tests/verification/test_paper_reproduction.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "qbal/evaluation.hpp"
#include "qbal/law_set.hpp"
#include "qbal/paper_laws.hpp"

namespace {

using qbal::AveragedRates;
using qbal::Environment;
using qbal::Orbit;

struct Printed {
  double hdot_r, gdot_r, hdot_l_per_q, gdot_l_per_q;
};

// Eqs. (14), (17), (18a-c), (22), (23), (28), (29), as typeset (m = +z).
Printed as_typeset(const Orbit& o, const Environment& env, double th) {
  const double e = o.e, a = o.a_m, mu = env.mu_m3_s2, rc = env.srp_accel_m_s2, B = env.dipole_T_m3;
  const double s = std::sin(o.i_rad), c = std::cos(o.i_rad), g = o.g_rad, h = o.h_rad;
  const double s1 = std::sin(env.obliquity_rad), c1 = std::cos(env.obliquity_rad);
  const double v_over_n = env.earth_rotation_rad_s / std::sqrt(mu / (a * a * a));
  const double root = std::sqrt(1.0 - e * e);
  const double K = std::sin(h) * std::cos(th) - c1 * std::cos(h) * std::sin(th) + c1 * std::sin(th);
  const double hdot_r = rc / e * std::sqrt(a / mu) * (1.0 - root) * K * std::sin(g);
  const double E = (1.0 - std::sqrt((1.0 - e) / (1.0 + e)) - e * std::sqrt((1.0 - e) / (1.0 + e))) / (e * e);
  const double G1 = (s * s1 + c * c1 * std::cos(h)) * std::sin(th) * std::sin(g) -
                    c * std::sin(h) * std::cos(th) * std::sin(g) +
                    (std::cos(h) * std::cos(th) + c1 * std::sin(h) * std::sin(th)) * std::cos(g);
  const double G2 = (s * s1 * std::sin(th) + (1.0 - c) * std::sin(h) * std::cos(th)) * std::sin(g) -
                    (1.0 + c * c1) * std::cos(h) * std::sin(th) * std::sin(g) +
                    (1.0 + c1) * std::sin(h) * std::sin(th) * std::cos(g) + std::cos(g + h + th);
  const double gdot_r = c * hdot_r + rc / e * std::sqrt(a * (1.0 - e * e) / mu) * (G1 - E * G2);
  const double A1 = B / (2.0 * a * a * a * std::pow(1.0 - e * e, 3));
  const double A2 = 2.0 * c * std::pow(root, 3) * v_over_n - (2.0 + 3.0 * e * e);
  const double B1 = (3.0 * s * s - 4.0) * std::pow(root, 3) * v_over_n + (8.0 + 7.0 * e * e) * c;
  const double B2 = s * s * std::pow(root, 3) * v_over_n - e * e * c;
  return {hdot_r, gdot_r, A1 * (A2 + e * e * std::cos(2.0 * g)), A1 * (B1 + B2 * std::cos(2.0 * g))};
}

Environment paper_polarity() {
  Environment env;
  env.dipole = qbal::DipolePolarity::paper;
  return env;
}

// Relative to the size of the rate's terms, since the rates pass through zero.
TEST(PaperLaws, MatchTheTypesetEquationsAtAnySunLongitude) {
  std::mt19937_64 rng(1423);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Environment env = paper_polarity();
  for (int k = 0; k < 1000; ++k) {
    // e >= 0.01: the printed E loses digits to cancellation below that.
    const Orbit o = qbal::orbit_from_km_deg(7000.0 + 38000.0 * unit(rng), 0.01 + 0.8 * unit(rng), 1.0 + 178.0 * unit(rng),
                                            360.0 * unit(rng), 360.0 * unit(rng));
    const double th = qbal::units::two_pi * unit(rng);
    const Printed p = as_typeset(o, env, th);
    const AveragedRates r = qbal::paper_rates(o, env);
    const double srp_size = env.srp_accel_m_s2 * std::sqrt(o.a_m / env.mu_m3_s2) / o.e;
    const double lorentz_size = 20.0 * env.dipole_T_m3 / std::pow(o.a_m * (1.0 - o.e * o.e), 3);
    ASSERT_NEAR(r.srp_hdot.at(th), p.hdot_r, 1e-12 * srp_size) << k;
    ASSERT_NEAR(r.srp_gdot.at(th), p.gdot_r, 1e-12 * srp_size) << k;
    ASSERT_NEAR(r.lorentz_hdot_per_q, p.hdot_l_per_q, 1e-14 * lorentz_size) << k;
    ASSERT_NEAR(r.lorentz_gdot_per_q, p.gdot_l_per_q, 1e-14 * lorentz_size) << k;
  }
}

TEST(PaperLaws, EarthPolarityFlipsOnlyTheLorentzRates) {
  const Orbit o = qbal::orbit_from_km_deg(7100.0, 0.05, 45.0, 40.0, 63.0);
  const AveragedRates paper = qbal::paper_rates(o, paper_polarity());
  const AveragedRates earth = qbal::paper_rates(o, Environment{});
  EXPECT_EQ(earth.lorentz_hdot_per_q, -paper.lorentz_hdot_per_q);
  EXPECT_EQ(earth.lorentz_gdot_per_q, -paper.lorentz_gdot_per_q);
  EXPECT_EQ(earth.srp_hdot.cos_coeff, paper.srp_hdot.cos_coeff);
  EXPECT_EQ(earth.srp_gdot.sin_coeff, paper.srp_gdot.sin_coeff);
}

// The paper's claim after eq. (29): the Lorentz rates are invariant under (i, g) -> (-i, -g).
TEST(PaperLaws, LorentzRatesInvariantUnderTheStatedSymmetry) {
  const Environment env = paper_polarity();
  const Orbit o{7.1e6, 0.1, 0.7, 0.3, 1.9};
  const Orbit mirrored{o.a_m, o.e, -o.i_rad, o.h_rad, -o.g_rad};
  EXPECT_DOUBLE_EQ(qbal::paper_rates(mirrored, env).lorentz_hdot_per_q, qbal::paper_rates(o, env).lorentz_hdot_per_q);
  EXPECT_DOUBLE_EQ(qbal::paper_rates(mirrored, env).lorentz_gdot_per_q, qbal::paper_rates(o, env).lorentz_gdot_per_q);
}

// At e = 0 the true-anomaly and the time average are the same average: the node laws must agree
// with the secular ones there (the perigee laws need not: their 1/e terms keep an O(1) difference).
TEST(PaperLaws, NodeLawsMeetTheSecularOnesOnCircularOrbits) {
  const Environment env = paper_polarity();
  for (const double i_deg : {10.0, 45.0, 100.0}) {
    for (const double a_km : {7100.0, 42160.0, 60000.0}) {
      const Orbit o = qbal::orbit_from_km_deg(a_km, 0.0, i_deg, 30.0, 50.0);
      const AveragedRates paper = qbal::paper_rates(o, env);
      const AveragedRates secular = qbal::secular_rates(o, env);
      EXPECT_NEAR(paper.lorentz_hdot_per_q, secular.lorentz_hdot_per_q, 1e-15 * std::abs(secular.lorentz_hdot_per_q));
      EXPECT_EQ(paper.srp_hdot.cos_coeff, 0.0);
      EXPECT_EQ(paper.srp_hdot.sin_coeff, 0.0);
    }
  }
}

// The rewritings (1 - eta)/e = e/(1 + eta) and E = 1/(1 + eta) keep eq. (14) finite and accurate
// as e -> 0, where the printed forms cancel to nothing.
TEST(PaperLaws, NodeRateStaysAccurateAsEccentricityVanishes) {
  const Environment env = paper_polarity();
  for (const double e : {1e-4, 1e-8, 1e-12}) {
    const Orbit o = qbal::orbit_from_km_deg(7100.0, e, 45.0, 90.0, 90.0);
    // (1 - eta)/e -> e/2, K = sin h = 1, sin g = 1 at th = 0.
    const double limit = env.srp_accel_m_s2 * std::sqrt(o.a_m / env.mu_m3_s2) * e / 2.0;
    EXPECT_NEAR(qbal::paper_rates(o, env).srp_hdot.at(0.0), limit, 1e-6 * limit) << e;
  }
  const AveragedRates circular = qbal::paper_rates(qbal::orbit_from_km_deg(7100.0, 0.0, 45.0, 90.0, 90.0), env);
  EXPECT_TRUE(std::isfinite(circular.lorentz_gdot_per_q));
  EXPECT_FALSE(std::isfinite(circular.srp_gdot.cos_coeff));  // the documented 1/e of eq. (17)
}

// Erratum 1 (docs/errata.md) seen from outside: the printed K is sin h cos th - c1 cos h sin th +
// c1 sin th, whose last two terms cancel at h = 0, so the paper's node law has no SRP drift there
// at any date. The secular laws, with the corrected term, give a full-year peak q_h of 7.93e-2 C/kg
// at GSO, e = 0.3, g = 90 deg: `qbal eval --preset gso --e 0.3 --h-deg 0 --g-deg 90 --model secular
// --dipole paper --theta-deg 0:360` prints it.
TEST(PaperLaws, ThePrintedNodeLawHasNoSrpDriftAtAZeroNodeAtAnyDate) {
  Environment env = paper_polarity();
  env.srp_accel_m_s2 = 4.2e-5;
  const Orbit o = qbal::orbit_from_km_deg(42160.0, 0.3, 45.0, 0.0, 90.0);
  const AveragedRates paper = qbal::paper_rates(o, env);
  EXPECT_EQ(paper.srp_hdot.cos_coeff, 0.0);
  EXPECT_EQ(paper.srp_hdot.sin_coeff, 0.0);
  qbal::EvaluationRequest year;
  year.orbit = o;
  year.env = env;
  year.window = qbal::SunWindow::full_year();
  const qbal::Evaluation secular = qbal::evaluate(year);
  ASSERT_TRUE(secular.peak.q_h.q_C_kg.has_value());
  EXPECT_NEAR(*secular.peak.q_h.q_C_kg, 7.93298e-2, 1e-5 * 7.93298e-2);
  year.law_set = qbal::LawSet::paper;
  EXPECT_EQ(qbal::evaluate(year).peak.q_h.q_C_kg, 0.0);
}

}  // namespace

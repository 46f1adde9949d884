// The paper's printed laws (paper_laws.hpp) against the referee averaged over TRUE anomaly, its
// worked numbers and its stated ranges, and the size of every erratum listed in docs/errata.md.
// Each test named Erratum* measures one discrepancy; docs/errata.md quotes the figures they print.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <boost/math/tools/minima.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <tuple>

#include "qbal/evaluation.hpp"
#include "qbal/forces.hpp"
#include "qbal/gauss_equations.hpp"
#include "qbal/law_set.hpp"
#include "qbal/paper_laws.hpp"
#include "qbal/quadrature_laws.hpp"
#include "support/random_orbits.hpp"

namespace {

using qbal::AveragedRates;
using qbal::Environment;
using qbal::Orbit;
using qbal::units::deg_to_rad;

constexpr std::uint64_t seed = 0x1423'2020;
constexpr qbal::QuadratureOptions true_anomaly{qbal::AnomalyAverage::true_anomaly};

Environment paper_env(double srp_accel_m_s2 = 9.2e-5) {
  Environment env;
  env.dipole = qbal::DipolePolarity::paper;
  env.srp_accel_m_s2 = srp_accel_m_s2;
  return env;
}

// shared/physics.md's worked point.
const Orbit worked_point{7100e3, 0.05, deg_to_rad(45.0), 0.7, 1.1};

using qbal::test_support::random_orbit;

struct PaperTerms {
  double eta, s, c, s1, c1, sqrt_a_mu, c_e, big_e;
};
PaperTerms paper_terms(const Orbit& o, const Environment& env) {
  const double eta = std::sqrt(1.0 - o.e * o.e);
  const double sqrt_a_mu = std::sqrt(o.a_m / env.mu_m3_s2);
  return {eta,
          std::sin(o.i_rad),
          std::cos(o.i_rad),
          std::sin(env.obliquity_rad),
          std::cos(env.obliquity_rad),
          sqrt_a_mu,
          env.srp_accel_m_s2 / o.e * sqrt_a_mu * eta,
          (1.0 - eta) / (o.e * o.e)};
}

// ---------------------------------------------------------------------------------------------
// Eqs. (22)-(23), (28)-(29) and (14) at th = 0 are averages over true anomaly.

TEST(PaperReproduction, LorentzLawsAreTrueAnomalyAverages) {
  std::mt19937_64 rng(seed);
  double worst_h = 0.0, worst_g = 0.0;
  for (const auto polarity : {qbal::DipolePolarity::paper, qbal::DipolePolarity::earth}) {
    Environment env = paper_env();
    env.dipole = polarity;
    for (int k = 0; k < 500; ++k) {
      const Orbit o = random_orbit(rng, env);
      const AveragedRates printed = qbal::paper_rates(o, env);
      const AveragedRates referee = qbal::quadrature_rates(o, env, true_anomaly);
      // Relative to A1 times the sum of the magnitudes of the bracket's terms (eqs. 23, 29).
      const PaperTerms t = paper_terms(o, env);
      const double w_eta3 = env.earth_rotation_rad_s / qbal::mean_motion(o.a_m, env.mu_m3_s2) * t.eta * t.eta * t.eta;
      const double e2 = o.e * o.e;
      const double a1 = env.dipole_T_m3 / (2.0 * std::pow(o.a_m, 3) * std::pow(t.eta, 6));
      const double size_h = a1 * (2.0 * std::abs(t.c) * w_eta3 + 2.0 + 4.0 * e2);
      const double size_g = a1 * ((4.0 - 3.0 * t.s * t.s) * w_eta3 + (8.0 + 8.0 * e2) * std::abs(t.c) + t.s * t.s * w_eta3);
      worst_h = std::max(worst_h, std::abs(printed.lorentz_hdot_per_q - referee.lorentz_hdot_per_q) / size_h);
      worst_g = std::max(worst_g, std::abs(printed.lorentz_gdot_per_q - referee.lorentz_gdot_per_q) / size_g);
    }
  }
  std::printf("printed Lorentz laws vs true-anomaly quadrature: worst h %.2e, g %.2e of the term sizes\n", worst_h,
              worst_g);
  EXPECT_LT(worst_h, 1e-10);
  EXPECT_LT(worst_g, 1e-10);
}

TEST(PaperReproduction, SrpNodeLawIsTrueAnomalyAverageAtSunLongitudeZero) {
  std::mt19937_64 rng(seed + 1);
  const Environment env = paper_env();
  double worst = 0.0;
  for (int k = 0; k < 500; ++k) {
    const Orbit o = random_orbit(rng, env);
    const PaperTerms t = paper_terms(o, env);
    // Eq. (14) with sin g and K replaced by their bound 1.
    const double size = env.srp_accel_m_s2 / o.e * t.sqrt_a_mu * (1.0 - t.eta);
    const double printed = qbal::paper_rates(o, env).srp_hdot.at(0.0);
    const double referee = qbal::quadrature_rates(o, env, true_anomaly).srp_hdot.at(0.0);
    worst = std::max(worst, std::abs(printed - referee) / size);
  }
  std::printf("printed eq. (14) at th = 0 vs true-anomaly quadrature: worst %.2e of the term size\n", worst);
  EXPECT_LT(worst, 1e-10);
}

// ---------------------------------------------------------------------------------------------
// Erratum 1: K's last term is (cos i / sin i) sin eps sin th, printed as cos eps sin th.

TEST(PaperReproduction, Erratum1_KTermOfEq13And14) {
  std::mt19937_64 rng(seed + 2);
  const Environment env = paper_env();
  for (int k = 0; k < 200; ++k) {
    const Orbit o = random_orbit(rng, env);
    const PaperTerms t = paper_terms(o, env);
    const double scale = env.srp_accel_m_s2 / o.e * t.sqrt_a_mu * (1.0 - t.eta) * std::sin(o.g_rad);
    const double corrected_sin_coeff = scale * (-t.c1 * std::cos(o.h_rad) + t.c / t.s * t.s1);
    const double referee = qbal::quadrature_rates(o, env, true_anomaly).srp_hdot.sin_coeff;
    ASSERT_NEAR(corrected_sin_coeff, referee, 1e-10 * std::abs(scale) * (1.0 + std::abs(t.c / t.s)));
  }
  // The size at the worked point and the paper's cases, at th = 90 deg where the term is largest.
  const auto report = [&](const char* name, const Orbit& o, const Environment& e) {
    const double printed = qbal::paper_rates(o, e).srp_hdot.at(deg_to_rad(90.0));
    const double referee = qbal::quadrature_rates(o, e, true_anomaly).srp_hdot.at(deg_to_rad(90.0));
    std::printf("erratum 1 (%s, th = 90 deg): printed %.6e, true-anomaly average %.6e rad/s, ratio %.4f\n", name,
                printed, referee, printed / referee);
    return printed / referee;
  };
  // At the worked point the printed term even flips the sign of the rate.
  EXPECT_NEAR(report("worked point", worked_point, env), -0.7098, 1e-4);
  // At h = 90 deg and i = 45 deg the printed K is cos eps where the true one is sin eps.
  EXPECT_NEAR(report("LEO e 0.1 h 90 g 90", qbal::orbit_from_km_deg(7100.0, 0.1, 45.0, 90.0, 90.0), env),
              std::cos(env.obliquity_rad) / std::sin(env.obliquity_rad), 1e-9);
  // And at th = 0, where all the paper's figures are drawn, the error vanishes exactly.
  EXPECT_NEAR(qbal::paper_rates(worked_point, env).srp_hdot.at(0.0),
              qbal::quadrature_rates(worked_point, env, true_anomaly).srp_hdot.at(0.0), 1e-24);
}

// ---------------------------------------------------------------------------------------------
// Erratum 2: the f-average of the g rate is -cos i <hdot_R> + C_e (S.P)(1 + E); eq. (17) prints
// +cos i <hdot_R> + C_e (G1 - E G2) with G1 = G2 = S.P at th = 0.

TEST(PaperReproduction, Erratum2_SrpPerigeeLawEq17) {
  std::mt19937_64 rng(seed + 3);
  const Environment env = paper_env();
  std::uniform_real_distribution<double> theta(0.0, qbal::units::two_pi);
  for (int k = 0; k < 200; ++k) {
    const Orbit o = random_orbit(rng, env);
    const PaperTerms t = paper_terms(o, env);
    const double th = theta(rng);
    const AveragedRates referee = qbal::quadrature_rates(o, env, true_anomaly);
    const double s_dot_p = qbal::sun_direction(th, env.obliquity_rad).dot(qbal::perifocal_frame(o).p);
    const double corrected = -t.c * referee.srp_hdot.at(th) + t.c_e * s_dot_p * (1.0 + t.big_e);
    ASSERT_NEAR(corrected, referee.srp_gdot.at(th), 1e-10 * 3.0 * t.c_e + 1e-10 * std::abs(referee.srp_hdot.at(th)));
  }
  const auto ratio = [&](const char* name, const Orbit& o, const Environment& e) {
    const double printed = qbal::paper_rates(o, e).srp_gdot.at(0.0);
    const double referee = qbal::quadrature_rates(o, e, true_anomaly).srp_gdot.at(0.0);
    const double secular = qbal::secular_rates(o, e).srp_gdot.at(0.0);
    std::printf("erratum 2 (%s, th = 0): printed %.6e, true-anomaly average %.6e, secular %.6e rad/s; "
                "printed / f-average %.4f\n", name, printed, referee, secular, printed / referee);
    return printed / referee;
  };
  // About a third: (1 - E) against (1 + E) with E -> 1/2 as e -> 0, and the sign of c <hdot_R>.
  EXPECT_NEAR(ratio("worked point", worked_point, env), 0.3254, 1e-4);
  EXPECT_NEAR(ratio("LEO e 0.1 h 90 g 45", qbal::orbit_from_km_deg(7100.0, 0.1, 45.0, 90.0, 45.0), env), 0.3278,
              1e-4);
  EXPECT_NEAR(ratio("GSO e 0.3 h 90 g 45", qbal::orbit_from_km_deg(42160.0, 0.3, 45.0, 90.0, 45.0), paper_env(4.2e-5)),
              0.2820, 1e-4);
}

// ---------------------------------------------------------------------------------------------
// Erratum 3: eqs. (30)-(31) as typeset, q_h = -A1 <hdot_R> / (e (A2 + e^2 cos 2g)) and
// q_g = -A1 <gdot_R> / (B1 + B2 cos 2g), against the solutions of (14) + (22) = 0 and (17) + (28) = 0.

TEST(PaperReproduction, Erratum3_ChargeFormulasEq30And31) {
  const Environment env = paper_env();
  const Orbit& o = worked_point;
  const AveragedRates printed = qbal::paper_rates(o, env);
  const double eta = std::sqrt(1.0 - o.e * o.e);
  const double a1 = env.dipole_T_m3 / (2.0 * std::pow(o.a_m, 3) * std::pow(eta, 6));
  const double bracket_h = printed.lorentz_hdot_per_q / a1;
  const double bracket_g = printed.lorentz_gdot_per_q / a1;
  const double typeset_q_h = -a1 * printed.srp_hdot.at(0.0) / (o.e * bracket_h);
  const double typeset_q_g = -a1 * printed.srp_gdot.at(0.0) / bracket_g;
  const auto solved = qbal::balancing_charges(printed, o, env, 0.0);
  // The solutions do cancel the sums, and the typeset forms do not.
  EXPECT_NEAR(printed.srp_hdot.at(0.0) + *solved.q_h.q_C_kg * printed.lorentz_hdot_per_q, 0.0, 1e-24);
  EXPECT_NEAR(printed.srp_gdot.at(0.0) + *solved.q_g.q_C_kg * printed.lorentz_gdot_per_q, 0.0, 1e-22);
  std::printf("erratum 3 (worked point): q_h typeset %.6e vs solved %.6e C/kg (ratio %.4e = A1^2/e); "
              "q_g typeset %.6e vs solved %.6e C/kg (ratio %.4e = A1^2), A1 = %.6e T\n",
              typeset_q_h, *solved.q_h.q_C_kg, typeset_q_h / *solved.q_h.q_C_kg, typeset_q_g, *solved.q_g.q_C_kg,
              typeset_q_g / *solved.q_g.q_C_kg, a1);
  EXPECT_NEAR(typeset_q_h / *solved.q_h.q_C_kg, a1 * a1 / o.e, 1e-12 * a1 * a1 / o.e);
  EXPECT_NEAR(typeset_q_g / *solved.q_g.q_C_kg, a1 * a1, 1e-12 * a1 * a1);
  EXPECT_LT(std::abs(typeset_q_h), 1e-12);  // some 1e-14 C/kg: nothing like the paper's figures
  // A1 depends on a and e only: the factors at the paper's cases.
  for (const auto& [name, a_km, e] : {std::tuple{"LEO e 0.1", 7100.0, 0.1}, std::tuple{"GSO e 0.3", 42160.0, 0.3}}) {
    const double eta_case = std::sqrt(1.0 - e * e);
    const double a1_case = env.dipole_T_m3 / (2.0 * std::pow(a_km * 1e3, 3) * std::pow(eta_case, 6));
    std::printf("erratum 3 (%s): typeset q_h / solved q_h = A1^2 / e = %.4e, q_g: A1^2 = %.4e\n", name,
                a1_case * a1_case / e, a1_case * a1_case);
  }
}

// ---------------------------------------------------------------------------------------------
// Erratum 4: averaged over true anomaly, the Lorentz force changes a; over time it does not.

struct SemiMajorAxisRate {
  double average;       // m/s per C/kg
  double mean_of_size;  // mean of |da/dt| along the orbit, the scale of the average
};

SemiMajorAxisRate lorentz_adot(const Orbit& o, const Environment& env, qbal::AnomalyAverage over) {
  const int nodes = qbal::default_quadrature_nodes(o.e);
  const auto frame = qbal::perifocal_frame(o);
  double sum = 0.0, size = 0.0, weights = 0.0;
  for (int k = 0; k < nodes; ++k) {
    const double angle = qbal::units::two_pi * k / nodes;
    const bool mean = over == qbal::AnomalyAverage::mean;
    const auto pt = mean ? qbal::orbit_point_at_eccentric_anomaly(o, frame, angle, env.mu_m3_s2)
                         : qbal::orbit_point_at_true_anomaly(o, frame, angle, env.mu_m3_s2);
    const double weight = mean ? pt.radius_m / o.a_m : 1.0;  // dM = (r/a) dE
    const double adot =
        qbal::gauss_rates(o, frame, pt, qbal::lorentz_accel_per_charge(pt.position_m, pt.velocity_m_s, env),
                          env.mu_m3_s2)
            .a_m_s;
    sum += weight * adot;
    size += weight * std::abs(adot);
    weights += weight;
  }
  return {sum / weights, size / weights};
}

TEST(PaperReproduction, Erratum4_TrueAnomalyAverageOfLorentzAdotIsNotZero) {
  std::mt19937_64 rng(seed + 4);
  const Environment env = paper_env();
  for (int k = 0; k < 200; ++k) {
    const Orbit o = random_orbit(rng, env);
    const SemiMajorAxisRate time_average = lorentz_adot(o, env, qbal::AnomalyAverage::mean);
    ASSERT_LT(std::abs(time_average.average), 1e-12 * time_average.mean_of_size);
  }
  const auto report = [&](const char* name, const Orbit& o) {
    const SemiMajorAxisRate f = lorentz_adot(o, env, qbal::AnomalyAverage::true_anomaly);
    const SemiMajorAxisRate t = lorentz_adot(o, env, qbal::AnomalyAverage::mean);
    std::printf("erratum 4 (%s): <da/dt>_f = %.6e m/s per C/kg (%.3e of <|da/dt|>), <da/dt>_M = %.3e\n", name,
                f.average, f.average / f.mean_of_size, t.average);
    return f.average / f.mean_of_size;
  };
  EXPECT_GT(std::abs(report("worked point", worked_point)), 1e-3);
  EXPECT_GT(std::abs(report("LEO e 0.1 h 90 g 45", qbal::orbit_from_km_deg(7100.0, 0.1, 45.0, 90.0, 45.0))), 1e-3);
  EXPECT_GT(std::abs(report("GSO e 0.3 h 90 g 45", qbal::orbit_from_km_deg(42160.0, 0.3, 45.0, 90.0, 45.0))), 1e-3);
}

// ---------------------------------------------------------------------------------------------
// shared/physics.md's worked table, through the whole evaluation, to the 7 digits it prints.

std::string printed(double value) { return fmt::format("{:.6e}", value); }

qbal::Evaluation evaluate_worked_point(qbal::LawSet law_set, qbal::SunWindow window) {
  qbal::EvaluationRequest rq;
  rq.law_set = law_set;
  rq.orbit = worked_point;
  rq.env = paper_env();
  rq.window = window;
  return qbal::evaluate(rq);
}

TEST(PaperReproduction, WorkedTableSecularColumn) {
  const auto ev = evaluate_worked_point(qbal::LawSet::secular, qbal::SunWindow::at(0.0));
  EXPECT_EQ(printed(*ev.lorentz_hdot_rad_s_per_C_kg), "-2.134510e-05");
  EXPECT_EQ(printed(*ev.lorentz_gdot_rad_s_per_C_kg), "4.693602e-05");
  EXPECT_EQ(printed(*ev.srp_hdot_rad_s), "5.293764e-10");
  EXPECT_EQ(printed(*ev.srp_gdot_rad_s), "-2.209601e-08");
  EXPECT_EQ(printed(*ev.at_lo.q_h.q_C_kg), "2.480084e-05");
  EXPECT_EQ(printed(*ev.at_lo.q_g.q_C_kg), "4.707687e-04");
  const auto year = evaluate_worked_point(qbal::LawSet::secular, qbal::SunWindow::full_year());
  EXPECT_EQ(printed(*year.peak.q_h.q_C_kg), "2.742281e-05");
  EXPECT_EQ(printed(*year.peak.q_g.q_C_kg), "7.550911e-03");
}

TEST(PaperReproduction, WorkedTablePaperColumn) {
  const auto ev = evaluate_worked_point(qbal::LawSet::paper, qbal::SunWindow::at(0.0));
  EXPECT_EQ(printed(*ev.lorentz_hdot_rad_s_per_C_kg), "-2.152818e-05");
  EXPECT_EQ(printed(*ev.lorentz_gdot_rad_s_per_C_kg), "6.168832e-05");
  EXPECT_EQ(printed(*ev.srp_hdot_rad_s), "1.763484e-10");
  EXPECT_EQ(printed(*ev.srp_gdot_rad_s), "-7.111332e-09");
  EXPECT_EQ(printed(*ev.at_lo.q_h.q_C_kg), "8.191512e-06");
  EXPECT_EQ(printed(*ev.at_lo.q_g.q_C_kg), "1.152784e-04");
}

// The main discrepancy: the paper averages over true anomaly, the physics over time. Measured with
// the referee averaged both ways, so that the printing errors do not enter.
TEST(PaperReproduction, TrueAnomalyVersusTimeAverage) {
  const auto report = [](const char* name, const Orbit& o, const Environment& env) {
    const AveragedRates f = qbal::quadrature_rates(o, env, true_anomaly);
    const AveragedRates t = qbal::quadrature_rates(o, env, {qbal::AnomalyAverage::mean});
    const auto q_f = qbal::balancing_charges(f, o, env, 0.0);
    const auto q_t = qbal::balancing_charges(t, o, env, 0.0);
    const double srp_h = f.srp_hdot.at(0.0) / t.srp_hdot.at(0.0);
    const double q_h = *q_f.q_h.q_C_kg / *q_t.q_h.q_C_kg;
    std::printf("f-average / time average (%s, th = 0): Lorentz h %.6f, Lorentz g %.6f, SRP h %.6f, SRP g %.6f, "
                "q_h %.6f, q_g %.6f\n", name, f.lorentz_hdot_per_q / t.lorentz_hdot_per_q,
                f.lorentz_gdot_per_q / t.lorentz_gdot_per_q, srp_h, f.srp_gdot.at(0.0) / t.srp_gdot.at(0.0), q_h,
                *q_f.q_g.q_C_kg / *q_t.q_g.q_C_kg);
    // The SRP node rates differ by <r sin u>_f / <r sin u>_M = ((1 - eta) / e) eta / (3e/2) exactly.
    const double eta = std::sqrt(1.0 - o.e * o.e);
    EXPECT_NEAR(srp_h, (1.0 - eta) * eta / (1.5 * o.e * o.e), 1e-12);
    return q_h;
  };
  // At the worked point this is the ratio of the table's two q_h (8.191512e-06 / 2.480084e-05),
  // since at th = 0 the paper's node laws are exactly the f-averages.
  EXPECT_NEAR(report("worked point", worked_point, paper_env()), 8.191512e-06 / 2.480084e-05, 1e-6);
  EXPECT_NEAR(report("LEO e 0.1 h 90 g 45", qbal::orbit_from_km_deg(7100.0, 0.1, 45.0, 90.0, 45.0), paper_env()),
              0.3224, 1e-4);
  EXPECT_NEAR(report("GSO e 0.3 h 90 g 45", qbal::orbit_from_km_deg(42160.0, 0.3, 45.0, 90.0, 45.0), paper_env(4.2e-5)),
              0.1936, 1e-4);
}

// ---------------------------------------------------------------------------------------------
// The paper's stated ranges: max over g of |q_h| at th = 0, i = 45 deg, h = 90 deg.

double max_over_g_of_q_h(double a_km, double e, double srp_accel_m_s2, qbal::LawSet law_set = qbal::LawSet::paper) {
  const Environment env = paper_env(srp_accel_m_s2);
  const auto q_h = [&](double g_rad) {
    Orbit o = qbal::orbit_from_km_deg(a_km, e, 45.0, 90.0, 0.0);
    o.g_rad = g_rad;
    return std::abs(*qbal::balancing_charges(qbal::averaged_rates(law_set, o, env), o, env, 0.0).q_h.q_C_kg);
  };
  constexpr int scan = 3600;
  const double step = qbal::units::two_pi / scan;
  int best = 0;
  for (int k = 1; k < scan; ++k)
    if (q_h(k * step) > q_h(best * step)) best = k;
  const auto refined = boost::math::tools::brent_find_minima([&](double g) { return -q_h(g); }, (best - 1) * step,
                                                             (best + 1) * step, 40);
  return -refined.second;
}

TEST(PaperReproduction, StatedRangeLeo) {
  const double q = max_over_g_of_q_h(7100.0, 0.1, 9.2e-5);
  EXPECT_EQ(fmt::format("{:.3e}", q), "2.749e-05");
  // Inside the paper's "peaks from 1.5e-5 to 4e-5 C/kg at LEO".
  EXPECT_GT(q, 1.5e-5);
  EXPECT_LT(q, 4e-5);
}

TEST(PaperReproduction, StatedRangeGso) {
  const double q = max_over_g_of_q_h(42160.0, 0.3, 4.2e-5);
  EXPECT_EQ(fmt::format("{:.3e}", q), "2.607e-02");
  EXPECT_GT(q, 5e-3);  // "from 5e-3 to 30e-3 C/kg at GSO"
  EXPECT_LT(q, 30e-3);
}

// The same maxima under the time average (the secular laws, proven against the referee in
// test_secular_vs_quadrature.cpp): 3.1x and 5.9x the paper's, outside its stated ranges.
TEST(PaperReproduction, StatedRangesUnderTheTimeAverage) {
  const double leo = max_over_g_of_q_h(7100.0, 0.1, 9.2e-5, qbal::LawSet::secular);
  const double gso = max_over_g_of_q_h(42160.0, 0.3, 4.2e-5, qbal::LawSet::secular);
  std::printf("max over g of |q_h|, time average: LEO %.4e C/kg, GSO %.4e C/kg\n", leo, gso);
  EXPECT_EQ(fmt::format("{:.3e}", leo), "8.572e-05");
  EXPECT_EQ(fmt::format("{:.3e}", gso), "1.526e-01");
}

// R_c read in km/s^2 (the unit of every other constant the paper lists) puts both peaks 1000x
// outside the stated ranges: R_c is in m/s^2.
TEST(PaperReproduction, Erratum5_UnitOfRc) {
  EXPECT_GT(max_over_g_of_q_h(7100.0, 0.1, 9.2e-5 * 1e3), 4e-5 * 100);
  EXPECT_GT(max_over_g_of_q_h(42160.0, 0.3, 4.2e-5 * 1e3), 30e-3 * 100);
}

}  // namespace

// Charge profiles (charge_profile.hpp) at the worked point, their statuses and their names.
// The reference figures come from an independent solver and from a linear program on 4096
// samples (tests/verification/test_charge_profile_lp.cpp repeats the LP here).
#include "qbal/charge_profile.hpp"

#include <gtest/gtest.h>

#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <cmath>
#include <fmt/format.h>
#include <iostream>
#include <random>
#include <utility>
#include <vector>

#include "qbal/balance.hpp"
#include "qbal/errors.hpp"
#include "qbal/law_set.hpp"
#include "qbal/lorentz_gauss_rates.hpp"
#include "support/random_orbits.hpp"
#include "support/worked_point.hpp"

namespace {

using qbal::ChargeFamily;
using qbal::Element;
using qbal::HeldSet;
using qbal::ProfileStatus;
using qbal::units::deg_to_rad;
using qbal::units::rad_to_deg;

using qbal::testing::paper_env;
using qbal::testing::worked_orbit;

qbal::ChargeProfile at_worked_point(const HeldSet& held, ChargeFamily family = ChargeFamily::switched) {
  return qbal::solve_charge_profile(worked_orbit, paper_env(), held, family, 0.0);
}

void expect_relative(double actual, double expected, double tolerance, const std::string& what) {
  EXPECT_NEAR(actual, expected, tolerance * std::abs(expected)) << what;
}

TEST(ChargeProfile, WorkedPointLeastPeaks) {
  std::cout.precision(7);
  const struct {
    HeldSet held;
    double peak_C_kg;
  } cases[] = {{{Element::h}, 2.480077e-5},
               {{Element::g}, 1.198696e-4},
               {{Element::h, Element::g}, 1.221544e-4},
               {{Element::a, Element::h, Element::g}, 1.333806e-4}};
  for (const auto& c : cases) {
    const qbal::ChargeProfile p = at_worked_point(c.held);
    ASSERT_EQ(p.status, ProfileStatus::ok) << c.held.to_string() << ": " << p.reason;
    std::cout << "hold " << c.held.to_string() << ": least peak " << p.peak_C_kg << " C/kg, residual "
              << p.certificate.equation_residual << ", gap " << p.certificate.duality_gap << ", "
              << p.certificate.newton_iterations << " Newton steps, " << p.certificate.samples_per_orbit
              << " samples\n";
    expect_relative(p.peak_C_kg, c.peak_C_kg, 1e-6, c.held.to_string());
    EXPECT_LE(p.certificate.equation_residual, 1e-10);
    EXPECT_LE(p.certificate.duality_gap, 1e-9);
  }
}

TEST(ChargeProfile, WorkedPointHoldNodeAndPerigee) {
  std::cout.precision(7);
  const qbal::ChargeProfile p = at_worked_point({Element::h, Element::g});
  ASSERT_EQ(p.status, ProfileStatus::ok);
  ASSERT_EQ(p.switch_mean_anomalies_rad.size(), 2u);
  std::cout << "switches at M = " << rad_to_deg(p.switch_mean_anomalies_rad[0]) << ", "
            << rad_to_deg(p.switch_mean_anomalies_rad[1]) << " deg; fraction at +t " << p.fraction_positive
            << "; residual da/dt " << p.residual_rates.a_m_s << " m/s, de/dt " << p.residual_rates.e_per_s
            << " 1/s, di/dt " << p.residual_rates.i_rad_s << " rad/s\n";
  // The switch anomalies and residuals carry the resolution of a 4096-sample LP history
  // (0.088 deg per sample): this solver's switches are 0.014 and 0.005 deg from them and its
  // da/dt 2.2e-4 relative. Its own figures are checked below by quadrature independent of it.
  EXPECT_NEAR(rad_to_deg(p.switch_mean_anomalies_rad[0]), 89.79, 0.02);
  EXPECT_NEAR(rad_to_deg(p.switch_mean_anomalies_rad[1]), 244.17, 0.02);
  expect_relative(p.residual_rates.a_m_s, -2.5847e-4, 3e-4, "da/dt");
  expect_relative(p.residual_rates.e_per_s, 1.660e-8, 5e-4, "de/dt");
  expect_relative(p.residual_rates.i_rad_s, 5.33e-10, 2e-3, "di/dt");
  // <q Gamma_x> by adaptive Gauss-Kronrod in mean anomaly over each arc of the history, with
  // Gamma_x from the Kepler-solved rates: no series, no eccentric anomaly.
  const qbal::Environment env = paper_env();
  const std::vector<double> edges = {0.0, p.switch_mean_anomalies_rad[0], p.switch_mean_anomalies_rad[1],
                                     qbal::units::two_pi};
  for (const Element x : qbal::all_elements) {
    double average = 0.0;
    for (std::size_t k = 0; k + 1 < edges.size(); ++k) {
      const double q = p.charge_C_kg(0.5 * (edges[k] + edges[k + 1]));
      average += q * boost::math::quadrature::gauss_kronrod<double, 31>::integrate(
                         [&](double m) { return qbal::lorentz_gauss_rates(worked_orbit, env, m)[x]; }, edges[k],
                         edges[k + 1], 15, 1e-14) /
                 qbal::units::two_pi;
    }
    EXPECT_NEAR(average, p.lorentz_rates[x], 1e-10 * std::abs(p.srp_rates[x]) + 1e-12 * std::abs(p.lorentz_rates[x]))
        << HeldSet{x}.to_string();
  }
  // The held elements do not move; the history is what the fraction says it is.
  EXPECT_LE(std::abs(p.residual_rates.h_rad_s), 1e-9 * std::abs(p.srp_rates.h_rad_s));
  EXPECT_LE(std::abs(p.residual_rates.g_rad_s), 1e-9 * std::abs(p.srp_rates.g_rad_s));
  const double m0 = p.switch_mean_anomalies_rad[0];
  const double m1 = p.switch_mean_anomalies_rad[1];
  const double inside = (m1 - m0) / qbal::units::two_pi;
  EXPECT_NEAR(p.fraction_positive, p.charge_C_kg(0.5 * (m0 + m1)) > 0.0 ? inside : 1.0 - inside, 1e-12);
  EXPECT_EQ(std::abs(p.charge_C_kg(0.0)), p.peak_C_kg);
  EXPECT_EQ(p.charge_C_kg(0.5 * (m0 + m1)), -p.charge_C_kg(0.5 * m0));
}

TEST(ChargeProfile, WorkedPointFullYear) {
  std::cout.precision(7);
  const qbal::ChargeProfile p = qbal::peak_charge_profile(worked_orbit, paper_env(), {Element::h, Element::g},
                                                          ChargeFamily::switched, qbal::SunWindow::full_year());
  ASSERT_EQ(p.status, ProfileStatus::ok);
  std::cout << "full year, hold h,g: least peak " << p.peak_C_kg << " C/kg at th = "
            << rad_to_deg(p.sun_longitude_rad) << " deg\n";
  expect_relative(p.peak_C_kg, 1.970907e-3, 1e-6, "full year h,g");
  // The profile returned is the one at the reported sun longitude.
  const qbal::ChargeProfile there = qbal::solve_charge_profile(worked_orbit, paper_env(), {Element::h, Element::g},
                                                               ChargeFamily::switched, p.sun_longitude_rad);
  EXPECT_NEAR(there.peak_C_kg, p.peak_C_kg, 1e-12 * p.peak_C_kg);
}

// The window peak against brute force: t*(th) solved on a fine grid of the window. Two held
// elements take the direct search over the dual direction, three the search over th.
TEST(ChargeProfile, WindowPeakAgainstSampling) {
  const qbal::Environment env = paper_env();
  const struct {
    HeldSet held;
    qbal::SunWindow window;
  } cases[] = {{{Element::h, Element::g}, {deg_to_rad(10.0), deg_to_rad(50.0)}},
               {{Element::h, Element::g}, {deg_to_rad(80.0), deg_to_rad(300.0)}},
               {{Element::a, Element::h, Element::g}, qbal::SunWindow::full_year()},
               {{Element::e, Element::g}, {deg_to_rad(200.0), deg_to_rad(230.0)}},
               // The same window two years on and three years back: sun longitudes are not reduced
               // to one turn, and the peak inside must still be found (an end was reported instead).
               {{Element::h, Element::g}, {1.0 + 4.0 * qbal::units::pi, 2.2 + 4.0 * qbal::units::pi}},
               {{Element::h, Element::g}, {1.0 - 6.0 * qbal::units::pi, 2.2 - 6.0 * qbal::units::pi}}};
  for (const auto& c : cases) {
    const qbal::ChargeProfile peak =
        qbal::peak_charge_profile(worked_orbit, env, c.held, ChargeFamily::switched, c.window);
    ASSERT_EQ(peak.status, ProfileStatus::ok);
    EXPECT_GE(peak.sun_longitude_rad, c.window.lo_rad);
    EXPECT_LE(peak.sun_longitude_rad, c.window.hi_rad);
    double sampled = 0.0;
    constexpr int samples = 360;
    for (int k = 0; k <= samples; ++k) {
      const double th = c.window.lo_rad + (c.window.hi_rad - c.window.lo_rad) * k / samples;
      sampled = std::max(sampled,
                         qbal::solve_charge_profile(worked_orbit, env, c.held, ChargeFamily::switched, th).peak_C_kg);
    }
    std::cout << "hold " << c.held.to_string() << ": window peak " << peak.peak_C_kg << " at th = "
              << rad_to_deg(peak.sun_longitude_rad) << " deg, largest of " << samples + 1 << " samples " << sampled
              << "\n";
    // Never below a sample; above the best sample only by what the grid of samples misses.
    EXPECT_GE(peak.peak_C_kg, sampled * (1.0 - 1e-12)) << c.held.to_string();
    EXPECT_LE(peak.peak_C_kg, sampled * (1.0 + 1e-4)) << c.held.to_string();
  }
}

// Where a window's two ends nearly tie, as they do at a window's minimax optimum: the direct
// search's function of the dual direction has a kink between two local maxima that share one
// bracket, and it had returned the lower end's t*, 1.5e-5 below the higher end's. The orbit is
// the optimum of a random box of the optimizer's brute-force test (seeded random problem 2),
// moved 5e-4 deg in g, with the Earth's polarity.
TEST(ChargeProfile, WindowPeakWhereItsEndsTie) {
  qbal::Environment env;
  env.srp_accel_m_s2 = 2.440978972994653e-05;
  const qbal::Orbit orbit{8900320.8123686332, 0.071769685970475616, 2.220226196501033, 3.7188939158929695,
                          6.0360677861278456};
  const qbal::SunWindow window{1.5664426002964704, 3.0664426002964706};
  const HeldSet held{Element::h, Element::g};
  const qbal::ChargeProfile peak = qbal::peak_charge_profile(orbit, env, held, ChargeFamily::switched, window);
  ASSERT_EQ(peak.status, ProfileStatus::ok);
  const double at_lo = qbal::solve_charge_profile(orbit, env, held, ChargeFamily::switched, window.lo_rad).peak_C_kg;
  const double at_hi = qbal::solve_charge_profile(orbit, env, held, ChargeFamily::switched, window.hi_rad).peak_C_kg;
  std::cout << "ends tie: t*(lo) " << at_lo << ", t*(hi) " << at_hi << ", window peak " << peak.peak_C_kg << "\n";
  ASSERT_LT(std::abs(at_hi - at_lo), 1e-4 * at_hi) << "the ends no longer nearly tie: the case tests nothing";
  EXPECT_GE(peak.peak_C_kg, std::max(at_lo, at_hi) * (1.0 - 1e-12));
}

// The peak over a window shorter than half a year is t* at one of its ends or at a crest inside
// it (a local maximum of t*(th) over all th, found once per orbit). Against a dense sampling of
// t*(th), seeded random orbits and windows: never below a sample, above the best only by what
// the samples' spacing misses (t* is smooth between its crests, so that is of its square).
TEST(ChargeProfile, ShortWindowPeaksAgainstDenseSampling) {
  const qbal::Environment env;
  const HeldSet held{Element::h, Element::g};
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> start(-qbal::units::two_pi, qbal::units::two_pi), length(0.02, 3.1);
  int crest_inside = 0;
  for (const qbal::Orbit& o : qbal::test_support::random_orbits(12, std::uint64_t{5})) {
    for (int w = 0; w < 3; ++w) {
      const double lo = start(rng);
      const qbal::SunWindow window{lo, lo + length(rng)};
      const qbal::ChargeProfile peak = qbal::peak_charge_profile(o, env, held, ChargeFamily::switched, window);
      ASSERT_EQ(peak.status, ProfileStatus::ok);
      ASSERT_GE(peak.sun_longitude_rad, window.lo_rad);
      ASSERT_LE(peak.sun_longitude_rad, window.hi_rad);
      if (peak.sun_longitude_rad != window.lo_rad && peak.sun_longitude_rad != window.hi_rad) ++crest_inside;
      constexpr int samples = 200;
      double sampled = 0.0;
      for (int k = 0; k <= samples; ++k) {
        const double th = window.lo_rad + (window.hi_rad - window.lo_rad) * k / samples;
        sampled = std::max(sampled, qbal::solve_charge_profile(o, env, held, ChargeFamily::switched, th).peak_C_kg);
      }
      EXPECT_GE(peak.peak_C_kg, sampled * (1.0 - 1e-12)) << "window " << window.lo_rad << ".." << window.hi_rad;
      EXPECT_LE(peak.peak_C_kg, sampled * (1.0 + 1e-3)) << "window " << window.lo_rad << ".." << window.hi_rad;
    }
  }
  // Both kinds of peak were tried: at an end and at a crest inside.
  EXPECT_GT(crest_inside, 0);
  EXPECT_LT(crest_inside, 36);
}

// A crest the dual search misses: t*(th) of this orbit has crests at th = 129 deg (the year's
// peak) and 174 deg with a kink between them (at 157 deg, where v . Gamma's sign pattern
// changes), and on the dual half circle both fall in one of the 16 cells, whose sign change of
// the ratio's derivative holds three roots; Newton's method found the 129 deg one. The window
// [152.5, 188.7] deg peaks at the 174 deg crest, 2.3% above its higher end. Found by a check of
// 2400 random windows against 61 solves each; the window search sees that t* rises into the
// window from the end it would report, and searches inside.
TEST(ChargeProfile, WindowPeakAtACrestTheDualSearchMisses) {
  const qbal::Environment env;
  const HeldSet held{Element::h, Element::g};
  const qbal::Orbit orbit{26136194.074812923, 0.51446368611687243, 2.7384925392579196, 6.040131627532805,
                          3.9126782802388127};
  const qbal::SunWindow window{2.6616338295270756, 3.2933109986304161};
  const qbal::ChargeProfile peak = qbal::peak_charge_profile(orbit, env, held, ChargeFamily::switched, window);
  ASSERT_EQ(peak.status, ProfileStatus::ok);
  const double at_hi = qbal::solve_charge_profile(orbit, env, held, ChargeFamily::switched, window.hi_rad).peak_C_kg;
  const double at_crest =
      qbal::solve_charge_profile(orbit, env, held, ChargeFamily::switched, deg_to_rad(174.3)).peak_C_kg;
  ASSERT_GT(at_crest, 1.02 * at_hi) << "the crest inside no longer stands above the ends: the case tests nothing";
  EXPECT_GE(peak.peak_C_kg, at_crest * (1.0 - 1e-12));
  EXPECT_NEAR(rad_to_deg(peak.sun_longitude_rad), 174.3, 0.5);
}

TEST(ChargeProfile, AllFiveAreUnholdable) {
  const qbal::ChargeProfile p =
      at_worked_point({Element::a, Element::e, Element::i, Element::h, Element::g});
  EXPECT_EQ(p.status, ProfileStatus::energy_momentum);
  EXPECT_NE(p.reason.find("E - omega_E L_z"), std::string::npos) << p.reason;
  std::cout << "hold a,e,i,h,g: " << qbal::to_string(p.status) << ": " << p.reason << "\n";
  EXPECT_EQ(at_worked_point({Element::a, Element::e, Element::i}).status, ProfileStatus::energy_momentum);
  // Any two of a, e, i can be held.
  EXPECT_EQ(at_worked_point({Element::a, Element::e, Element::h, Element::g}).status, ProfileStatus::ok);
  EXPECT_EQ(at_worked_point({Element::e, Element::i}).status, ProfileStatus::ok);
}

// The constant family is today's balance: q_h and q_g of balance.hpp, signs included.
TEST(ChargeProfile, ConstantIsTheBalance) {
  std::cout.precision(7);
  for (const auto dipole : {qbal::DipolePolarity::paper, qbal::DipolePolarity::earth}) {
    qbal::Environment env;
    env.dipole = dipole;
    const double theta = 0.4;
    const auto rates = qbal::secular_rates(worked_orbit, env);
    const qbal::BalancingCharges balance = qbal::balancing_charges(rates, worked_orbit, env, theta);
    const auto h = qbal::solve_charge_profile(worked_orbit, env, {Element::h}, ChargeFamily::constant, theta);
    const auto g = qbal::solve_charge_profile(worked_orbit, env, {Element::g}, ChargeFamily::constant, theta);
    ASSERT_EQ(h.status, ProfileStatus::ok);
    ASSERT_EQ(g.status, ProfileStatus::ok);
    expect_relative(h.charge_C_kg(1.0), *balance.q_h.q_C_kg, 1e-10, "q_h");
    expect_relative(g.charge_C_kg(1.0), *balance.q_g.q_C_kg, 1e-10, "q_g");
    EXPECT_TRUE(h.switch_mean_anomalies_rad.empty());
    EXPECT_LE(std::abs(h.residual_rates.h_rad_s), 1e-12 * std::abs(h.srp_rates.h_rad_s));
  }
  // The constant q_g at the worked point holds g and drives h at 18x SRP's own rate, reversed:
  // <hdot_SRP> + q_g <Gamma_h> = 5.293764e-10 + 4.707687e-4 * (-2.134510e-5) rad/s.
  const qbal::ChargeProfile g = at_worked_point({Element::g}, ChargeFamily::constant);
  std::cout << "constant q_g " << g.charge_C_kg(0.0) << " C/kg: h drifts " << g.residual_rates.h_rad_s
            << " rad/s (SRP alone " << g.srp_rates.h_rad_s << ")\n";
  expect_relative(g.peak_C_kg, 4.707687e-4, 1e-6, "q_g");
  expect_relative(g.residual_rates.h_rad_s, 5.293764e-10 + 4.707687e-4 * -2.134510e-5, 1e-5, "h under q_g");
}

TEST(ChargeProfile, SingularPlacesAreStatuses) {
  const qbal::Orbit circular{7100e3, 0.0, deg_to_rad(45.0), 0.7, 1.1};
  const qbal::Orbit equatorial{7100e3, 0.05, 0.0, 0.7, 1.1};
  EXPECT_EQ(qbal::solve_charge_profile(circular, paper_env(), {Element::h}, ChargeFamily::switched, 0.0).status,
            ProfileStatus::circular_orbit);
  const auto p = qbal::solve_charge_profile(equatorial, paper_env(), {Element::g}, ChargeFamily::constant, 0.0);
  EXPECT_EQ(p.status, ProfileStatus::equatorial_orbit);
  EXPECT_FALSE(p.reason.empty());
  EXPECT_THROW(p.charge_C_kg(0.0), qbal::InternalError);
}

TEST(ChargeProfile, Refusals) {
  EXPECT_THROW(at_worked_point({Element::h, Element::g}, ChargeFamily::constant), qbal::InputError);
  EXPECT_THROW(at_worked_point(HeldSet{}), qbal::InputError);
  EXPECT_THROW(qbal::solve_charge_profile(worked_orbit, paper_env(), {Element::h}, ChargeFamily::switched, NAN),
               qbal::InputError);
}

// a's Lorentz rate is proportional to omega_E: where the Earth barely turns it is rounding noise.
// The series then converges (it stopped with "more than 4096 samples" before), the other elements
// are held as ever, and a held a is unholdable instead of solved against noise.
TEST(ChargeProfile, WhereTheEarthBarelyTurnsARateOfNoiseIsNotHeld) {
  qbal::Environment still = paper_env();
  still.earth_rotation_rad_s = 1e-300;
  const auto hg = qbal::solve_charge_profile(worked_orbit, still, {Element::h, Element::g}, ChargeFamily::switched, 0.0);
  EXPECT_EQ(hg.status, ProfileStatus::ok) << hg.reason;
  EXPECT_EQ(hg.lorentz_rates[Element::a], 0.0) << "a's Lorentz rate is noise, dropped";
  EXPECT_EQ(qbal::solve_charge_profile(worked_orbit, still, {Element::a, Element::h}, ChargeFamily::switched, 0.0).status,
            ProfileStatus::dependent_rates);
  EXPECT_EQ(qbal::solve_charge_profile(worked_orbit, still, {Element::a}, ChargeFamily::constant, 0.0).status,
            ProfileStatus::no_authority);
}

// One rule for every front, each in its own words; the solver refuses by it too.
TEST(ChargeProfile, ChargeFamilyRefusal) {
  const qbal::ChargeFamilyWords cli{"with --charge constant", "--charge switched"};
  EXPECT_EQ(qbal::charge_family_refusal({Element::h, Element::g}, ChargeFamily::switched, cli), std::nullopt);
  EXPECT_EQ(qbal::charge_family_refusal({Element::g}, ChargeFamily::constant, cli), std::nullopt);
  EXPECT_EQ(qbal::charge_family_refusal({Element::h, Element::g}, ChargeFamily::constant, cli),
            "exactly one element with --charge constant (a constant charge holds one element; --charge switched "
            "holds several)");
  EXPECT_EQ(qbal::charge_family_refusal(HeldSet{}, ChargeFamily::switched, cli),
            "a non-empty set of the elements a, e, i, h, g");
  try {
    at_worked_point({Element::h, Element::g}, ChargeFamily::constant);
    ADD_FAILURE() << "a constant charge was asked to hold h and g";
  } catch (const qbal::InputError& e) {
    EXPECT_EQ(e.field(), "hold");
    EXPECT_EQ(e.value(), "h,g");
    EXPECT_EQ(e.allowed(), "exactly one element with charge = \"constant\" (a constant charge holds one element; "
                           "charge = \"switched\" holds several)");
  }
}

TEST(ChargeProfile, Names) {
  EXPECT_EQ(qbal::parse_held_set("h,g"), (HeldSet{Element::h, Element::g}));
  EXPECT_EQ(qbal::parse_held_set("g,a"), (HeldSet{Element::a, Element::g}));
  EXPECT_EQ(qbal::parse_held_set("g,a").to_string(), "a,g");
  EXPECT_EQ(qbal::parse_held_set("g+a", '+', "objective", "allowed").to_string('+'), "a+g");
  // An item is a symbol alone: spaces and other separators are not read past.
  const std::vector<std::pair<const char*, const char*>> bad{
      {"", "no element"},         {"h,", "\"\" is not one element"},   {"h,h", "\"h\" appears twice"},
      {"x", "\"x\" is not one element"}, {"h;g", "\"h;g\" is not one element"}, {"g, a", "\" a\" is not one element"},
      {"h+g", "\"h+g\" is not one element"}};
  for (const auto& [text, why] : bad) {
    try {
      qbal::parse_held_set(text, "--hold");
      ADD_FAILURE() << text << " was accepted";
    } catch (const qbal::InputError& e) {
      EXPECT_EQ(e.field(), "--hold");
      EXPECT_EQ(e.value(), text);
      EXPECT_EQ(e.allowed(), fmt::format("distinct elements among a, e, i, h, g joined by ',' (e.g. h,g); {}", why));
    }
  }
  EXPECT_EQ(qbal::parse_charge_family("switched"), ChargeFamily::switched);
  EXPECT_EQ(qbal::to_string(ChargeFamily::constant), "constant");
  EXPECT_THROW(qbal::parse_charge_family("Switched"), qbal::InputError);
}

}  // namespace

namespace {

// The envelope-theorem gradient against central differences of the least peak itself, each side
// re-solved (the dual direction free to move). The last two orbits are near circular, from the
// optimizer's path on problems/leo_hold_node_perigee.toml: where it had stopped, and the optimum.
// At both v*.Gamma nearly touches zero near apogee (switches 0.07 deg apart), and a step of 1e-6
// in e opens the pair on one side and closes it on the other. A gradient that differenced phi
// itself gave dt*/de = -1.5e-2 at the first, for the true +4.4e-4 C/kg per unit e.
TEST(ChargeProfile, GradientMatchesFiniteDifferences) {
  struct Case {
    qbal::Orbit orbit;
    qbal::Environment env;
    double sun_longitude_rad;
  };
  const qbal::Environment earth_dipole{};
  const Case cases[] = {
      {worked_orbit, paper_env(), 0.3},
      {qbal::orbit_from_km_deg(26560.0, 0.6, 63.4, 40.0, 250.0), paper_env(), 0.3},
      {qbal::orbit_from_km_deg(6878.0, 0.001, 45.0, 181.39, 89.18), earth_dipole, qbal::units::deg_to_rad(90.44)},
      {qbal::orbit_from_km_deg(6878.0, 0.001, 45.0, 180.0, 270.0), earth_dipole, qbal::units::deg_to_rad(90.0)},
  };
  for (const Case& c : cases) {
    const qbal::Orbit& o = c.orbit;
    for (const HeldSet& held : {HeldSet{Element::h, Element::g}, HeldSet{Element::a, Element::h, Element::g}}) {
      const auto gradient = qbal::least_peak_gradient(o, c.env, held, c.sun_longitude_rad);
      ASSERT_TRUE(gradient.has_value());
      const auto peak = [&](const qbal::Orbit& p) {
        return qbal::solve_charge_profile(p, c.env, held, ChargeFamily::switched, c.sun_longitude_rad).peak_C_kg;
      };
      for (const Element x : qbal::all_elements) {
        const double step = x == Element::a ? 2e-6 * o.a_m : 2e-6;
        qbal::Orbit plus = o, minus = o;
        const auto shift = [&](qbal::Orbit& p, double by) {
          if (x == Element::a) p.a_m += by;
          if (x == Element::e) p.e += by;
          if (x == Element::i) p.i_rad += by;
          if (x == Element::h) p.h_rad += by;
          if (x == Element::g) p.g_rad += by;
        };
        shift(plus, step);
        shift(minus, -step);
        const double difference = (peak(plus) - peak(minus)) / (2.0 * step);
        const double scale = peak(o) / (x == Element::a ? o.a_m : 1.0);
        EXPECT_NEAR((*gradient)[qbal::index(x)], difference, 1e-6 * scale + 1e-6 * std::abs(difference))
            << held.to_string() << " d/d" << HeldSet{x}.to_string() << " at e = " << o.e;
      }
    }
  }
}

// The optimizer's gradients come with the window peaks (peak_charge_profiles_with_gradients),
// each from the dual its window search found: they are least_peak_gradient's at the peak's sun
// longitude, a fresh solve's, to round-off of the dual.
TEST(ChargeProfile, PeaksWithGradientsAreTheGradientsAtThePeaks) {
  const qbal::Environment env;
  const HeldSet held{Element::h, Element::g};
  const qbal::Orbit orbit = qbal::orbit_from_km_deg(7000.0, 0.05, 60.0, 30.0, 120.0);
  const std::vector<qbal::SunWindow> parts{{0.3, 1.1}, {1.1, 1.9}, {1.9, 2.7}, {2.7, 0.3 + qbal::units::pi}};
  const auto peaks = qbal::peak_charge_profiles_with_gradients(orbit, env, held, parts);
  ASSERT_EQ(peaks.size(), parts.size());
  for (std::size_t j = 0; j < parts.size(); ++j) {
    const qbal::ChargeProfile alone = qbal::peak_charge_profile(orbit, env, held, ChargeFamily::switched, parts[j]);
    ASSERT_EQ(peaks[j].profile.status, ProfileStatus::ok);
    // The same peak to round-off: the part alone starts its ends' solves elsewhere.
    EXPECT_NEAR(peaks[j].profile.peak_C_kg, alone.peak_C_kg, 1e-12 * alone.peak_C_kg) << "part " << j;
    ASSERT_TRUE(peaks[j].gradient.has_value());
    const auto fresh = qbal::least_peak_gradient(orbit, env, held, peaks[j].profile.sun_longitude_rad);
    ASSERT_TRUE(fresh.has_value());
    for (const Element x : qbal::all_elements) {
      const double scale = peaks[j].profile.peak_C_kg / (x == Element::a ? orbit.a_m : 1.0);
      EXPECT_NEAR((*peaks[j].gradient)[qbal::index(x)], (*fresh)[qbal::index(x)], 1e-8 * scale)
          << "part " << j << ", d/d" << HeldSet{x}.to_string();
    }
  }
}

}  // namespace

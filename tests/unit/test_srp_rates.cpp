// The one SRP-rate function of all five elements (srp_rates.hpp). Without a shadow: against an
// independent average of the Gauss equations driven by the SRP force vector (quadrature_laws.hpp),
// which knows none of the closed forms; h and g are the srp_laws.hpp law itself.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "qbal/eclipse.hpp"
#include "qbal/forces.hpp"
#include "qbal/gauss_equations.hpp"
#include "qbal/gauss_legendre.hpp"
#include "qbal/law_set.hpp"
#include "qbal/lorentz_laws.hpp"
#include "qbal/quadrature_laws.hpp"
#include "qbal/srp_rates.hpp"
#include "qbal/units.hpp"
#include "support/random_orbits.hpp"
#include "support/srp_term_scales.hpp"

namespace {

using qbal::Environment;
using qbal::Orbit;
using qbal::ShadowModel;

TEST(SrpElementRates, SunlitRatesOfAllFiveElementsMatchTheQuadratureOfTheForce) {
  const Environment env;
  std::mt19937_64 rng(0x51de);
  std::uniform_real_distribution<double> sun(0.0, qbal::units::two_pi);
  double worst = 0.0;
  for (const Orbit& o : qbal::test_support::random_orbits(500, 0x9a55)) {
    const double th = sun(rng);
    const auto closed = qbal::secular_srp_element_rates(o, env, th, ShadowModel::none);
    const auto numeric = qbal::quadrature_srp_element_rates(o, env, th, ShadowModel::none);
    EXPECT_EQ(closed.shadow_fraction, 0.0);
    worst = std::max(worst, qbal::test_support::worst_scaled_difference(closed.rates, numeric.rates,
                                                                        qbal::test_support::srp_term_scales(o, env)));
  }
  std::printf("worst sunlit difference, relative to the term scale: %.3e\n", worst);
  EXPECT_LT(worst, 1e-12);
}

// h and g are srp_laws.hpp's SunLinear evaluated at th: the same numbers as the secular law set.
TEST(SrpElementRates, NodeAndPerigeeAreTheSecularLawSet) {
  Environment env;
  env.dipole = qbal::DipolePolarity::paper;
  const Orbit o = qbal::orbit_from_km_deg(7100.0, 0.05, 45.0, qbal::units::rad_to_deg(0.7), qbal::units::rad_to_deg(1.1));
  const auto rates = qbal::secular_srp_element_rates(o, env, 0.0, ShadowModel::none).rates;
  const auto law = qbal::secular_rates(o, env);
  EXPECT_EQ(rates.h_rad_s, law.srp_hdot.at(0.0));
  EXPECT_EQ(rates.g_rad_s, law.srp_gdot.at(0.0));
  EXPECT_NEAR(rates.h_rad_s, 5.293764e-10, 1e-16);
  EXPECT_NEAR(rates.g_rad_s, -2.209601e-08, 1e-14);
  EXPECT_EQ(rates.a_m_s, 0.0);  // a constant force does no work over a closed orbit
}

}  // namespace

namespace {

// The worked point with a cylindrical shadow (docs/shadow.md), m = +z: the figures to the digits
// quoted, and the balancing charges through the secular Lorentz law.
TEST(SrpElementRates, WorkedPointWithCylindricalShadow) {
  Environment env;
  env.dipole = qbal::DipolePolarity::paper;
  const Orbit o = qbal::orbit_from_km_deg(7100.0, 0.05, 45.0, qbal::units::rad_to_deg(0.7), qbal::units::rad_to_deg(1.1));
  const auto r = qbal::secular_srp_element_rates(o, env, 0.0, ShadowModel::cylindrical);
  const auto lorentz = qbal::secular_lorentz_rates_per_charge(o, env);
  const double q_h = -r.rates.h_rad_s / lorentz.hdot, q_g = -r.rates.g_rad_s / lorentz.gdot;
  std::printf("worked point, cylindrical: shadow %.6f, adot %.6e m/s, edot %.6e 1/s, idot %.6e, hdot %.6e, gdot %.6e "
              "rad/s; q_h %.6e, q_g %.6e C/kg\n",
              r.shadow_fraction, r.rates.a_m_s, r.rates.e_per_s, r.rates.i_rad_s, r.rates.h_rad_s, r.rates.g_rad_s, q_h,
              q_g);
  EXPECT_NEAR(r.shadow_fraction, 0.3386, 5e-5);
  const auto near = [](double x, double quoted) { EXPECT_NEAR(x / quoted, 1.0, 5e-7) << x << " vs " << quoted; };
  near(r.rates.h_rad_s, 1.738620e-9);
  near(r.rates.g_rad_s, -1.731530e-8);
  near(r.rates.a_m_s, -5.686371e-3);
  near(q_h, 8.145288e-5);
  near(q_g, 3.689129e-4);
  // And to 1e-8 relative against the event-located quadrature of the force.
  const auto numeric = qbal::quadrature_srp_element_rates(o, env, 0.0, ShadowModel::cylindrical);
  for (const qbal::Element el : qbal::all_elements) EXPECT_NEAR(r.rates[el] / numeric.rates[el], 1.0, 1e-8);
  EXPECT_NEAR(r.shadow_fraction, numeric.shadow_fraction, 1e-12);
}

// An arc's closed form against Gauss-Legendre of the Gauss equations over that arc, and the whole
// revolution against the sunlit law.
TEST(SrpElementRates, ArcClosedFormIsTheQuadratureOfTheArc) {
  const Environment env;
  double worst = 0.0;
  std::mt19937_64 rng(0xa4c);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const Orbit& o : qbal::test_support::random_orbits(200, 0xa4d)) {
    const double th = qbal::units::two_pi * unit(rng);
    const double begin = -3.0 + 6.0 * unit(rng), end = begin + qbal::units::two_pi * unit(rng);
    const auto frame = qbal::perifocal_frame(o);
    const Eigen::Vector3d accel = qbal::srp_accel(th, env);
    qbal::ElementRates sum;
    qbal::for_each_gauss_node<40>(begin, end, 64, [&](double ecc, double w) {
      const auto pt = qbal::orbit_point_at_eccentric_anomaly(o, frame, ecc, env.mu_m3_s2);
      const auto g = qbal::gauss_rates(o, frame, pt, accel, env.mu_m3_s2);
      const double dm = w * pt.radius_m / o.a_m / qbal::units::two_pi;
      sum.a_m_s += dm * g.a_m_s, sum.e_per_s += dm * g.e_per_s, sum.i_rad_s += dm * g.i_rad_s;
      sum.h_rad_s += dm * g.h_rad_s, sum.g_rad_s += dm * g.g_rad_s;
    });
    const auto scale = qbal::test_support::srp_term_scales(o, env);
    worst = std::max(worst, qbal::test_support::worst_scaled_difference(
                                qbal::srp_arc_rates(o, env, th, begin, end), sum, scale));
    worst = std::max(worst, qbal::test_support::worst_scaled_difference(
                                qbal::srp_arc_rates(o, env, th, begin, begin + qbal::units::two_pi),
                                qbal::secular_srp_element_rates(o, env, th, ShadowModel::none).rates, scale));
  }
  std::printf("worst arc difference, relative to the term scale: %.3e\n", worst);
  EXPECT_LT(worst, 1e-12);
}

}  // namespace

namespace {

// The penumbra rule (for_each_penumbra_node), which the closed-form path and the quadrature referee
// share, against a brute-force midpoint sum of the Gauss equations times the visible fraction over
// the whole revolution (1e6 points in E): conical shadow, worked point and a high orbit.
TEST(SrpElementRates, ConicalPenumbraRuleMatchesABruteForceSum) {
  const Environment env;
  for (const Orbit& o : {qbal::orbit_from_km_deg(7100.0, 0.05, 45.0, 40.107, 63.025),
                         qbal::orbit_from_km_deg(42164.0, 0.2, 5.0, 10.0, 30.0)}) {
    const double th = 0.2;
    const auto frame = qbal::perifocal_frame(o);
    const Eigen::Vector3d accel = qbal::srp_accel(th, env), sun = qbal::sun_direction(th, env.obliquity_rad);
    qbal::ElementRates sum;
    constexpr int points = 1000000;
    for (int k = 0; k < points; ++k) {
      const double ecc = qbal::units::two_pi * (k + 0.5) / points;
      const auto pt = qbal::orbit_point_at_eccentric_anomaly(o, frame, ecc, env.mu_m3_s2);
      const double nu = qbal::sunlit_fraction(pt.position_m, sun, env.earth_radius_m, ShadowModel::conical);
      if (nu == 0.0) continue;
      const auto g = qbal::gauss_rates(o, frame, pt, accel, env.mu_m3_s2);
      const double w = nu * pt.radius_m / o.a_m / points;
      sum.a_m_s += w * g.a_m_s, sum.e_per_s += w * g.e_per_s, sum.i_rad_s += w * g.i_rad_s;
      sum.h_rad_s += w * g.h_rad_s, sum.g_rad_s += w * g.g_rad_s;
    }
    const auto closed = qbal::secular_srp_element_rates(o, env, th, ShadowModel::conical);
    const double err = qbal::test_support::worst_scaled_difference(closed.rates, sum, qbal::test_support::srp_term_scales(o, env));
    std::printf("conical, a = %.0f km: shadow %.6f, worst difference from the brute-force sum %.2e of the term scale\n",
                o.a_m / 1e3, closed.shadow_fraction, err);
    EXPECT_GT(closed.shadow_fraction, 0.0);
    EXPECT_LT(err, 1e-9);  // the midpoint sum's own error, at the jumps of the derivative, is ~1e-11
  }
}

}  // namespace

// The eclipse locator (eclipse.hpp) against brute force: the illumination sampled on a dense grid
// of eccentric anomaly, with sunlit_fraction read at each position. Also the edge cases: always
// lit, grazing (one tangency), an eclipse just past grazing, and a shadow that covers the whole
// night side. An orbit cannot be in shadow all the time in either model: the shadow lies behind the
// Earth (r . S < 0), and every orbit around the Earth crosses the plane r . S = 0.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "qbal/eclipse.hpp"
#include "qbal/forces.hpp"
#include "qbal/units.hpp"
#include "support/random_orbits.hpp"
#include "support/shadow_axis.hpp"

namespace {

using qbal::Environment;
using qbal::Illumination;
using qbal::Orbit;
using qbal::ShadowModel;
using qbal::units::two_pi;

Illumination sampled_light(const Orbit& o, const qbal::PerifocalFrame<double>& frame, double ecc,
                           const Eigen::Vector3d& sun, const Environment& env, ShadowModel model) {
  const double nu =
      qbal::sunlit_fraction(qbal::position_at_eccentric_anomaly(o, frame, ecc), sun, env.earth_radius_m, model);
  return nu >= 1.0 ? Illumination::lit : nu <= 0.0 ? Illumination::umbra : Illumination::penumbra;
}

// The arc holding E (taken modulo 2 pi into the arcs' revolution).
Illumination arc_light(const qbal::EclipseGeometry& g, double ecc) {
  const double begin = g.arcs()[0].begin_E_rad;
  const double x = begin + std::fmod(std::fmod(ecc - begin, two_pi) + two_pi, two_pi);
  for (const auto& arc : g.arcs())
    if (x >= arc.begin_E_rad && x <= arc.end_E_rad) return arc.light;
  ADD_FAILURE() << "no arc holds E = " << ecc;
  return Illumination::lit;
}

// Time fraction of the occulted disk by the midpoint rule in mean anomaly, Kepler's equation
// solved by Newton's iteration here, on its own.
double sampled_shadow_fraction(const Orbit& o, const qbal::PerifocalFrame<double>& frame, const Eigen::Vector3d& sun,
                               const Environment& env, ShadowModel model, int samples) {
  double dark = 0.0;
  for (int k = 0; k < samples; ++k) {
    const double m = two_pi * (k + 0.5) / samples;
    double ecc = m;
    for (int it = 0; it < 50; ++it) ecc -= (ecc - o.e * std::sin(ecc) - m) / (1.0 - o.e * std::cos(ecc));
    dark += 1.0 - qbal::sunlit_fraction(qbal::position_at_eccentric_anomaly(o, frame, ecc), sun, env.earth_radius_m, model);
  }
  return dark / samples;
}

TEST(Eclipse, ArcsMatchDenseSamplingOnRandomOrbits) {
  const Environment env;
  std::mt19937_64 rng(0xec11);
  std::uniform_real_distribution<double> sun_longitude(0.0, two_pi);
  int eclipsed = 0, penumbra_arcs = 0, mismatches = 0;
  double worst_fraction = 0.0;
  constexpr int samples = 10000;
  for (const ShadowModel model : {ShadowModel::cylindrical, ShadowModel::conical}) {
    for (const Orbit& o : qbal::test_support::random_orbits(100, 0xec12)) {
      const Eigen::Vector3d sun = qbal::sun_direction(sun_longitude(rng), env.obliquity_rad);
      const auto frame = qbal::perifocal_frame(o);
      const auto g = qbal::locate_eclipse(o, frame, sun, env, model);
      ASSERT_GE(g.arc_count, 1u);
      EXPECT_NEAR(g.arcs().back().end_E_rad - g.arcs()[0].begin_E_rad, two_pi, 1e-12);
      for (std::size_t k = 0; k + 1 < g.arc_count; ++k) {
        EXPECT_EQ(g.arcs()[k].end_E_rad, g.arcs()[k + 1].begin_E_rad);
        EXPECT_NE(g.arcs()[k].light, g.arcs()[k + 1].light);
      }
      for (const auto& arc : g.arcs()) {
        penumbra_arcs += arc.light == Illumination::penumbra;
        // Just inside each end, the sampled light is the arc's: the boundaries are where the light changes.
        const double inset = std::min(1e-7, 0.25 * (arc.end_E_rad - arc.begin_E_rad));
        for (const double ecc : {arc.begin_E_rad + inset, arc.end_E_rad - inset})
          EXPECT_EQ(sampled_light(o, frame, ecc, sun, env, model), arc.light) << "E = " << ecc;
      }
      for (int k = 0; k < samples; ++k) {
        const double ecc = two_pi * (k + 0.5) / samples;
        mismatches += sampled_light(o, frame, ecc, sun, env, model) != arc_light(g, ecc);
      }
      eclipsed += g.shadow_fraction > 0.0;
      const double sampled = sampled_shadow_fraction(o, frame, sun, env, model, samples);
      worst_fraction = std::max(worst_fraction, std::abs(g.shadow_fraction - sampled));
    }
  }
  std::printf("%d of 200 orbits eclipsed, %d penumbra arcs, %d sample mismatches, worst fraction difference %.2e\n",
              eclipsed, penumbra_arcs, mismatches, worst_fraction);
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(eclipsed, 40);
  EXPECT_GT(penumbra_arcs, 40);
  EXPECT_LT(worst_fraction, 2e-4);  // the midpoint rule's error on a step of 1 / 10000
}

// A grid interval whose ends differ in sign holds an odd number of boundaries, not always one. Here
// (found by an independent review) one grid interval holds the penumbra entry, the umbra entry and
// exit, and the penumbra exit: polishing one root and moving on would call the whole umbra lit
// (shadow fraction 0.0068 against 0.031). The arcs must follow dense sampling.
TEST(Eclipse, AnIntervalWithThreeBoundariesKeepsAllOfThem) {
  const Environment env;
  const Orbit o = qbal::orbit_from_km_deg(12000.0, 0.3, 50.0, 40.0, 75.0);
  const Eigen::Vector3d sun = qbal::sun_direction(3.014, env.obliquity_rad);
  const auto frame = qbal::perifocal_frame(o);
  const auto g = qbal::locate_eclipse(o, frame, sun, env, ShadowModel::conical);
  int mismatches = 0;
  constexpr int samples = 200000;
  for (int k = 0; k < samples; ++k) {
    const double ecc = two_pi * (k + 0.5) / samples;
    mismatches += sampled_light(o, frame, ecc, sun, env, ShadowModel::conical) != arc_light(g, ecc);
  }
  EXPECT_EQ(mismatches, 0);
  const bool has_umbra = std::any_of(g.arcs().begin(), g.arcs().end(),
                                     [](const qbal::LightArc& arc) { return arc.light == Illumination::umbra; });
  EXPECT_TRUE(has_umbra);
  EXPECT_NEAR(g.shadow_fraction, sampled_shadow_fraction(o, frame, sun, env, ShadowModel::conical, samples), 1e-5);
}

// The sun on the orbit normal (i = 90 deg, h = 90 deg, th = 0: W = S): r . S = 0 all orbit long;
// and a high orbit seen from 30 deg above its plane (i = 30 deg, h = 90 deg: W . S = 1/2). Both
// always lit.
TEST(Eclipse, AlwaysLitOrbitsHaveOneLitArc) {
  const Environment env;
  const Eigen::Vector3d sun = qbal::sun_direction(0.0, env.obliquity_rad);
  for (const Orbit& o : {qbal::orbit_from_km_deg(7000.0, 0.01, 90.0, 90.0, 30.0),
                         qbal::orbit_from_km_deg(42164.0, 0.1, 30.0, 90.0, 50.0)}) {
    for (const ShadowModel model : {ShadowModel::none, ShadowModel::cylindrical, ShadowModel::conical}) {
      const auto g = qbal::locate_eclipse(o, qbal::perifocal_frame(o), sun, env, model);
      ASSERT_EQ(g.arc_count, 1u);
      EXPECT_EQ(g.arcs()[0].light, Illumination::lit);
      EXPECT_EQ(g.shadow_fraction, 0.0);
      EXPECT_EQ(g.tangencies, 0);
    }
  }
}

// A circular orbit and a sun direction, and the orbit's closest approach to the shadow's axis,
// a |S.W| (r lies in the orbit's plane, W its normal).
struct CircularOrbitAndSun {
  Environment env;
  Eigen::Vector3d sun = qbal::sun_direction(1.0, env.obliquity_rad);
  Orbit o = qbal::orbit_from_km_deg(9000.0, 0.0, 60.0, 20.0, 10.0);
  qbal::PerifocalFrame<double> frame = qbal::perifocal_frame(o);
  double closest = o.a_m * std::abs(sun.dot(frame.w));
};

// A circular orbit passes the shadow's axis at a |S.W| at its closest, which is where the locator's
// one-dot-product clearance stops: an Earth radius a part in 1e9 below it leaves the orbit lit, a
// part in 1e9 above opens a short eclipse that the clearance must not hide.
TEST(Eclipse, TheClearanceTestEndsWhereACircularOrbitsShadowBegins) {
  CircularOrbitAndSun c;
  auto& [env, sun, o, frame, closest] = c;
  ASSERT_NEAR(closest, qbal::test_support::closest_to_shadow_axis_m(o, frame, sun, 100000), 1e-6 * closest);
  env.earth_radius_m = closest * (1.0 - 1e-9);
  const auto lit = qbal::locate_eclipse(o, frame, sun, env, ShadowModel::cylindrical);
  EXPECT_EQ(lit.arc_count, 1u);
  EXPECT_EQ(lit.shadow_fraction, 0.0);
  env.earth_radius_m = closest * (1.0 + 1e-9);
  const auto dark = qbal::locate_eclipse(o, frame, sun, env, ShadowModel::cylindrical);
  ASSERT_EQ(dark.arc_count, 2u);
  EXPECT_GT(dark.shadow_fraction, 0.0);
  EXPECT_LT(dark.shadow_fraction, 1e-3);
}

// The conical model's clearance allows for the penumbra's widening, R_E + a (1 + e) sin(alpha): a
// circular orbit passing the axis just outside that is lit at every one of 100000 points, by the
// visible fraction of the sun's disk itself. The penumbra's true edge at the closest point is
// nearer, R_E cos(alpha) + sqrt(a^2 - R_E^2) sin(alpha) from the axis: with the Earth's radius a
// part in 1e6 beyond the one that puts the edge there, the penumbra dims part of the orbit, and a
// clearance that allowed less for the penumbra than the edge's own distance would hide it.
TEST(Eclipse, TheConicalClearanceAllowsForThePenumbra) {
  CircularOrbitAndSun c;
  auto& [env, sun, o, frame, closest] = c;
  const auto dimmed_points = [&] {
    int dimmed = 0;
    for (int k = 0; k < 100000; ++k)
      dimmed += qbal::sunlit_fraction(qbal::position_at_eccentric_anomaly(o, frame, two_pi * k / 100000), sun,
                                      env.earth_radius_m, ShadowModel::conical) < 1.0;
    return dimmed;
  };
  env.earth_radius_m = (closest - o.a_m * std::sin(qbal::sun_apparent_radius_rad())) * (1.0 - 1e-9);
  const auto cleared = qbal::locate_eclipse(o, frame, sun, env, ShadowModel::conical);
  ASSERT_EQ(cleared.arc_count, 1u);
  EXPECT_EQ(cleared.arcs()[0].light, Illumination::lit);
  EXPECT_EQ(dimmed_points(), 0);

  const double alpha = qbal::sun_apparent_radius_rad();
  const auto edge_m = [&](double earth_radius_m) {
    return earth_radius_m * std::cos(alpha) + std::sqrt(o.a_m * o.a_m - earth_radius_m * earth_radius_m) * std::sin(alpha);
  };
  double lo = 0.0, hi = closest;  // edge_m rises with the radius on [0, closest]
  for (int k = 0; k < 200; ++k) (edge_m(0.5 * (lo + hi)) < closest ? lo : hi) = 0.5 * (lo + hi);
  env.earth_radius_m = lo * (1.0 + 1e-6);
  const auto dimmed = qbal::locate_eclipse(o, frame, sun, env, ShadowModel::conical);
  ASSERT_GT(dimmed_points(), 0);
  EXPECT_GT(dimmed.shadow_fraction, 0.0);
  bool penumbra = false;
  for (const auto& arc : dimmed.arcs()) penumbra = penumbra || arc.light == Illumination::penumbra;
  EXPECT_TRUE(penumbra);
}

// An Earth radius equal to the orbit's closest approach to the axis makes the orbit graze the
// cylinder: one tangency, no shadow. A part in 1e9 larger opens a short eclipse that the locator
// must not miss; a part in 1e9 smaller leaves the orbit lit.
TEST(Eclipse, GrazingOrbitTouchesOnceAndAShortEclipseIsNotMissed) {
  Environment env;
  const Eigen::Vector3d sun = qbal::sun_direction(1.0, env.obliquity_rad);
  for (const Orbit& o : {qbal::orbit_from_km_deg(9000.0, 0.05, 60.0, 20.0, 10.0),
                         qbal::orbit_from_km_deg(20000.0, 0.6, 75.0, 200.0, 250.0)}) {
    const auto frame = qbal::perifocal_frame(o);
    const double touch = qbal::test_support::closest_to_shadow_axis_m(o, frame, sun, 100000);
    ASSERT_LT(touch, o.a_m * (1.0 - o.e));

    env.earth_radius_m = touch;
    const auto grazing = qbal::locate_eclipse(o, frame, sun, env, ShadowModel::cylindrical);
    EXPECT_LT(grazing.shadow_fraction, 1e-6);
    EXPECT_LE(grazing.tangencies + static_cast<int>(grazing.arc_count), 3);

    env.earth_radius_m = touch * (1.0 + 1e-9);
    const auto short_eclipse = qbal::locate_eclipse(o, frame, sun, env, ShadowModel::cylindrical);
    ASSERT_EQ(short_eclipse.arc_count, 2u);
    EXPECT_GT(short_eclipse.shadow_fraction, 0.0);
    EXPECT_LT(short_eclipse.shadow_fraction, 1e-3);

    env.earth_radius_m = touch * (1.0 - 1e-9);
    const auto lit = qbal::locate_eclipse(o, frame, sun, env, ShadowModel::cylindrical);
    EXPECT_EQ(lit.arc_count, 1u);
    EXPECT_EQ(lit.shadow_fraction, 0.0);
    std::printf("grazing: fraction %.3e, %d tangencies; 1e-9 deeper: fraction %.3e\n", grazing.shadow_fraction,
                grazing.tangencies, short_eclipse.shadow_fraction);
  }
}

// A shadow wider than the orbit (an Earth radius beyond apogee, which validate(Orbit) would
// refuse; the locator does not validate): the whole night side r . S < 0 is dark, and its
// boundaries are the roots of r . S.
TEST(Eclipse, ShadowWiderThanTheOrbitDarkensTheNightSide) {
  Environment env;
  const Orbit o = qbal::orbit_from_km_deg(8000.0, 0.3, 40.0, 10.0, 70.0);
  env.earth_radius_m = 2.0 * o.a_m;
  const Eigen::Vector3d sun = qbal::sun_direction(0.4, env.obliquity_rad);
  const auto frame = qbal::perifocal_frame(o);
  const auto g = qbal::locate_eclipse(o, frame, sun, env, ShadowModel::cylindrical);
  ASSERT_EQ(g.arc_count, 2u);
  for (const auto& arc : g.arcs())
    for (const double ecc : {arc.begin_E_rad, arc.end_E_rad})
      EXPECT_NEAR(qbal::position_at_eccentric_anomaly(o, frame, ecc).dot(sun) / o.a_m, 0.0, 1e-14);
  EXPECT_NEAR(g.shadow_fraction, sampled_shadow_fraction(o, frame, sun, env, ShadowModel::cylindrical, 200000), 1e-5);
}

// The conical umbra lies inside the cylinder (the umbra cone narrows behind the Earth), the
// penumbra outside it; at LEO they differ by seconds.
TEST(Eclipse, ConicalUmbraInsideTheCylinderPenumbraAround) {
  Environment env;
  const Orbit o = qbal::orbit_from_km_deg(7100.0, 0.05, 45.0, qbal::units::rad_to_deg(0.7), qbal::units::rad_to_deg(1.1));
  const Eigen::Vector3d sun = qbal::sun_direction(0.0, env.obliquity_rad);
  const auto frame = qbal::perifocal_frame(o);
  const auto cyl = qbal::locate_eclipse(o, frame, sun, env, ShadowModel::cylindrical);
  const auto cone = qbal::locate_eclipse(o, frame, sun, env, ShadowModel::conical);
  ASSERT_EQ(cyl.arc_count, 2u);
  ASSERT_EQ(cone.arc_count, 4u);  // lit, penumbra, umbra, penumbra
  const auto umbra_of = [](const qbal::EclipseGeometry& g) {
    for (const auto& arc : g.arcs())
      if (arc.light == Illumination::umbra) return arc;
    return qbal::LightArc{};
  };
  const auto cu = umbra_of(cyl), ku = umbra_of(cone);
  const auto unwrap = [&](double x) { return x + two_pi * std::round((cu.begin_E_rad - x) / two_pi); };
  EXPECT_GT(unwrap(ku.begin_E_rad), cu.begin_E_rad);
  EXPECT_LT(unwrap(ku.begin_E_rad) + (ku.end_E_rad - ku.begin_E_rad), cu.end_E_rad);
  EXPECT_NEAR(cone.shadow_fraction, cyl.shadow_fraction, 2e-3);
  std::printf("worked point: cylindrical shadow %.6f, conical %.6f of the period\n", cyl.shadow_fraction,
              cone.shadow_fraction);
}

}  // namespace

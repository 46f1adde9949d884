#include "qbal/kepler.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "qbal/errors.hpp"
#include "qbal/units.hpp"

namespace {

using qbal::units::deg_to_rad;
using qbal::units::pi;
using qbal::units::two_pi;

constexpr double mu_earth = 3.986e14;

// Difference of two angles, folded into [-pi, pi].
double angle_difference(double a, double b) { return std::remainder(a - b, two_pi); }

TEST(KeplerEquation, SatisfiesTheEquationForManyAnomaliesAndEccentricities) {
  for (const double e : {0.0, 1e-6, 0.1, 0.5, 0.8, 0.95, 0.999}) {
    for (int k = -40; k <= 40; ++k) {
      const double mean_anomaly = 0.31 * k + 1e-9;  // spans several turns either side of 0
      const double ecc = qbal::eccentric_anomaly_from_mean(mean_anomaly, e);
      EXPECT_NEAR(ecc - e * std::sin(ecc), mean_anomaly, 4e-15 * std::max(1.0, std::abs(mean_anomaly)))
          << "e = " << e << ", M = " << mean_anomaly;
      // E and M share the revolution: E - M = e sin E is at most e.
      EXPECT_LE(std::abs(ecc - mean_anomaly), e + 1e-15);
    }
  }
}

TEST(KeplerEquation, IsExactAtPerigeeApogeeAndForCircularOrbits) {
  EXPECT_EQ(qbal::eccentric_anomaly_from_mean(0.0, 0.9), 0.0);
  EXPECT_NEAR(qbal::eccentric_anomaly_from_mean(pi, 0.9), pi, 1e-15);
  EXPECT_NEAR(qbal::eccentric_anomaly_from_mean(2.5, 0.0), 2.5, 1e-15);
}

TEST(KeplerEquation, RejectsBadInput) {
  EXPECT_THROW(qbal::eccentric_anomaly_from_mean(std::numeric_limits<double>::quiet_NaN(), 0.1), qbal::InputError);
  EXPECT_THROW(qbal::eccentric_anomaly_from_mean(1.0, 1.0), qbal::InputError);
  EXPECT_THROW(qbal::eccentric_anomaly_from_mean(1.0, -0.1), qbal::InputError);
}

// Vallado, Fundamentals of Astrodynamics and Applications, example 2-5 (RV2COE), with his
// mu = 398600.4418 km^3/s^2. Tolerances are the printed precision.
TEST(FromCartesian, ReproducesValladoExample2_5) {
  const double mu = 398600.4418e9;
  const Eigen::Vector3d r(6524.834e3, 6862.875e3, 6448.296e3);
  const Eigen::Vector3d v(4.901327e3, 5.533756e3, -1.976341e3);
  const auto el = qbal::from_cartesian(r, v, mu);
  const qbal::Orbit& o = el.orbit;
  EXPECT_NEAR(o.a_m * (1.0 - o.e * o.e), 11067.790e3, 10.0);  // p
  EXPECT_NEAR(o.a_m, 36127.343e3, 10.0);
  EXPECT_NEAR(o.e, 0.832853, 1e-6);
  EXPECT_NEAR(qbal::units::rad_to_deg(o.i_rad), 87.870, 2e-3);
  EXPECT_NEAR(qbal::units::rad_to_deg(o.h_rad), 227.89, 1e-2);
  EXPECT_NEAR(qbal::units::rad_to_deg(o.g_rad), 53.38, 1e-2);
  // He prints the true anomaly 92.335 deg; map it to M through Kepler's equation.
  const double f = deg_to_rad(92.335);
  const double ecc = 2.0 * std::atan(std::sqrt((1.0 - o.e) / (1.0 + o.e)) * std::tan(f / 2.0));
  EXPECT_NEAR(el.mean_anomaly_rad, ecc - o.e * std::sin(ecc), deg_to_rad(1e-3));
}

// Curtis, Orbital Mechanics for Engineering Students, example 4.3 (mu = 398600 km^3/s^2): a
// retrograde orbit, which exercises the quadrant logic of h and g.
TEST(FromCartesian, ReproducesCurtisExample4_3) {
  const double mu = 398600e9;
  const Eigen::Vector3d r(-6045e3, -3490e3, 2500e3);
  const Eigen::Vector3d v(-3.457e3, 6.618e3, 2.533e3);
  const auto el = qbal::from_cartesian(r, v, mu);
  const qbal::Orbit& o = el.orbit;
  EXPECT_NEAR(std::sqrt(mu * o.a_m * (1.0 - o.e * o.e)), 58310e6, 5e6);  // |r x v|, km^2/s printed
  EXPECT_NEAR(o.a_m, 8788e3, 1e3);
  EXPECT_NEAR(o.e, 0.1712, 1e-4);
  EXPECT_NEAR(qbal::units::rad_to_deg(o.i_rad), 153.2, 0.05);
  EXPECT_NEAR(qbal::units::rad_to_deg(o.h_rad), 255.3, 0.05);
  EXPECT_NEAR(qbal::units::rad_to_deg(o.g_rad), 20.07, 0.005);
}

TEST(Kepler, RoundTripsManyRandomOrbits) {
  const std::uint64_t seed = 20240607;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    qbal::Orbit o;
    o.a_m = 6.6e6 + 4.0e7 * unit(rng);
    o.e = 1e-4 + 0.95 * unit(rng);
    o.i_rad = deg_to_rad(1.0 + 178.0 * unit(rng));  // h is ill-conditioned within ~1 deg of 0, 180
    o.h_rad = two_pi * unit(rng);
    o.g_rad = two_pi * unit(rng);
    const double mean_anomaly = two_pi * unit(rng);
    const auto state = qbal::to_cartesian(o, mean_anomaly, mu_earth);
    const auto back = qbal::from_cartesian(state.position_m, state.velocity_m_s, mu_earth);
    SCOPED_TRACE(testing::Message() << "seed " << seed << ", trial " << trial << ": a = " << o.a_m
                                    << ", e = " << o.e << ", i = " << o.i_rad << ", h = " << o.h_rad
                                    << ", g = " << o.g_rad << ", M = " << mean_anomaly);
    EXPECT_NEAR(back.orbit.a_m / o.a_m, 1.0, 1e-12);
    EXPECT_NEAR(back.orbit.e, o.e, 1e-12);
    EXPECT_NEAR(back.orbit.i_rad, o.i_rad, 1e-12);
    EXPECT_NEAR(angle_difference(back.orbit.h_rad, o.h_rad), 0.0, 1e-12);
    // g and M are measured from perigee, which round-off places to about 1e-16 / e rad.
    const double perigee_tolerance = 1e-12 + 1e-15 / o.e;
    EXPECT_NEAR(angle_difference(back.orbit.g_rad, o.g_rad), 0.0, perigee_tolerance);
    EXPECT_NEAR(angle_difference(back.mean_anomaly_rad, mean_anomaly), 0.0, perigee_tolerance);
    for (const double angle : {back.orbit.h_rad, back.orbit.g_rad, back.mean_anomaly_rad}) {
      EXPECT_GE(angle, 0.0);
      EXPECT_LT(angle, two_pi);
    }
  }
}

// Invariants of the Kepler problem that to_cartesian must respect: vis-viva for the energy,
// |r x v| = sqrt(mu a (1 - e^2)), the orbit normal (sin i sin h, -sin i cos h, cos i), and
// r = a (1 - e) at perigee (M = 0) on the perigee direction.
TEST(ToCartesian, RespectsTheKeplerInvariants) {
  const qbal::Orbit o = qbal::orbit_from_km_deg(26560.0, 0.7, 63.4, 40.0, 270.0);
  for (const double mean_anomaly : {0.0, 0.4, 2.0, 3.5, 6.0}) {
    const auto s = qbal::to_cartesian(o, mean_anomaly, mu_earth);
    const double r = s.position_m.norm();
    EXPECT_NEAR(s.velocity_m_s.squaredNorm() / 2.0 - mu_earth / r, -mu_earth / (2.0 * o.a_m),
                1e-13 * mu_earth / o.a_m);
    const Eigen::Vector3d ang_mom = s.position_m.cross(s.velocity_m_s);
    EXPECT_NEAR(ang_mom.norm(), std::sqrt(mu_earth * o.a_m * (1.0 - o.e * o.e)), 1e-13 * ang_mom.norm());
    const Eigen::Vector3d normal(std::sin(o.i_rad) * std::sin(o.h_rad), -std::sin(o.i_rad) * std::cos(o.h_rad),
                                 std::cos(o.i_rad));
    EXPECT_NEAR((ang_mom.normalized() - normal).norm(), 0.0, 1e-14);
  }
  const auto perigee = qbal::to_cartesian(o, 0.0, mu_earth);
  EXPECT_NEAR(perigee.position_m.norm(), o.a_m * (1.0 - o.e), 1e-6);
  EXPECT_NEAR(perigee.position_m.dot(perigee.velocity_m_s), 0.0, 1e-6 * perigee.position_m.norm());
  // g = 270 deg, i = 63.4 deg: perigee lies south of the equator at latitude -i.
  EXPECT_NEAR(std::asin(perigee.position_m.z() / perigee.position_m.norm()), -o.i_rad, 1e-14);
}

TEST(ToCartesian, AcceptsSingularButValidOrbits) {
  const qbal::Orbit circular_equatorial = qbal::orbit_from_km_deg(42164.0, 0.0, 0.0, 0.0, 0.0);
  const auto s = qbal::to_cartesian(circular_equatorial, pi / 2, mu_earth);
  EXPECT_NEAR(s.position_m.y(), 42164e3, 1e-6);
  EXPECT_NEAR(s.velocity_m_s.x(), -std::sqrt(mu_earth / 42164e3), 1e-9);
}

TEST(ToCartesian, RejectsBadInput) {
  const qbal::Orbit good = qbal::orbit_from_km_deg(7100.0, 0.05, 45.0, 40.0, 60.0);
  qbal::Orbit bad = good;
  bad.e = 1.0;
  EXPECT_THROW(qbal::to_cartesian(bad, 0.0, mu_earth), qbal::InputError);
  bad = good;
  bad.a_m = -1.0;
  EXPECT_THROW(qbal::to_cartesian(bad, 0.0, mu_earth), qbal::InputError);
  bad = good;
  bad.i_rad = 4.0;
  EXPECT_THROW(qbal::to_cartesian(bad, 0.0, mu_earth), qbal::InputError);
  EXPECT_THROW(qbal::to_cartesian(good, std::numeric_limits<double>::infinity(), mu_earth), qbal::InputError);
  EXPECT_THROW(qbal::to_cartesian(good, 0.0, 0.0), qbal::InputError);
}

TEST(FromCartesian, RejectsStatesWithoutDefinedElements) {
  const double r0 = 7.0e6;
  const double v_circular = std::sqrt(mu_earth / r0);
  const Eigen::Vector3d r(r0, 0.0, 0.0);
  // Circular: g undefined.
  EXPECT_THROW(qbal::from_cartesian(r, {0.0, v_circular * 0.6, v_circular * 0.8}, mu_earth), qbal::InputError);
  // Equatorial: h undefined.
  EXPECT_THROW(qbal::from_cartesian(r, {0.0, 1.1 * v_circular, 0.0}, mu_earth), qbal::InputError);
  // Escape speed: not a closed orbit.
  EXPECT_THROW(qbal::from_cartesian(r, {0.0, 0.0, std::sqrt(2.0) * v_circular * 1.001}, mu_earth), qbal::InputError);
  // Radial fall: no orbit plane.
  EXPECT_THROW(qbal::from_cartesian(r, {-100.0, 0.0, 0.0}, mu_earth), qbal::InputError);
  EXPECT_THROW(qbal::from_cartesian(Eigen::Vector3d::Zero(), {0.0, v_circular, 0.0}, mu_earth), qbal::InputError);
  EXPECT_THROW(qbal::from_cartesian(r, {0.0, std::numeric_limits<double>::quiet_NaN(), 1.0}, mu_earth),
               qbal::InputError);
  EXPECT_THROW(qbal::from_cartesian(r, {0.0, 1.1 * v_circular, 100.0}, -1.0), qbal::InputError);
  // Just inclined and eccentric enough is accepted.
  EXPECT_NO_THROW(qbal::from_cartesian(r, {0.0, 1.01 * v_circular, 1e-3 * v_circular}, mu_earth));
}

}  // namespace

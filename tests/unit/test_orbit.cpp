// Orbit elements (orbit.hpp): edge-unit conversion, validation with field-naming errors, the
// perifocal frame and the mean motion.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include "qbal/errors.hpp"
#include "qbal/orbit.hpp"

namespace {

using qbal::Environment;
using qbal::Orbit;
using qbal::orbit_from_km_deg;
using qbal::units::deg_to_rad;

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double inf = std::numeric_limits<double>::infinity();

qbal::InputError orbit_error(const Orbit& o, const Environment& env = {}) {
  try {
    qbal::validate(o, env);
  } catch (const qbal::InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for a = " << o.a_m << " m, e = " << o.e << ", i = " << o.i_rad << " rad";
  return {"", "", ""};
}

void expect_error(const Orbit& o, const std::string& field, const std::string& value, const std::string& allowed_part) {
  const auto e = orbit_error(o);
  EXPECT_EQ(e.field(), field);
  EXPECT_EQ(e.value(), value);
  EXPECT_NE(e.allowed().find(allowed_part), std::string::npos) << e.allowed();
  // The message a user reads carries all three.
  const std::string what = e.what();
  EXPECT_NE(what.find(field), std::string::npos) << what;
  EXPECT_NE(what.find(value), std::string::npos) << what;
  EXPECT_NE(what.find(e.allowed()), std::string::npos) << what;
}

TEST(OrbitFromKmDeg, ConvertsToSi) {
  const Orbit o = orbit_from_km_deg(7100.0, 0.05, 45.0, 180.0, -90.0);
  EXPECT_DOUBLE_EQ(o.a_m, 7.1e6);
  EXPECT_EQ(o.e, 0.05);
  EXPECT_DOUBLE_EQ(o.i_rad, std::numbers::pi / 4);
  EXPECT_DOUBLE_EQ(o.h_rad, std::numbers::pi);
  EXPECT_DOUBLE_EQ(o.g_rad, -std::numbers::pi / 2);
}

TEST(OrbitValidation, AcceptsTheSingularButValidPlaces) {
  EXPECT_NO_THROW(qbal::validate(orbit_from_km_deg(7100.0, 0.0, 45.0, 0.0, 0.0), Environment{}));
  EXPECT_NO_THROW(qbal::validate(orbit_from_km_deg(7100.0, 0.1, 0.0, 0.0, 0.0), Environment{}));
  EXPECT_NO_THROW(qbal::validate(orbit_from_km_deg(7100.0, 0.1, 180.0, 0.0, 0.0), Environment{}));
  EXPECT_NO_THROW(qbal::validate(Orbit{7.1e6, 0.1, std::numbers::pi, 0.0, 0.0}, Environment{}));
  // Angles outside [0, 360) are angles all the same.
  EXPECT_NO_THROW(qbal::validate(orbit_from_km_deg(7100.0, 0.1, 45.0, -720.0, 1e4), Environment{}));
}

TEST(OrbitValidation, PerigeeExactlyAtTheSurfaceIsAllowed) {
  const Environment env;
  EXPECT_NO_THROW(qbal::validate(Orbit{env.earth_radius_m / (1.0 - 0.5), 0.5, 1.0, 0.0, 0.0}, env));
  EXPECT_NO_THROW(qbal::validate(Orbit{env.earth_radius_m, 0.0, 1.0, 0.0, 0.0}, env));
}

TEST(OrbitValidation, RejectsPerigeeBelowTheSurface) {
  // a = 7100 km, e = 0.2: perigee 5680 km.
  const auto e = orbit_error(orbit_from_km_deg(7100.0, 0.2, 45.0, 0.0, 0.0));
  EXPECT_EQ(e.field(), "a_km");
  EXPECT_EQ(e.value(), "7100");
  EXPECT_NE(e.allowed().find("6378.137 km"), std::string::npos) << e.allowed();
  EXPECT_NE(e.allowed().find("5680"), std::string::npos) << e.allowed();
  // A smaller Earth lets the same orbit through: the check uses the environment's radius.
  Environment small;
  small.earth_radius_m = 5.0e6;
  EXPECT_NO_THROW(qbal::validate(orbit_from_km_deg(7100.0, 0.2, 45.0, 0.0, 0.0), small));
  expect_error(orbit_from_km_deg(6000.0, 0.0, 45.0, 0.0, 0.0), "a_km", "6000", "Earth's radius");
}

TEST(OrbitValidation, RejectsNonPositiveSemiMajorAxis) {
  expect_error(orbit_from_km_deg(0.0, 0.1, 45.0, 0.0, 0.0), "a_km", "0", "(0, 1e9] (km)");
  expect_error(orbit_from_km_deg(-7100.0, 0.1, 45.0, 0.0, 0.0), "a_km", "-7100", "(0, 1e9] (km)");
}

TEST(OrbitValidation, RejectsOpenAndNegativeEccentricities) {
  expect_error(orbit_from_km_deg(7100.0, 1.0, 45.0, 0.0, 0.0), "e", "1", "[0, 1)");
  expect_error(orbit_from_km_deg(7100.0, 1.2, 45.0, 0.0, 0.0), "e", "1.2", "[0, 1)");
  expect_error(orbit_from_km_deg(7100.0, -0.1, 45.0, 0.0, 0.0), "e", "-0.1", "[0, 1)");
  expect_error(orbit_from_km_deg(7100.0, -1e-300, 45.0, 0.0, 0.0), "e", "-1e-300", "[0, 1)");
}

TEST(OrbitValidation, RejectsInclinationsOutsideZeroTo180) {
  expect_error(orbit_from_km_deg(7100.0, 0.1, -1.0, 0.0, 0.0), "i_deg", "-1", "[0, 180] deg");
  expect_error(orbit_from_km_deg(7100.0, 0.1, 181.0, 0.0, 0.0), "i_deg", "181", "[0, 180] deg");
}

TEST(OrbitValidation, RejectsNonFiniteValuesOfEachField) {
  for (const double bad : {nan, inf, -inf}) {
    SCOPED_TRACE(bad);
    const std::string shown = qbal::format_number(bad);
    expect_error(orbit_from_km_deg(bad, 0.1, 45.0, 0.0, 0.0), "a_km", shown, "(0, 1e9] (km)");
    expect_error(orbit_from_km_deg(7100.0, bad, 45.0, 0.0, 0.0), "e", shown, "[0, 1)");
    expect_error(orbit_from_km_deg(7100.0, 0.1, bad, 0.0, 0.0), "i_deg", shown, "[0, 180] deg");
    expect_error(orbit_from_km_deg(7100.0, 0.1, 45.0, bad, 0.0), "h_deg", shown, "finite");
    expect_error(orbit_from_km_deg(7100.0, 0.1, 45.0, 0.0, bad), "g_deg", shown, "finite");
  }
}

// ---------------------------------------------------------------------------------------------

TEST(PerifocalFrame, IsRightHandedOrthonormalAndOriented) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> angle(-7.0, 7.0);
  for (int k = 0; k < 100; ++k) {
    const Orbit o{7e6, 0.1, std::abs(angle(rng)) / 7.0 * std::numbers::pi, angle(rng), angle(rng)};
    const auto f = qbal::perifocal_frame(o);
    EXPECT_NEAR(f.p.norm(), 1.0, 1e-15);
    EXPECT_NEAR(f.q.norm(), 1.0, 1e-15);
    EXPECT_NEAR(f.w.norm(), 1.0, 1e-15);
    EXPECT_NEAR(f.p.dot(f.q), 0.0, 1e-15);
    EXPECT_NEAR((f.p.cross(f.q) - f.w).norm(), 0.0, 1e-15);
    // w is tilted by i from the pole, and the node line (along z x w) is at longitude h.
    EXPECT_NEAR(f.w.z(), std::cos(o.i_rad), 1e-15);
    const Eigen::Vector3d node = Eigen::Vector3d::UnitZ().cross(f.w);
    if (node.norm() > 1e-6) {
      EXPECT_NEAR(node.normalized().x(), std::cos(o.h_rad), 1e-12);
      EXPECT_NEAR(node.normalized().y(), std::sin(o.h_rad), 1e-12);
      // p is g past the node, measured in the orbit plane in the direction of motion.
      EXPECT_NEAR(node.normalized().dot(f.p), std::cos(o.g_rad), 1e-12);
      EXPECT_NEAR(node.normalized().dot(f.q), -std::sin(o.g_rad), 1e-12);
    }
  }
}

TEST(MeanMotion, KeplersThirdLaw) {
  const Environment env;
  const double n = qbal::mean_motion(7.1e6, env.mu_m3_s2);
  EXPECT_NEAR(n * n * 7.1e6 * 7.1e6 * 7.1e6, env.mu_m3_s2, 1e-15 * env.mu_m3_s2);
  // Geostationary radius: one turn per sidereal day.
  const double sidereal_day_s = 86164.0905;
  EXPECT_NEAR(2.0 * std::numbers::pi / qbal::mean_motion(42164.17e3, env.mu_m3_s2), sidereal_day_s, 5.0);
}

}  // namespace

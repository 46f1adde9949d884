// The physical constants (environment.hpp): the paper's defaults, the dipole polarity and the
// validation of every field.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "qbal/environment.hpp"
#include "qbal/errors.hpp"

namespace {

using qbal::DipolePolarity;
using qbal::Environment;

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double inf = std::numeric_limits<double>::infinity();

// The paper's section 7: mu = 398600 km^3/s^2, B = 8e6 T km^3, v = pi/12 h^-1, eps = 23.439 deg,
// R_c = 9.2e-5 (LEO), and the Earth's equatorial radius 6378.137 km.
TEST(Environment, DefaultsAreThePapersValuesInSi) {
  const Environment env;
  EXPECT_DOUBLE_EQ(env.mu_m3_s2, 398600.0 * 1e9);
  EXPECT_DOUBLE_EQ(env.dipole_T_m3, 8e6 * 1e9);
  EXPECT_DOUBLE_EQ(env.earth_rotation_rad_s, std::numbers::pi / 12.0 / 3600.0);
  EXPECT_DOUBLE_EQ(env.obliquity_rad * 180.0 / std::numbers::pi, 23.439);
  EXPECT_DOUBLE_EQ(env.earth_radius_m, 6378.137e3);
  EXPECT_DOUBLE_EQ(env.srp_accel_m_s2, 9.2e-5);
  EXPECT_EQ(env.dipole, DipolePolarity::earth);
  EXPECT_NO_THROW(qbal::validate(env));
}

TEST(DipolePolarity, SignAndNames) {
  Environment env;
  EXPECT_EQ(env.dipole_sign(), -1.0);
  env.dipole = DipolePolarity::paper;
  EXPECT_EQ(env.dipole_sign(), 1.0);
  for (const auto p : {DipolePolarity::earth, DipolePolarity::paper})
    EXPECT_EQ(qbal::parse_dipole_polarity(qbal::to_string(p)), p);
  EXPECT_EQ(qbal::to_string(DipolePolarity::earth), "earth");
  EXPECT_EQ(qbal::to_string(DipolePolarity::paper), "paper");
}

TEST(DipolePolarity, UnknownNameNamesTheFieldAndTheChoices) {
  for (const std::string bad : {"Earth", "", "north", "paper "}) {
    try {
      qbal::parse_dipole_polarity(bad, "--dipole");
      ADD_FAILURE() << "accepted \"" << bad << "\"";
    } catch (const qbal::InputError& e) {
      EXPECT_EQ(e.field(), "--dipole");
      EXPECT_EQ(e.value(), bad);
      EXPECT_NE(e.allowed().find("\"earth\""), std::string::npos) << e.allowed();
      EXPECT_NE(e.allowed().find("\"paper\""), std::string::npos) << e.allowed();
    }
  }
  try {
    qbal::parse_dipole_polarity("x");
  } catch (const qbal::InputError& e) {
    EXPECT_EQ(e.field(), "dipole");
  }
}

// ---------------------------------------------------------------------------------------------

struct FieldCase {
  const char* field;
  std::function<void(Environment&, double)> set;
  std::vector<double> rejected;
  std::vector<double> accepted;
  const char* allowed_part;
};

std::vector<FieldCase> field_cases() {
  return {
      {"mu", [](Environment& e, double v) { e.mu_m3_s2 = v; }, {0.0, -1.0, nan, inf, -inf}, {1.0, 1e20}, "> 0"},
      {"dipole strength B0", [](Environment& e, double v) { e.dipole_T_m3 = v; }, {0.0, -8e15, nan, inf}, {1.0},
       "> 0"},
      {"earth rotation rate", [](Environment& e, double v) { e.earth_rotation_rad_s = v; }, {0.0, -7e-5, nan, inf},
       {1e-9}, "> 0"},
      {"earth radius", [](Environment& e, double v) { e.earth_radius_m = v; }, {0.0, -1.0, nan, inf}, {1.0}, "> 0"},
      {"srp acceleration R_c", [](Environment& e, double v) { e.srp_accel_m_s2 = v; }, {-1e-9, 1.0000000000000002, 1e308, nan, inf, -inf},
       {0.0, 1.0}, "in [0, 1] (m/s^2)"},
  };
}

TEST(EnvironmentValidation, EachFieldRejectsWhatItMust) {
  for (const auto& c : field_cases()) {
    for (const double bad : c.rejected) {
      Environment env;
      c.set(env, bad);
      SCOPED_TRACE(testing::Message() << c.field << " = " << bad);
      try {
        qbal::validate(env);
        ADD_FAILURE() << "accepted";
      } catch (const qbal::InputError& e) {
        EXPECT_EQ(e.field(), c.field);
        EXPECT_EQ(e.value(), qbal::format_number(bad));
        EXPECT_NE(e.allowed().find(c.allowed_part), std::string::npos) << e.allowed();
      }
    }
    for (const double good : c.accepted) {
      Environment env;
      c.set(env, good);
      EXPECT_NO_THROW(qbal::validate(env)) << c.field << " = " << good;
    }
  }
}

TEST(EnvironmentValidation, ObliquityInZeroTo90Degrees) {
  const auto with_obliquity_deg = [](double deg) {
    Environment env;
    env.obliquity_rad = qbal::units::deg_to_rad(deg);
    return env;
  };
  EXPECT_NO_THROW(qbal::validate(with_obliquity_deg(0.0)));
  EXPECT_NO_THROW(qbal::validate(with_obliquity_deg(90.0)));
  for (const double bad : {-1.0, 91.0, nan, inf}) {
    try {
      qbal::validate(with_obliquity_deg(bad));
      ADD_FAILURE() << "accepted " << bad;
    } catch (const qbal::InputError& e) {
      EXPECT_EQ(e.field(), "obliquity (deg)");
      EXPECT_EQ(e.value(), qbal::format_number(qbal::units::rad_to_deg(qbal::units::deg_to_rad(bad))));
      EXPECT_NE(e.allowed().find("[0, 90] deg"), std::string::npos) << e.allowed();
    }
  }
}

}  // namespace

// What every verb prints with (src/cli/output.hpp): sun windows read in degrees, charges and
// drifts with their units, nothing shown as -0.
#include "output.hpp"

#include <gtest/gtest.h>

#include <optional>
#include <string>

#include "qbal/errors.hpp"
#include "qbal/units.hpp"

namespace {

using qbal::Element;

TEST(CliOutput, ASunWindowIsReadInDegreesAndRefusedUnderItsFlag) {
  const qbal::SunWindow year = qbal::cli::parse_sun_window_deg("0:360", "--theta-deg");
  EXPECT_DOUBLE_EQ(year.lo_rad, 0.0);
  EXPECT_DOUBLE_EQ(year.hi_rad, qbal::units::two_pi);
  const qbal::SunWindow date = qbal::cli::parse_sun_window_deg("90", "--theta-deg");
  EXPECT_DOUBLE_EQ(date.lo_rad, qbal::units::two_pi / 4);
  EXPECT_EQ(date.lo_rad, date.hi_rad);
  for (const char* bad : {"", "abc", "10:5", "nan", "0:1e400"}) {
    try {
      qbal::cli::parse_sun_window_deg(bad, "--theta-deg");
      ADD_FAILURE() << bad << " was read";
    } catch (const qbal::InputError& e) {
      EXPECT_EQ(e.field(), "--theta-deg") << bad;
      EXPECT_EQ(e.value(), bad);
    }
  }
}

TEST(CliOutput, DriftsCarryTheirSiUnitAndTheUnitADesignerReads) {
  EXPECT_EQ(qbal::cli::drift_text(Element::a, -5.686371e-3), "-5.686371e-03 m/s   (-491.302 m/day)");
  EXPECT_EQ(qbal::cli::drift_text(Element::e, 1e-10), "1.000000e-10 1/s   (0.00315576 1/yr)");
  EXPECT_EQ(qbal::cli::drift_text(Element::h, 5.293764e-10), "5.293764e-10 rad/s (0.957175 deg/yr)");
}

// Each element's rate unit, for people and in column names (a CSV's Gamma_a_m_s_per_C_kg).
TEST(CliOutput, RateUnitsForPeopleAndColumns) {
  EXPECT_EQ(qbal::cli::rate_unit(Element::a).text, "m/s");
  EXPECT_EQ(qbal::cli::rate_unit(Element::a).key, "m_s");
  EXPECT_EQ(qbal::cli::rate_unit(Element::e).text, "1/s");
  EXPECT_EQ(qbal::cli::rate_unit(Element::e).key, "per_s");
  for (const Element x : {Element::i, Element::h, Element::g}) {
    EXPECT_EQ(qbal::cli::rate_unit(x).text, "rad/s");
    EXPECT_EQ(qbal::cli::rate_unit(x).key, "rad_s");
  }
}

// An orbit in edge units, angles as typed (30 deg, not 29.999999999999996; others to the 15 digits
// of degrees_shown) and no -0.
TEST(CliOutput, AnOrbitIsShownInEdgeUnitsAsTyped) {
  EXPECT_EQ(qbal::cli::orbit_text(qbal::orbit_from_km_deg(6878.0, 0.001, 30.0, 181.3944467, 89.18342452)),
            "a = 6878 km, e = 0.001, i = 30 deg, h = 181.3944467 deg, g = 89.18342452 deg");
  EXPECT_EQ(qbal::cli::orbit_text({7100e3, -0.0, 0.7, 0.0, 1.1}),
            "a = 7100 km, e = 0, i = 40.1070456591576 deg, h = 0 deg, g = 63.0253574643906 deg");
}

TEST(CliOutput, NegativeZeroIsShownAsZero) {
  EXPECT_EQ(qbal::cli::drift_text(Element::g, -0.0), "0.000000e+00 rad/s (0 deg/yr)");
  EXPECT_EQ(qbal::cli::format_optional(-0.0), "0.000000e+00");
}

// The one JSON writer: a -0 anywhere in the tree, whatever computed it, is written as 0; other
// numbers, integers and strings are as nlohmann writes them.
TEST(CliOutput, JsonTextWritesEveryNegativeZeroAsZero) {
  const nlohmann::json plain{{"e", -0.0}, {"peaks", {-0.0, -1.5, 2.0}}, {"nested", {{"x", -0.0}, {"n", -3}}},
                             {"text", "-0"}};
  EXPECT_EQ(qbal::cli::json_text(plain), R"({"e":0.0,"nested":{"n":-3,"x":0.0},"peaks":[0.0,-1.5,2.0],"text":"-0"})");
  const nlohmann::ordered_json ordered{{"b", -0.0}, {"a", {{"c", -0.0}}}};
  EXPECT_EQ(qbal::cli::json_text(ordered, 1), "{\n \"b\": 0.0,\n \"a\": {\n  \"c\": 0.0\n }\n}");
}

TEST(CliOutput, AnAbsentValueIsNamedNotPrintedAsANumber) {
  EXPECT_EQ(qbal::cli::format_optional(std::nullopt), "undefined");
  EXPECT_TRUE(qbal::cli::json_or_null(std::nullopt).is_null());
  EXPECT_EQ(qbal::cli::json_or_null(2.5).get<double>(), 2.5);
  EXPECT_EQ(qbal::cli::format_charge({std::nullopt, qbal::ChargeStatus::circular_orbit}), "circular_orbit");
  EXPECT_EQ(qbal::cli::format_charge({-0.0, qbal::ChargeStatus::ok}), "0.000000e+00");
  EXPECT_EQ(qbal::cli::format_charge({2.48e-5, qbal::ChargeStatus::ok}), "2.480000e-05");
}

}  // namespace

// The one parser of typed numbers (number_text.hpp) that the CLI flags and the batch CSV share.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include "qbal/number_text.hpp"
#include "qbal/units.hpp"

namespace {

using qbal::parse_finite_number;
using qbal::parse_number_range;

TEST(ParseFiniteNumber, TakesTheSpellingsUsersType) {
  EXPECT_EQ(parse_finite_number("7100"), 7100.0);
  EXPECT_EQ(parse_finite_number("-2.5"), -2.5);
  EXPECT_EQ(parse_finite_number("+0.05"), 0.05);
  EXPECT_EQ(parse_finite_number("9.2e-5"), 9.2e-5);
  EXPECT_EQ(parse_finite_number("1E3"), 1000.0);
  EXPECT_EQ(parse_finite_number(" \t42 "), 42.0);
  EXPECT_EQ(parse_finite_number(".5"), 0.5);
  // The largest double is finite, and read exactly.
  EXPECT_EQ(parse_finite_number("1.7976931348623157e308"), std::numeric_limits<double>::max());
}

TEST(ParseFiniteNumber, RefusesAnythingElse) {
  for (const std::string text : {"", " ", "+", "-", "+-1", "++1", "1.5x", "x1", "1 2", "0x10", "1,5", "inf", "-inf",
                                 "nan", "1e999", "--1", "1:2"})
    EXPECT_EQ(parse_finite_number(text), std::nullopt) << '"' << text << '"';
}

TEST(ParseNumberRange, TakesTwoNumbersAroundOneColon) {
  EXPECT_EQ(parse_number_range("0:360"), (std::pair{0.0, 360.0}));
  EXPECT_EQ(parse_number_range("-10.5:+2e1"), (std::pair{-10.5, 20.0}));
  EXPECT_EQ(parse_number_range(" 7000 : 8000 "), (std::pair{7000.0, 8000.0}));
  // Order is the caller's to judge: a reversed range parses as typed.
  EXPECT_EQ(parse_number_range("5:1"), (std::pair{5.0, 1.0}));
}

TEST(ParseNumberRange, RefusesMalformedRanges) {
  for (const std::string text : {"", ":", "1:", ":2", "1", "1:2:3", "a:2", "1:b", "1;2", "inf:1", "0:nan", "1e999:2"})
    EXPECT_EQ(parse_number_range(text), std::nullopt) << '"' << text << '"';
}

TEST(ParseNumberOrRange, IsASingleValueOrARange) {
  EXPECT_EQ(qbal::parse_number_or_range("45"), (std::pair{45.0, 45.0}));
  EXPECT_EQ(qbal::parse_number_or_range("0:90"), (std::pair{0.0, 90.0}));
  for (const std::string text : {"", "x", "1:", "1:2:3", "nan"})
    EXPECT_EQ(qbal::parse_number_or_range(text), std::nullopt) << '"' << text << '"';
}

// Degrees back from radians print as typed: the conversion's last-digit noise goes, the angle's
// own digits stay, -0 becomes 0 and the largest angles stay finite.
TEST(DegreesShown, GiveTheDegreesAsTypedBackFromRadians) {
  for (const double typed : {30.0, 0.1, 45.0, 63.0, 359.9, -12.5, 123.456789012345, 1e-7, 7.5e300}) {
    EXPECT_EQ(qbal::degrees_shown(qbal::units::deg_to_rad(typed)), typed) << typed;
  }
  EXPECT_NE(qbal::units::rad_to_deg(qbal::units::deg_to_rad(30.0)), 30.0) << "the noise this function removes";
  EXPECT_FALSE(std::signbit(qbal::degrees_shown(-0.0)));
  const double largest = std::numeric_limits<double>::max();
  EXPECT_TRUE(std::isfinite(qbal::degrees_shown(qbal::units::deg_to_rad(largest))));
  // A value the user gave with 17 digits loses its last two: printed output is for reading.
  EXPECT_EQ(qbal::degrees_shown(qbal::units::deg_to_rad(0.12345678901234567)), 0.123456789012346);
}

TEST(WithoutNegativeZero, TurnsMinusZeroIntoZeroAndLeavesEverythingElse) {
  EXPECT_FALSE(std::signbit(qbal::without_negative_zero(-0.0)));
  EXPECT_FALSE(std::signbit(qbal::without_negative_zero(0.0)));
  for (const double x : {-1e-300, 1e-300, -2.5, 3.0, -5e-324})
    EXPECT_EQ(qbal::without_negative_zero(x), x);
  static_assert(std::bit_cast<std::uint64_t>(qbal::without_negative_zero(-0.0)) == 0);  // +0, not -0
}

}  // namespace

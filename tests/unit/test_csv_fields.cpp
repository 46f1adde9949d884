#include "csv_fields.hpp"

#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <gtest/gtest.h>
#include <string>

namespace {

std::string text_of(const qbal::CsvBuffer& buffer) { return fmt::to_string(buffer); }

TEST(CsvFields, NumbersAreShortestRoundTrip) {
  for (const double x : {0.1, 1.0 / 3.0, -2.5, 1e-5, 6.02214076e23, 5e-324, DBL_MAX, 0.0, 12345678.9}) {
    qbal::CsvBuffer out;
    qbal::append_number(out, x);
    const std::string text = text_of(out);
    EXPECT_EQ(std::strtod(text.c_str(), nullptr), x) << text;
    EXPECT_EQ(std::signbit(std::strtod(text.c_str(), nullptr)), std::signbit(x)) << text;
  }
  qbal::CsvBuffer out;
  qbal::append_fields(out, 0.1, 1e-5, 0.03, 1.0 / 3.0, 12345678.9, 6.02214076e23, -0.0, 5e-324);
  EXPECT_EQ(text_of(out), "0.1,1e-05,0.03,0.3333333333333333,12345678.9,6.02214076e+23,0,5e-324,");  // -0 as 0
}

TEST(CsvFields, AnUndefinedValueIsAnEmptyField) {
  qbal::CsvBuffer out;
  qbal::append_fields(out, std::optional<double>{}, std::optional<double>{2.0}, std::optional<double>{});
  EXPECT_EQ(text_of(out), ",2,,");
}

TEST(CsvFields, TextIsQuotedOnlyWhereRfc4180AsksForIt) {
  qbal::CsvBuffer out;
  qbal::append_fields(out, "plain", std::string_view("a,b"), std::string("say \"hi\""), "two\nlines", "cr\rhere");
  EXPECT_EQ(text_of(out), "plain,\"a,b\",\"say \"\"hi\"\"\",\"two\nlines\",\"cr\rhere\",");
}

TEST(CsvFields, AReservedBufferKeepsWhatItHeld) {
  qbal::CsvBuffer out;
  qbal::append_text(out, "head\n");
  constexpr std::size_t bytes = std::size_t{8} << 20;
  qbal::reserve_large(out, bytes);
  EXPECT_GE(out.capacity(), bytes);
  qbal::append_fields(out, 1.5, "ok");
  EXPECT_EQ(text_of(out), "head\n1.5,ok,");
}

}  // namespace

// shown_as_typed: how every message shows what the user wrote (escaped control bytes and
// non-UTF-8 bytes, cut past 200 characters with the whole length), and InputError using it.
#include <gtest/gtest.h>

#include <string>

#include "qbal/errors.hpp"

namespace {

using qbal::shown_as_typed;

TEST(ShownAsTyped, PrintableTextAndUtf8AreKeptAsTyped) {
  EXPECT_EQ(shown_as_typed("7100km"), "7100km");
  EXPECT_EQ(shown_as_typed("a_km = 1e308, \"x\" \\ y"), "a_km = 1e308, \"x\" \\ y");
  EXPECT_EQ(shown_as_typed("\xC3\xA9t\xC3\xA9 \xE2\x80\x93 \xF0\x9F\x9B\xB0"), "\xC3\xA9t\xC3\xA9 \xE2\x80\x93 \xF0\x9F\x9B\xB0");
  EXPECT_EQ(shown_as_typed(""), "");
}

TEST(ShownAsTyped, ControlBytesAndBytesThatAreNotUtf8AreEscaped) {
  EXPECT_EQ(shown_as_typed(std::string("7100\0x", 6)), "7100\\x00x");
  EXPECT_EQ(shown_as_typed("a\tb\r\n\x1B[31m\x7F"), "a\\x09b\\x0D\\x0A\\x1B[31m\\x7F");
  // A lone continuation byte, a truncated sequence, an overlong '/', a surrogate, past U+10FFFF.
  EXPECT_EQ(shown_as_typed("\x80"), "\\x80");
  EXPECT_EQ(shown_as_typed("\xE2\x80"), "\\xE2\\x80");
  EXPECT_EQ(shown_as_typed("\xC0\xAF"), "\\xC0\\xAF");
  EXPECT_EQ(shown_as_typed("\xED\xA0\x80"), "\\xED\\xA0\\x80");
  EXPECT_EQ(shown_as_typed("\xF4\x90\x80\x80"), "\\xF4\\x90\\x80\\x80");
  EXPECT_EQ(shown_as_typed("\x89PNG\r\n\x1A\n"), "\\x89PNG\\x0D\\x0A\\x1A\\x0A");
}

TEST(ShownAsTyped, LongTextIsCutPast200CharactersWithItsWholeLength) {
  EXPECT_EQ(shown_as_typed(std::string(200, '7')), std::string(200, '7'));
  EXPECT_EQ(shown_as_typed(std::string(201, '7')), std::string(200, '7') + "... (201 bytes in all)");
  const std::string megabyte(1 << 20, '\x01');
  const std::string shown = shown_as_typed(megabyte);
  EXPECT_LT(shown.size(), 250u);
  EXPECT_TRUE(shown.ends_with("... (1048576 bytes in all)")) << shown;
  EXPECT_TRUE(shown.starts_with("\\x01\\x01")) << shown;
}

TEST(ShownAsTyped, InputErrorShowsTheValueThatWayAndKeepsItAsGiven) {
  const std::string value = std::string("1e3\0junk", 8) + std::string(300, 'x');
  const qbal::InputError e("orbit.a_km", value, "a number in (0, 1e9] (km)");
  EXPECT_EQ(e.value(), value);
  EXPECT_EQ(std::string(e.what()), "orbit.a_km = " + shown_as_typed(value) + " is not allowed: a number in (0, 1e9] (km)");
  EXPECT_NE(std::string(e.what()).find("1e3\\x00junk"), std::string::npos);
}

// "--hold =  is not allowed" hid what was typed; every front now shows the empty text alike.
TEST(ShownAsTyped, AnEmptyValueIsShownAsEmptyAndKeptEmpty) {
  const qbal::InputError e("shadow", "", "\"none\", \"cylindrical\" or \"conical\"");
  EXPECT_EQ(e.value(), "");
  EXPECT_EQ(std::string(e.what()), "shadow = (empty) is not allowed: \"none\", \"cylindrical\" or \"conical\"");
}

}  // namespace

#pragma once
// What every edge sweep shares (eval flags, problem keys, batch columns): the values swept, typed
// as qbal prints numbers, and the check that an output names no non-finite number.
#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace edge_values {

// Zero of both signs, the subnormal 5e-324, 1e-300, 1e300 and the largest finite double, each of
// both signs, then each of `bounds` (of the documented domain) and one ulp either side of it; in
// the shortest round-trip form, which is also how qbal echoes a value.
inline std::vector<std::string> edge_values(const std::vector<double>& bounds) {
  constexpr double big = std::numeric_limits<double>::max();
  std::vector<double> values{0.0, -0.0, 5e-324, -5e-324, 1e-300, -1e-300, 1e300, -1e300, big, -big};
  for (const double b : bounds) {
    values.push_back(b);
    values.push_back(std::nextafter(b, -big));
    values.push_back(std::nextafter(b, big));
  }
  std::vector<std::string> texts;
  for (const double v : values) texts.push_back(fmt::format("{}", v));
  return texts;
}

// "nan", "inf" or "-inf" as a word of its own, in any case: a non-finite number printed. (Not
// std::regex: GCC 12 under the sanitizers warns falsely inside <regex>, and the build uses -Werror.)
inline bool names_a_non_finite(std::string_view text) {
  std::string lower(text);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const auto word_char = [](char c) { return std::isalpha(static_cast<unsigned char>(c)) != 0 || c == '_'; };
  for (const std::string_view token : {std::string_view("nan"), std::string_view("inf")})
    for (std::size_t at = lower.find(token); at != std::string::npos; at = lower.find(token, at + 1)) {
      const bool starts = at == 0 || !word_char(lower[at - 1]);
      const bool ends = at + token.size() == lower.size() || !word_char(lower[at + token.size()]);
      if (starts && ends) return true;
    }
  return false;
}

}  // namespace edge_values

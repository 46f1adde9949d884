#include "qbal/number_text.hpp"

#include <charconv>
#include <cmath>

#include "qbal/units.hpp"

namespace qbal {
std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

std::optional<double> parse_finite_number(std::string_view text) {
  std::string_view digits = trim(text);
  // from_chars takes no '+'; "+-1" must stay an error.
  if (digits.size() > 1 && digits[0] == '+' && digits[1] != '-') digits.remove_prefix(1);
  double value = 0.0;
  const char* end = digits.data() + digits.size();
  const auto [ptr, ec] = std::from_chars(digits.data(), end, value);
  if (digits.empty() || ec != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::optional<std::uint64_t> parse_unsigned(std::string_view text, std::uint64_t max) {
  std::string_view digits = trim(text);
  if (digits.size() > 1 && digits[0] == '+') digits.remove_prefix(1);
  std::uint64_t value = 0;
  const char* end = digits.data() + digits.size();
  // from_chars takes no sign for unsigned types: "-1" and "+-1" stop at their first character.
  const auto [ptr, ec] = std::from_chars(digits.data(), end, value);
  if (digits.empty() || ec != std::errc() || ptr != end || value > max) return std::nullopt;
  return value;
}

std::optional<std::pair<double, double>> parse_number_range(std::string_view text) {
  const auto colon = text.find(':');
  if (colon == std::string_view::npos || text.find(':', colon + 1) != std::string_view::npos) return std::nullopt;
  const std::optional<double> lo = parse_finite_number(text.substr(0, colon));
  const std::optional<double> hi = parse_finite_number(text.substr(colon + 1));
  if (!lo || !hi) return std::nullopt;
  return std::pair{*lo, *hi};
}

std::optional<std::pair<double, double>> parse_number_or_range(std::string_view text) {
  if (text.find(':') != std::string_view::npos) return parse_number_range(text);
  const std::optional<double> x = parse_finite_number(text);
  if (!x) return std::nullopt;
  return std::pair{*x, *x};
}

double degrees_shown(double rad) {
  const double deg = units::rad_to_deg(rad);
  char text[32];
  const auto printed = std::to_chars(text, text + sizeof text, deg, std::chars_format::general, 15);
  double rounded = deg;
  std::from_chars(text, printed.ptr, rounded);
  return without_negative_zero(std::isfinite(rounded) ? rounded : deg);
}

}  // namespace qbal

#include "qbal/errors.hpp"

#include <fmt/format.h>

namespace qbal {

std::string format_number(double value) { return fmt::format("{}", value); }

namespace {
// The length of the well-formed UTF-8 sequence of two to four bytes at the start of `text`; 0 if none.
std::size_t utf8_sequence(std::string_view text) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char lead = byte(0);
  const std::size_t length = lead >= 0xF0 && lead <= 0xF4 ? 4 : lead >= 0xE0 ? 3 : lead >= 0xC2 && lead <= 0xDF ? 2 : 0;
  if (length == 0 || text.size() < length) return 0;
  for (std::size_t k = 1; k < length; ++k)
    if ((byte(k) & 0xC0) != 0x80) return 0;
  // Overlong forms, UTF-16 surrogates and code points past U+10FFFF.
  if ((lead == 0xE0 && byte(1) < 0xA0) || (lead == 0xED && byte(1) >= 0xA0) || (lead == 0xF0 && byte(1) < 0x90) ||
      (lead == 0xF4 && byte(1) >= 0x90))
    return 0;
  return length;
}
}  // namespace

std::string shown_as_typed(std::string_view text) {
  std::string out;
  std::size_t k = 0;
  while (k < text.size() && out.size() < max_shown) {
    const auto c = static_cast<unsigned char>(text[k]);
    if (c >= 0x20 && c < 0x7F) {
      out += static_cast<char>(c);
      ++k;
    } else if (const std::size_t n = c >= 0x80 ? utf8_sequence(text.substr(k)) : 0; n > 0) {
      out.append(text.substr(k, n));
      k += n;
    } else {
      out += fmt::format("\\x{:02X}", c);
      ++k;
    }
  }
  if (k < text.size()) out += fmt::format("... ({} bytes in all)", text.size());
  return out;
}

InputError::InputError(std::string field, std::string value, std::string allowed)
    : std::invalid_argument(
          fmt::format("{} = {} is not allowed: {}", shown_as_typed(field),
                      value.empty() ? "(empty)" : shown_as_typed(value), allowed)),
      field_(std::move(field)),
      value_(std::move(value)),
      allowed_(std::move(allowed)) {}

InputError::InputError(std::string field, double value, std::string allowed)
    : InputError(std::move(field), format_number(value), std::move(allowed)) {}

}  // namespace qbal

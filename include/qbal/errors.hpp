#pragma once
// Typed errors. Bad input is reported with the field, the offending value and what is allowed,
// so that a user can correct it without reading the source.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace qbal {

// How every message shows a text the user wrote: control bytes, DEL and bytes that are not UTF-8
// escaped as \xNN (so that a NUL no longer cuts the message short and binary input stays off the
// terminal), and past `max_shown` characters of that, cut, with the length of the whole, e.g.
// "abc... (1048576 bytes in all)" (so that a 1 MB field makes a line, not a megabyte).
inline constexpr std::size_t max_shown = 200;
std::string shown_as_typed(std::string_view text);

// Thrown for input outside the domain of the laws (non-finite numbers, e >= 1, perigee under
// the Earth's surface, an unknown law-set name, ...). Never thrown for a singular but valid
// orbit: those are reported as a ChargeStatus instead.
// The message shows `value` through shown_as_typed(), an empty one as "(empty)" (so that
// "--hold = (empty)" reads as what was typed); value() is the text as given.
class InputError : public std::invalid_argument {
 public:
  InputError(std::string field, std::string value, std::string allowed);
  InputError(std::string field, double value, std::string allowed);

  const std::string& field() const noexcept { return field_; }
  const std::string& value() const noexcept { return value_; }
  const std::string& allowed() const noexcept { return allowed_; }

 private:
  std::string field_;
  std::string value_;
  std::string allowed_;
};

// Thrown when an internal invariant breaks (a law returned a non-finite number for valid input,
// a solver stopped in an impossible state). A bug report, not a user mistake.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

// Formats a double the way every message in qbal shows numbers: shortest round-trip form.
std::string format_number(double value);

}  // namespace qbal

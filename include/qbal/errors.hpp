#pragma once
// Typed errors. Bad input is reported with the field, the offending value and what is allowed,
// so that a user can correct it without reading the source.
#include <stdexcept>
#include <string>

namespace qbal {

// Thrown for input outside the domain of the laws (non-finite numbers, e >= 1, perigee under
// the Earth's surface, an unknown law-set name, ...). Never thrown for a singular but valid
// orbit: those are reported as a ChargeStatus instead.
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

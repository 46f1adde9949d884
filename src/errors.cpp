#include "qbal/errors.hpp"

#include <fmt/format.h>

namespace qbal {

std::string format_number(double value) { return fmt::format("{}", value); }

InputError::InputError(std::string field, std::string value, std::string allowed)
    : std::invalid_argument(fmt::format("{} = {} is not allowed: {}", field, value, allowed)),
      field_(std::move(field)),
      value_(std::move(value)),
      allowed_(std::move(allowed)) {}

InputError::InputError(std::string field, double value, std::string allowed)
    : InputError(std::move(field), format_number(value), std::move(allowed)) {}

}  // namespace qbal

#include "typed_option.hpp"

#include <fmt/format.h>

#include "qbal/errors.hpp"
#include "qbal/number_text.hpp"

namespace qbal::cli {

CLI::Validator integer_in(const std::string& flag, std::uint64_t lo, std::uint64_t hi, const std::string& meaning) {
  const std::string allowed = fmt::format("a whole number from {} to {}{}", lo, hi, meaning);
  // Thrown rather than returned: CLI11 would prefix its own wording, and main.cpp reports an
  // InputError as every other front's (field = value is not allowed: ...).
  return CLI::Validator(
      [flag, lo, hi, allowed](std::string& text) -> std::string {
        const auto value = parse_unsigned(text, hi);
        if (!value || *value < lo) throw InputError(flag, text, allowed);
        return {};
      },
      fmt::format("{}..{}", lo, hi));
}

CLI::Option* add_number_option(CLI::App& cmd, const std::string& flag, double& target, const std::string& description,
                               std::string_view allowed) {
  return cmd
      .add_option_function<std::string>(
          flag,
          [flag, &target, allowed = std::string(allowed)](const std::string& text) {
            const auto value = parse_finite_number(text);
            if (!value) throw InputError(flag, text, allowed);
            target = *value;
          },
          description)
      ->type_name("FLOAT");
}

}  // namespace qbal::cli

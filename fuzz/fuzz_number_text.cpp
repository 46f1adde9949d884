// libFuzzer target: the one parser of numbers and LO:HI ranges that every front uses. The
// contract under test: a parse yields finite numbers or nothing, never throws, and a number
// printed back in shortest round-trip form parses to the same double.
#include <fmt/format.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "qbal/number_text.hpp"

namespace {
void require_round_trip(double value) {
  if (!std::isfinite(value)) std::abort();
  const std::string printed = fmt::format("{}", value);
  const auto again = qbal::parse_finite_number(printed);
  if (!again || *again != value) std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  if (const auto number = qbal::parse_finite_number(text)) require_round_trip(*number);
  if (const auto range = qbal::parse_number_range(text)) {
    require_round_trip(range->first);
    require_round_trip(range->second);
  }
  if (const auto span = qbal::parse_number_or_range(text)) {
    require_round_trip(span->first);
    require_round_trip(span->second);
  }
  return 0;
}

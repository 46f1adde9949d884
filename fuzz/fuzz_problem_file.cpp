// libFuzzer target: the problem-file reader on arbitrary bytes. The contract under test: every
// input either loads into a Problem whose ranges are finite and ordered, or is refused with an
// InputError (ProblemFileError). Any other exception escapes, terminates, and libFuzzer reports it
// as a crash; the sanitizers report memory and undefined-behaviour faults.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "qbal/errors.hpp"
#include "qbal/problem.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const qbal::Problem problem = qbal::parse_problem(text, "<fuzz>");
    for (const qbal::ElementRange& range : problem.orbit)
      if (!std::isfinite(range.lo) || !std::isfinite(range.hi) || range.lo > range.hi) std::abort();
    if (!(problem.constraints.q_max_C_kg > 0.0) || !std::isfinite(problem.constraints.q_max_C_kg)) std::abort();
  } catch (const qbal::InputError&) {
    // Refused with a message that names the key: the contract.
  }
  return 0;
}

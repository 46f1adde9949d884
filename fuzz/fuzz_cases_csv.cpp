// libFuzzer target: the batch cases-file reader (batch_cases.hpp) on arbitrary bytes, in both
// modes. The contract under test: read_cases either splits the file or refuses it with an
// InputError; read_case never throws, and a row it takes has finite values, an ordered window and
// (optimize mode) a problem with finite, ordered ranges. Any other exception escapes, terminates,
// and libFuzzer reports it as a crash; the sanitizers report memory and undefined-behaviour faults.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "qbal/batch_cases.hpp"
#include "qbal/errors.hpp"

namespace {
void check_row(const qbal::CaseRead& row, qbal::BatchMode mode) {
  if (!row.error.empty()) return;
  for (std::size_t k = 0; k < qbal::element_count; ++k)
    if (!std::isfinite(row.values.lo[k]) || !std::isfinite(row.values.hi[k]) || row.values.lo[k] > row.values.hi[k])
      std::abort();
  if (!std::isfinite(row.values.theta_lo_deg) || !std::isfinite(row.values.theta_hi_deg)) std::abort();
  if (mode == qbal::BatchMode::optimize) {
    if (!row.problem) std::abort();
    for (const qbal::ElementRange& range : row.problem->orbit)
      if (!std::isfinite(range.lo) || !std::isfinite(range.hi) || range.lo > range.hi) std::abort();
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  for (const qbal::BatchMode mode : {qbal::BatchMode::evaluate, qbal::BatchMode::optimize}) {
    try {
      const qbal::CasesFile cases = qbal::read_cases(text, "<fuzz>", mode);
      for (const qbal::CaseLine& line : cases.rows)
        check_row(qbal::read_case(cases.layout, mode, line, qbal::EvaluationRequest{}, qbal::OptimizeDefaults{}), mode);
    } catch (const qbal::InputError&) {
      // A file-level refusal naming the source and the header line: the contract.
    }
  }
  return 0;
}

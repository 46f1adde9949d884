// Rows per second of the batch library (batch.hpp) on a generated cases file: reading the file's
// lines, and parsing + evaluating + formatting results.csv on 1 and 2 threads, with the summary
// the report needs. The end-to-end target, 1,000,000 rows in under 5 s on 2 cores including the
// file I/O, is shown by scripts/time_batch.sh; this shows where the time goes.
//
//   build/<dir>/bench/bench_batch --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <cstdint>
#include <fmt/format.h>
#include <random>
#include <string>

#include "qbal/batch.hpp"

namespace {

constexpr std::uint64_t seed = 42;
constexpr std::size_t row_count = 200000;

// The same mix as scripts/time_batch.sh: LEO to GSO, perigee at least 100 km up, 1% malformed.
const std::string& cases_text() {
  static const std::string text = [] {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::string out = "a_km,e,i_deg,h_deg,g_deg\n";
    for (std::size_t k = 0; k < row_count; ++k) {
      const double a = 6878.0 + 35300.0 * unit(rng);
      const double e = unit(rng) * (1.0 - 6478.137 / a);
      const double i = 0.5 + 179.0 * unit(rng), h = 360.0 * unit(rng), g = 360.0 * unit(rng);
      if (k % 100 == 17) out += fmt::format("{:.3f},{:.6f},{:.3f},{:.3f},{:.3f}\n", a, 1.0 + e, i, h, g);
      else out += fmt::format("{:.3f},{:.6f},{:.3f},{:.3f},{:.3f}\n", a, e, i, h, g);
    }
    return out;
  }();
  return text;
}

qbal::BatchOptions full_year(unsigned threads) {
  qbal::BatchOptions options;
  options.defaults.window = qbal::SunWindow::full_year();
  options.threads = threads;
  return options;
}

void BM_ReadCases(benchmark::State& state) {
  const std::string& text = cases_text();
  for (auto _ : state) {
    const qbal::CasesFile cases = qbal::read_cases(text, "bench.csv");
    benchmark::DoNotOptimize(cases.rows.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(row_count));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(text.size()));
}
BENCHMARK(BM_ReadCases)->Unit(benchmark::kMillisecond);

// What `qbal batch` does between reading the file and writing it: every row parsed, evaluated and
// formatted, every block summarized; the CSV bytes are counted instead of written.
void BM_RunBatch(benchmark::State& state) {
  const qbal::CasesFile cases = qbal::read_cases(cases_text(), "bench.csv");
  const qbal::BatchOptions options = full_year(static_cast<unsigned>(state.range(0)));
  std::size_t csv_bytes = 0;
  for (auto _ : state) {
    qbal::BatchSummary summary(20, 1000);
    csv_bytes = 0;
    qbal::run_batch(cases, options, [&](const qbal::BatchBlock& block) {
      for (const std::string& chunk : block.csv) csv_bytes += chunk.size();
      summary.add(block.rows);
    });
    benchmark::DoNotOptimize(summary.feasible());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(row_count));
  state.counters["csv_bytes_per_row"] = static_cast<double>(csv_bytes) / static_cast<double>(row_count);
}
BENCHMARK(BM_RunBatch)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// One row alone: parse + qbal::evaluate, no formatting.
void BM_EvaluateCase(benchmark::State& state) {
  const qbal::CasesFile cases = qbal::read_cases(cases_text(), "bench.csv");
  const qbal::BatchOptions options = full_year(1);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(qbal::evaluate_case(cases.layout, cases.rows[k], options));
    k = k + 1 == cases.rows.size() ? 0 : k + 1;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EvaluateCase);

}  // namespace

BENCHMARK_MAIN();

// Wall time of the `auto` solve of the LEO least-peak problem (problems/leo_least_peak.toml), the
// whole optimize() call: sampling, polishing, the exact re-check and the quadrature verification.
// Target: under 20 ms median on the 2-core machine. The counter law_evaluations is the number of
// law-set evaluations one solve makes.
//
//   build/<dir>/bench/bench_optimize --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <filesystem>

#include "qbal/optimizer.hpp"
#include "qbal/problem.hpp"

namespace {

// The problem file beside this source: bench/../problems.
const qbal::Problem& leo_least_peak() {
  static const qbal::Problem problem = qbal::load_problem(
      std::filesystem::path(__FILE__).parent_path().parent_path() / "problems" / "leo_least_peak.toml");
  return problem;
}

void auto_solve_leo_least_peak(benchmark::State& state) {
  const qbal::Problem& problem = leo_least_peak();
  qbal::OptimizeOptions options;
  options.pipeline = qbal::parse_pipeline("auto");
  qbal::Summary summary;
  for (auto _ : state) {
    summary = qbal::optimize(problem, options);
    benchmark::DoNotOptimize(summary);
  }
  if (!summary.usable) state.SkipWithError(summary.message.c_str());
  state.counters["law_evaluations"] = static_cast<double>(summary.evaluations);
  state.counters["least_peak_C_kg"] = summary.objective_value.q_C_kg.value_or(0.0);
}

BENCHMARK(auto_solve_leo_least_peak)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

// Wall time of the `auto` solve of two LEO problems, the whole optimize() call: sampling,
// polishing, the exact re-check and (for the balance laws) the quadrature verification.
//  - problems/leo_least_peak.toml, the larger of the constant charges q_h, q_g: target under 20 ms
//    median on the 2-core machine;
//  - problems/leo_hold_node_perigee.toml, the switched history holding h and g over a year:
//    target 200 ms median.
// The counter law_evaluations is the number of law-set (or charge-profile) evaluations one solve
// makes.
//
//   build/<dir>/bench/bench_optimize --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <filesystem>

#include "qbal/optimizer.hpp"
#include "qbal/problem.hpp"

namespace {

// A bundled problem file, problems/NAME of the source tree.
qbal::Problem bundled_problem(const char* name) {
  return qbal::load_problem(std::filesystem::path(QBAL_SOURCE_DIR) / "problems" / name);
}

void auto_solve(benchmark::State& state, const qbal::Problem& problem) {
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

void auto_solve_leo_least_peak(benchmark::State& state) {
  static const qbal::Problem problem = bundled_problem("leo_least_peak.toml");
  auto_solve(state, problem);
}
void auto_solve_leo_hold_node_perigee(benchmark::State& state) {
  static const qbal::Problem problem = bundled_problem("leo_hold_node_perigee.toml");
  auto_solve(state, problem);
}

BENCHMARK(auto_solve_leo_least_peak)->Unit(benchmark::kMillisecond);
BENCHMARK(auto_solve_leo_hold_node_perigee)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

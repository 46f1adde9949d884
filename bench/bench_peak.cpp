// Evaluations per second of the secular peak: secular_rates + peak_charges (max |q_h| and |q_g|
// over a window of sun longitude) on random precomputed orbits, every element varying from one
// evaluation to the next so that no trigonometry is shared, one orbit at a time (secular_peak/*)
// and through the batch path (batch_secular_peak/*, batch_peak.hpp), on one core and on all of
// them. Target: >= 5e7 evaluations/s on 2 cores (items_per_second of the threads:2 rows on a
// 2-core machine; each row sums all its threads over wall-clock time).
//
//   build/<dir>/bench/bench_peak --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <thread>
#include <vector>

#include "qbal/balance.hpp"
#include "qbal/batch_peak.hpp"
#include "qbal/law_set.hpp"
#include "support/random_orbits.hpp"

namespace {

constexpr std::uint64_t seed = 42;
constexpr std::size_t orbit_count = 1 << 14;  // 16384 orbits, ~650 kB: stays in L2, not in registers

struct Case {
  qbal::Orbit orbit;
  qbal::SunWindow window;
};

// The orbits of tests/support/random_orbits.hpp, each with a partial window
// of 1..179 deg at a random start (the full-year benchmark ignores them).
std::vector<Case> random_cases(std::uint64_t case_seed) {
  const qbal::Environment env;
  std::mt19937_64 rng(case_seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Case> out;
  while (out.size() < orbit_count) {
    const qbal::Orbit o = qbal::test_support::random_orbit(rng, env);
    const double lo = qbal::units::two_pi * unit(rng);
    out.push_back({o, {lo, lo + qbal::units::deg_to_rad(1.0 + 178.0 * unit(rng))}});
  }
  return out;
}

const std::vector<Case>& cases() {
  static const std::vector<Case> table = random_cases(seed);
  return table;
}

template <bool full_year>
void BM_SecularPeak(benchmark::State& state) {
  const qbal::Environment env;
  const std::vector<Case>& table = cases();
  // Each thread starts at its own place in the table.
  std::size_t k = (static_cast<std::size_t>(state.thread_index()) * 7919) % table.size();
  for (auto _ : state) {
    const Case& c = table[k];
    const qbal::AveragedRates rates = qbal::secular_rates(c.orbit, env);
    const qbal::PeakCharges peak = qbal::peak_charges(rates, full_year ? qbal::SunWindow::full_year() : c.window);
    benchmark::DoNotOptimize(peak);
    k = k + 1 == table.size() ? 0 : k + 1;
  }
  state.SetItemsProcessed(state.iterations());
}

// The floor under the secular peak: the four sincos it cannot avoid (i, h, g and the obliquity),
// on the same orbits, so that figures from different machines can be compared.
void BM_FourSincos(benchmark::State& state) {
  const qbal::Environment env;
  const std::vector<Case>& table = cases();
  std::size_t k = (static_cast<std::size_t>(state.thread_index()) * 7919) % table.size();
  for (auto _ : state) {
    const qbal::Orbit& o = table[k].orbit;
    for (const double angle : {o.i_rad, o.h_rad, o.g_rad, env.obliquity_rad}) {
      const double s = std::sin(angle), c = std::cos(angle);
      benchmark::DoNotOptimize(s);
      benchmark::DoNotOptimize(c);
    }
    k = k + 1 == table.size() ? 0 : k + 1;
  }
  state.SetItemsProcessed(state.iterations());
}

// The batch path (batch_peak.hpp) over all orbit_count orbits per iteration. Each thread has its
// own orbits (seeded by seed and its index) and its own output, so threads share nothing. The
// partial window is one 100 deg window for all orbits, as the batch takes one window per call.
template <bool full_year>
void BM_BatchSecularPeak(benchmark::State& state) {
  const qbal::Environment env;
  std::vector<qbal::Orbit> orbits;
  for (const Case& c : random_cases(seed + 1 + static_cast<std::uint64_t>(state.thread_index())))
    orbits.push_back(c.orbit);
  const qbal::SunWindow window = full_year ? qbal::SunWindow::full_year()
                                           : qbal::SunWindow{qbal::units::deg_to_rad(20.0), qbal::units::deg_to_rad(120.0)};
  std::vector<qbal::PeakCharges> out(orbits.size());
  for (auto _ : state) {
    qbal::secular_peak_charges(orbits, env, window, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(orbits.size()));
}

}  // namespace

// One core, then all of them (the threads:N row with N = this machine's hardware threads).
const int all_cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

BENCHMARK(BM_FourSincos)->Name("floor/four_sincos")->Threads(1)->Threads(all_cores)->UseRealTime();
BENCHMARK(BM_SecularPeak<true>)->Name("secular_peak/full_year")->Threads(1)->Threads(all_cores)->UseRealTime();
BENCHMARK(BM_SecularPeak<false>)->Name("secular_peak/partial_window")->Threads(1)->Threads(all_cores)->UseRealTime();
BENCHMARK(BM_BatchSecularPeak<true>)->Name("batch_secular_peak/full_year")->Threads(1)->Threads(all_cores)->UseRealTime();
BENCHMARK(BM_BatchSecularPeak<false>)
    ->Name("batch_secular_peak/partial_window")
    ->Threads(1)
    ->Threads(all_cores)
    ->UseRealTime();

BENCHMARK_MAIN();

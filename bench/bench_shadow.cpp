// Speed of the shadow-aware SRP rates (srp_rates.hpp) and of the shadow peak over a window
// (shadow_peak.hpp), on the seeded random-orbit population of the tests. Targets: one orbit and
// date with the cylindrical shadow <= 1 us; a full-year peak with the shadow <= 20 us.
#include <benchmark/benchmark.h>

#include <random>

#include "qbal/shadow_peak.hpp"
#include "qbal/srp_rates.hpp"
#include "qbal/units.hpp"
#include "support/random_orbits.hpp"

namespace {

const std::vector<qbal::Orbit>& orbits() {
  static const auto population = qbal::test_support::random_orbits(1024, 0xbe5c);
  return population;
}

void rates(benchmark::State& state, qbal::ShadowModel model) {
  const qbal::Environment env;
  std::size_t k = 0;
  for (auto _ : state) {
    const qbal::Orbit& o = orbits()[k % orbits().size()];
    benchmark::DoNotOptimize(qbal::secular_srp_element_rates(o, env, 0.37 * static_cast<double>(k % 17), model));
    ++k;
  }
}
BENCHMARK_CAPTURE(rates, none, qbal::ShadowModel::none);
BENCHMARK_CAPTURE(rates, cylindrical, qbal::ShadowModel::cylindrical);
BENCHMARK_CAPTURE(rates, conical, qbal::ShadowModel::conical);

// The worked point (LEO, eclipsed every orbit) and the random population (LEO to beyond GSO).
void rates_worked_point(benchmark::State& state) {
  const qbal::Environment env;
  const qbal::Orbit o = qbal::orbit_from_km_deg(7100.0, 0.05, 45.0, 40.107, 63.025);
  double th = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(qbal::secular_srp_element_rates(o, env, th, qbal::ShadowModel::cylindrical));
    th += 1e-3;
  }
}
BENCHMARK(rates_worked_point);

void full_year_peak(benchmark::State& state, qbal::ShadowModel model) {
  const qbal::Environment env;
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        qbal::shadow_peak_charges(orbits()[k % orbits().size()], env, qbal::SunWindow::full_year(), model));
    ++k;
  }
}
BENCHMARK_CAPTURE(full_year_peak, cylindrical, qbal::ShadowModel::cylindrical)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(full_year_peak, conical, qbal::ShadowModel::conical)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

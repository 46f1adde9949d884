// The least-peak switched charge history over a full year of sun longitude (charge_profile.hpp,
// peak_charge_profile), holding h and g, one orbit per call on one core: at the worked point
// (worked_point) and cycling through seeded random orbits (random_orbits). Target: at most 20 us
// per orbit (the time column of each row).
//
//   build/<dir>/bench/bench_charge_profile --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "qbal/charge_profile.hpp"
#include "support/random_orbits.hpp"

namespace {

const qbal::HeldSet node_and_perigee{qbal::Element::h, qbal::Element::g};

void worked_point(benchmark::State& state) {
  const qbal::Orbit orbit{7100e3, 0.05, qbal::units::deg_to_rad(45.0), 0.7, 1.1};
  qbal::Environment env;
  env.dipole = qbal::DipolePolarity::paper;
  for (auto _ : state) {
    const auto p = qbal::peak_charge_profile(orbit, env, node_and_perigee, qbal::ChargeFamily::switched,
                                             qbal::SunWindow::full_year());
    benchmark::DoNotOptimize(p.peak_C_kg);
  }
}
BENCHMARK(worked_point)->Unit(benchmark::kMicrosecond);

void random_orbits(benchmark::State& state) {
  const std::vector<qbal::Orbit> orbits = qbal::test_support::random_orbits(256, std::uint64_t{42});
  const qbal::Environment env;
  std::size_t k = 0;
  for (auto _ : state) {
    const auto p = qbal::peak_charge_profile(orbits[k], env, node_and_perigee, qbal::ChargeFamily::switched,
                                             qbal::SunWindow::full_year());
    benchmark::DoNotOptimize(p.peak_C_kg);
    k = (k + 1) % orbits.size();
  }
}
BENCHMARK(random_orbits)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

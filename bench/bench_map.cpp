// A feasibility map of 1000 x 1000 cells (feasible_map.hpp): exact peaks over the sun window, with
// statuses, of every cell of an e x g grid of the paper's LEO case, on every core, judged by the
// larger single-element charge: under the secular laws through the vectorized batch kernel
// (batch_peak.hpp), the paper's laws orbit by orbit. Targets: a map in under 0.5 s on 2 cores,
// and 5e7 cells/s on the batch kernel (docs/performance.md).
// The quadrature law set, and the default objective (the switched charge holding h and g,
// whose peak is a search over the window per cell), are timed on smaller grids for scale.
//
//   build/<dir>/bench/bench_map --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <fmt/format.h>

#include "qbal/feasible_map.hpp"

namespace {

qbal::Problem leo_problem(qbal::LawSet law_set, qbal::SunWindow window, qbal::Objective objective) {
  using qbal::Element;
  qbal::Problem p;
  p.law_set = law_set;
  p.objective = objective;
  p.env.srp_accel_m_s2 = 9.2e-5;
  p.window = window;
  p.range(Element::a) = {7.1e6, 7.1e6};
  p.range(Element::e) = {0.0, 0.1};
  p.range(Element::i) = {qbal::units::deg_to_rad(45.0), qbal::units::deg_to_rad(45.0)};
  p.range(Element::h) = {0.0, qbal::units::two_pi};
  p.range(Element::g) = {0.0, qbal::units::two_pi};
  return p;
}

// Arguments: cells per axis, law set, threads (0: all), window (0: full year, 1: 90 deg), objective
// (0: larger single-element charge, 1: switched h+g).
void BM_FeasibleMap(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto law_set = static_cast<qbal::LawSet>(state.range(1));
  const qbal::SunWindow window =
      state.range(3) == 0 ? qbal::SunWindow::full_year() : qbal::SunWindow{0.3, 0.3 + qbal::units::pi / 2.0};
  const qbal::Objective objective = state.range(4) == 0 ? qbal::Objective::larger_single_element()
                                                         : qbal::Objective::switched({qbal::Element::h, qbal::Element::g});
  const qbal::Problem problem = leo_problem(law_set, window, objective);
  const qbal::MapAxis x{qbal::Element::e, problem.range(qbal::Element::e), n};
  const qbal::MapAxis y{qbal::Element::g, problem.range(qbal::Element::g), n};
  qbal::MapOptions options;
  options.threads = static_cast<unsigned>(state.range(2));
  std::size_t feasible = 0;
  for (auto _ : state) {
    const qbal::FeasibleMap map = qbal::feasible_map(problem, x, y, options);
    feasible = static_cast<std::size_t>(map.cells[n * n / 2].feasible);
    benchmark::DoNotOptimize(feasible);
  }
  state.SetLabel(fmt::format("{}, {}", qbal::to_string(law_set), qbal::objective_key(objective)));
  state.counters["cells/s"] = benchmark::Counter(static_cast<double>(n * n), benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

constexpr auto secular = static_cast<int>(qbal::LawSet::secular);
constexpr auto paper = static_cast<int>(qbal::LawSet::paper);
constexpr auto quadrature = static_cast<int>(qbal::LawSet::quadrature);

BENCHMARK(BM_FeasibleMap)
    ->ArgNames({"n", "law", "threads", "window", "objective"})
    ->Args({1000, secular, 0, 0, 0})
    ->Args({1000, secular, 0, 1, 0})
    ->Args({1000, secular, 1, 0, 0})
    ->Args({1000, paper, 0, 0, 0})
    ->Args({100, quadrature, 0, 0, 0})
    ->Args({100, secular, 0, 0, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();

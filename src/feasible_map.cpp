#include "qbal/feasible_map.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numeric>
#include <span>
#include <vector>

#include "large_pages.hpp"
#include "qbal/balance.hpp"
#include "qbal/batch_peak.hpp"
#include "qbal/cores.hpp"
#include "qbal/errors.hpp"
#include "qbal/law_set.hpp"
#include "worker_threads.hpp"

namespace qbal {

std::string_view to_string(PointStatus status) {
  switch (status) {
    case PointStatus::ok: return "ok";
    case PointStatus::circular_orbit: return "circular_orbit";
    case PointStatus::equatorial_orbit: return "equatorial_orbit";
    case PointStatus::no_authority: return "no_authority";
    case PointStatus::dependent_rates: return "dependent_rates";
    case PointStatus::uncertified: return "uncertified";
    case PointStatus::perigee_too_low: return "perigee_too_low";
  }
  throw InternalError("unknown PointStatus value");
}

namespace {

PointStatus point_status(ChargeStatus status) {
  switch (status) {
    case ChargeStatus::ok: return PointStatus::ok;
    case ChargeStatus::circular_orbit: return PointStatus::circular_orbit;
    case ChargeStatus::equatorial_orbit: return PointStatus::equatorial_orbit;
    case ChargeStatus::no_authority: return PointStatus::no_authority;
    case ChargeStatus::dependent_rates: return PointStatus::dependent_rates;
    case ChargeStatus::uncertified: return PointStatus::uncertified;
  }
  throw InternalError("unknown ChargeStatus value");
}

}  // namespace

double perigee_shortfall(const Problem& problem, const Orbit& orbit) {
  // Relative, so that it compares with the charge margin (a ratio) in PointFeasibility::margin.
  const double floor_m = perigee_radius_min_m(problem);
  return (floor_m - orbit.a_m * (1.0 - orbit.e)) / floor_m;
}

namespace {

// Sets the axis's element of `point` to the axis's k-th value.
void place_on_axis(std::array<double, element_count>& point, const MapAxis& axis, std::size_t k) {
  point[static_cast<std::size_t>(axis.element)] = axis.value(k);
}

bool through_the_earth(const Orbit& orbit, const Environment& env) {
  return orbit.a_m * (1.0 - orbit.e) < env.earth_radius_m;
}

PointFeasibility below_the_surface(const Problem& problem, const Orbit& orbit) {
  // The laws are not defined for an orbit through the Earth (validate() refuses it).
  PointFeasibility out;
  out.status = PointStatus::perigee_too_low;
  out.margin = perigee_shortfall(problem, orbit);
  return out;
}

// Writes every field of `out` in place: a map of a million cells stalls on copying returned ones.
void set_feasibility(const Problem& problem, const Orbit& orbit, const PeakBalancingCharges& peak,
                     const Charge& objective, PointFeasibility& out) {
  const double shortfall = perigee_shortfall(problem, orbit);
  out.peak_q_h_C_kg = peak.q_h.q_C_kg;
  out.peak_q_g_C_kg = peak.q_g.q_C_kg;
  out.peak_q_C_kg = peak.q.q_C_kg;
  out.objective_peak_C_kg = objective.q_C_kg;
  const double charge_margin = objective.q_C_kg ? *objective.q_C_kg / problem.constraints.q_max_C_kg - 1.0
                                                : std::numeric_limits<double>::infinity();
  out.margin = std::max(charge_margin, shortfall);
  out.status = shortfall > 0.0 ? PointStatus::perigee_too_low : point_status(objective.status);
  out.feasible = out.margin <= 0.0;
}

// Where every cell's objective is a balance law's charge under the secular laws, a map row goes
// through the vectorized kernel (batch_peak.hpp) instead of orbit by orbit.
bool on_the_batch_kernel(const Problem& problem) {
  return problem.law_set == LawSet::secular && objective_on_balance_laws(problem.objective, problem.shadow);
}

// What a thread keeps from one map row on the kernel to the next.
struct KernelRowScratch {
  std::vector<Orbit> orbits;
  std::vector<std::size_t> columns;
  std::vector<PeakBalancingCharges> peaks;
};

// Row iy of a map through the kernel, with the x axis's values computed once for every row.
// Orbits through the Earth are left out of it: the kernel wants valid orbits, and those cells
// need no law.
void kernel_row(const Problem& problem, const std::array<double, element_count>& reference, const MapAxis& x,
                std::span<const double> x_values, const MapAxis& y, std::size_t iy, PointFeasibility* row,
                KernelRowScratch& scratch) {
  std::array<double, element_count> point = reference;
  place_on_axis(point, y, iy);
  const Orbit base = orbit_at(point);
  double Orbit::*const varied = orbit_member(x.element);
  scratch.orbits.clear();
  scratch.columns.clear();
  for (std::size_t ix = 0; ix < x.count; ++ix) {
    // Each cell's orbit is written in place and then read field by field: built in an array and
    // copied whole, it stalled on store forwarding (a wide load of a narrow store just made) for
    // about a quarter of the map's time.
    Orbit& orbit = scratch.orbits.emplace_back(base);
    orbit.*varied = x_values[ix];
    if (through_the_earth(orbit, problem.env)) {
      row[ix] = below_the_surface(problem, orbit);
      scratch.orbits.pop_back();
    } else {
      scratch.columns.push_back(ix);
    }
  }
  scratch.peaks.resize(scratch.orbits.size());
  secular_peak_balancing_charges(scratch.orbits, problem.env, problem.window, scratch.peaks);
  for (std::size_t k = 0; k < scratch.orbits.size(); ++k)
    set_feasibility(problem, scratch.orbits[k], scratch.peaks[k], objective_charge(scratch.peaks[k], problem.objective),
                    row[scratch.columns[k]]);
}

}  // namespace

PointFeasibility point_feasibility(const Problem& problem, const Orbit& orbit) {
  if (through_the_earth(orbit, problem.env)) return below_the_surface(problem, orbit);
  const AveragedRates rates = averaged_rates(problem.law_set, orbit, problem.env);
  const PeakBalancingCharges peak = peak_balancing_charges(rates, orbit, problem.env, problem.window);
  const Charge objective = objective_on_balance_laws(problem.objective, problem.shadow)
                               ? objective_charge(peak, problem.objective)
                               : objective_peak(problem.objective, problem.law_set, problem.shadow, orbit,
                                                problem.env, problem.window)
                                     .charge;
  PointFeasibility out;
  set_feasibility(problem, orbit, peak, objective, out);
  return out;
}

std::array<double, element_count> reference_point(const Problem& problem) {
  std::array<double, element_count> x{};
  for (std::size_t k = 0; k < element_count; ++k) x[k] = std::midpoint(problem.orbit[k].lo, problem.orbit[k].hi);
  return x;
}

double MapAxis::value(std::size_t k) const {
  // lerp is exact at both ends, so the grid reaches range.hi exactly.
  return std::lerp(range.lo, range.hi, static_cast<double>(k) / static_cast<double>(count - 1));
}

void validate(const MapAxis& axis, std::string_view field) {
  const std::string name(field);
  const auto shown = [&] {
    return fmt::format("{}:{}", to_edge_units(axis.element, axis.range.lo), to_edge_units(axis.element, axis.range.hi));
  };
  if (axis.count < 2) throw InputError(name, fmt::format("{} points", axis.count), "at least 2 points per axis");
  if (!std::isfinite(axis.range.lo) || !std::isfinite(axis.range.hi) || !(axis.range.lo < axis.range.hi))
    throw InputError(name, shown(),
                     fmt::format("a range LO:HI of {} with LO < HI; an element fixed in the problem needs an "
                                 "explicit range to be an axis",
                                 element_key(axis.element)));
  try {
    validate_element(axis.element, axis.range.lo, axis.range.hi);
  } catch (const InputError& e) {
    throw InputError(name, shown(), e.allowed());  // the axis the user named
  }
}

std::array<double, element_count> map_cell_point(const std::array<double, element_count>& reference, const MapAxis& x,
                                                 std::size_t ix, const MapAxis& y, std::size_t iy) {
  std::array<double, element_count> point = reference;
  place_on_axis(point, x, ix);
  place_on_axis(point, y, iy);
  return point;
}

FeasibleMap feasible_map(const Problem& problem, const MapAxis& x, const MapAxis& y, const MapOptions& options) {
  validate(x, "x");
  validate(y, "y");
  if (x.element == y.element)
    throw InputError("y", std::string(element_key(y.element)), "an element other than the x axis's");
  validate(problem);

  FeasibleMap map{x, y, reference_point(problem), {}};
  const std::size_t workers = thread_count(options.threads, y.count);
  // Large pages before the first touch: a million cells fill 80 MB of fresh memory.
  const std::size_t cells = x.count * y.count;
  map.cells.reserve(cells);
  prefer_large_pages(map.cells.data(), cells * sizeof(PointFeasibility));
  map.cells.resize(cells);
  const bool batch_kernel = !options.evaluate_cell && on_the_batch_kernel(problem);
  std::vector<double> x_values;
  if (batch_kernel)
    for (std::size_t ix = 0; ix < x.count; ++ix) x_values.push_back(x.value(ix));
  const auto evaluate_row = [&](std::size_t iy, KernelRowScratch& scratch) {
    PointFeasibility* row = map.cells.data() + iy * x.count;
    if (batch_kernel) {
      kernel_row(problem, map.reference, x, x_values, y, iy, row, scratch);
    } else {
      for (std::size_t ix = 0; ix < x.count; ++ix) {
        const std::array<double, element_count> point = map_cell_point(map.reference, x, ix, y, iy);
        row[ix] = options.evaluate_cell ? options.evaluate_cell(iy * x.count + ix, point)
                                        : point_feasibility(problem, orbit_at(point));
      }
    }
    if (options.on_cells_done) options.on_cells_done(x.count);
  };

  // Rows are dealt round-robin: neighbouring rows cost about the same, so this balances the load
  // without any shared counter, and each cell is written by exactly one thread.
  on_worker_threads(workers, [&](std::size_t first, const std::atomic<bool>& failed) {
    KernelRowScratch scratch;
    for (std::size_t iy = first; iy < y.count && !failed.load(std::memory_order_relaxed); iy += workers)
      evaluate_row(iy, scratch);
  });
  return map;
}

}  // namespace qbal

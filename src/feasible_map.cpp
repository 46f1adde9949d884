#include "qbal/feasible_map.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numeric>
#include <thread>

#include "large_pages.hpp"
#include "qbal/balance.hpp"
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

PointFeasibility point_feasibility(const Problem& problem, const Orbit& orbit) {
  const Environment& env = problem.env;
  const double shortfall = perigee_shortfall(problem, orbit);
  PointFeasibility out;
  if (orbit.a_m * (1.0 - orbit.e) < env.earth_radius_m) {
    // The laws are not defined for an orbit through the Earth (validate() refuses it).
    out.status = PointStatus::perigee_too_low;
    out.margin = shortfall;
    return out;
  }
  const AveragedRates rates = averaged_rates(problem.law_set, orbit, env);
  const PeakBalancingCharges peak = peak_balancing_charges(rates, orbit, env, problem.window);
  out.peak_q_h_C_kg = peak.q_h.q_C_kg;
  out.peak_q_g_C_kg = peak.q_g.q_C_kg;
  out.peak_q_C_kg = peak.q.q_C_kg;
  const Charge objective = objective_on_balance_laws(problem.objective, problem.shadow)
                               ? objective_charge(peak, problem.objective)
                               : objective_peak(problem.objective, problem.law_set, problem.shadow, orbit, env,
                                                problem.window)
                                     .charge;
  out.objective_peak_C_kg = objective.q_C_kg;
  const double charge_margin = objective.q_C_kg ? *objective.q_C_kg / problem.constraints.q_max_C_kg - 1.0
                                                : std::numeric_limits<double>::infinity();
  out.margin = std::max(charge_margin, shortfall);
  out.status = shortfall > 0.0 ? PointStatus::perigee_too_low : point_status(objective.status);
  out.feasible = out.margin <= 0.0;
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
  point[static_cast<std::size_t>(x.element)] = x.value(ix);
  point[static_cast<std::size_t>(y.element)] = y.value(iy);
  return point;
}

FeasibleMap feasible_map(const Problem& problem, const MapAxis& x, const MapAxis& y, const MapOptions& options) {
  validate(x, "x");
  validate(y, "y");
  if (x.element == y.element)
    throw InputError("y", std::string(element_key(y.element)), "an element other than the x axis's");
  validate(problem);

  FeasibleMap map{x, y, reference_point(problem), {}};
  // Large pages before the first touch: a million cells fill about 90 MB of fresh memory.
  map.cells.reserve(x.count * y.count);
  prefer_large_pages(map.cells.data(), map.cells.capacity() * sizeof(PointFeasibility));
  map.cells.resize(x.count * y.count);
  const auto evaluate_row = [&](std::size_t iy) {
    for (std::size_t ix = 0; ix < x.count; ++ix) {
      const std::array<double, element_count> point = map_cell_point(map.reference, x, ix, y, iy);
      const std::size_t cell = iy * x.count + ix;
      map.cells[cell] =
          options.evaluate_cell ? options.evaluate_cell(cell, point) : point_feasibility(problem, orbit_at(point));
    }
    if (options.on_cells_done) options.on_cells_done(x.count);
  };

  const unsigned hardware = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t workers = std::min<std::size_t>(options.threads == 0 ? hardware : options.threads, y.count);
  // Rows are dealt round-robin: neighbouring rows cost about the same, so this balances the load
  // without any shared counter, and each cell is written by exactly one thread.
  on_worker_threads(workers, [&](std::size_t first, const std::atomic<bool>& failed) {
    for (std::size_t iy = first; iy < y.count && !failed.load(std::memory_order_relaxed); iy += workers)
      evaluate_row(iy);
  });
  return map;
}

}  // namespace qbal

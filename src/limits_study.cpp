#include "qbal/limits_study.hpp"

#include <algorithm>
#include <boost/math/distributions/binomial.hpp>
#include <boost/random/mersenne_twister.hpp>
#include <boost/random/uniform_01.hpp>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <fmt/format.h>
#include <limits>
#include <mutex>

#include "farm_encoding.hpp"
#include "qbal/cores.hpp"
#include "qbal/errors.hpp"
#include "worker_threads.hpp"

namespace qbal {

std::vector<double> ValueSweep::values() const {
  std::vector<double> out(steps);
  for (std::size_t k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) / static_cast<double>(steps - 1);
    out[k] = log_spacing ? std::exp(std::lerp(std::log(lo), std::log(hi), t)) : std::lerp(lo, hi, t);
  }
  // exp(log(x)) need not return x: the ends are the values the user asked for.
  out.front() = lo;
  out.back() = hi;
  return out;
}

void validate(const ValueSweep& sweep, std::string_view field) {
  const std::string name(field);
  const std::string shown = fmt::format("{}:{}", format_number(sweep.lo), format_number(sweep.hi));
  if (sweep.steps < 2) throw InputError(name, fmt::format("{} steps", sweep.steps), "at least 2 steps (both ends included)");
  if (!std::isfinite(sweep.lo) || !std::isfinite(sweep.hi) || !(sweep.lo < sweep.hi))
    throw InputError(name, shown, "a range LO:HI of finite numbers with LO < HI");
  if (sweep.log_spacing && !(sweep.lo > 0.0))
    throw InputError(name, shown, "LO > 0 for log spacing");
}

FractionEstimate estimate_fraction(std::size_t feasible, std::size_t samples) {
  if (samples == 0) throw InputError("samples", "0", "at least 1 sample");
  if (feasible > samples)
    throw InputError("feasible", std::to_string(feasible), fmt::format("at most the {} samples", samples));
  FractionEstimate out;
  out.feasible = feasible;
  out.samples = samples;
  const double n = static_cast<double>(samples);
  out.fraction = static_cast<double>(feasible) / n;
  out.standard_error = std::sqrt(out.fraction * (1.0 - out.fraction) / n);
  const double tail = (1.0 - fraction_confidence) / 2.0;
  using boost::math::binomial_distribution;
  out.lower = binomial_distribution<>::find_lower_bound_on_p(n, static_cast<double>(feasible), tail);
  out.upper = binomial_distribution<>::find_upper_bound_on_p(n, static_cast<double>(feasible), tail);
  return out;
}

namespace {
double threshold_of(const PointFeasibility& point) {
  if (point.status != PointStatus::ok) return std::numeric_limits<double>::infinity();
  const std::optional<double> peak = point.objective_peak_C_kg;
  if (!peak) throw InternalError("point_feasibility reported status ok with the objective's charge undefined");
  return *peak;
}
}  // namespace

double feasibility_threshold_C_kg(const Problem& problem, const Orbit& orbit) {
  return threshold_of(point_feasibility(problem, orbit));
}

BoxSample sample_box(const Problem& problem, std::size_t count, std::uint64_t seed,
                     const std::function<void(std::size_t)>& on_orbits_done, unsigned threads) {
  if (count == 0) throw InputError("samples", "0", "at least 1 sample of the box");
  validate(problem);
  BoxSample out{seed, std::vector<SampledOrbit>(count)};
  // Every point is drawn here, in order, before any is evaluated: the sample is the seed's alone,
  // whatever the thread count.
  boost::random::mt19937_64 rng(seed);
  boost::random::uniform_01<double> uniform;
  for (SampledOrbit& s : out.orbits)
    for (std::size_t k = 0; k < element_count; ++k) {
      const ElementRange& r = problem.orbit[k];
      // Every free element draws, fixed ones do not: the points do not depend on the fixed values.
      s.elements[k] = r.fixed() ? r.lo : std::lerp(r.lo, r.hi, uniform(rng));
    }
  // Blocks go to whichever thread is free (a switched-charge objective's search costs far more
  // in some orbits than in others); progress is reported per block, since one call per orbit
  // would cost more than a secular evaluation, and one block at a time, so that the callback
  // need not be thread-safe.
  constexpr std::size_t block = 512;
  const std::size_t blocks = (count + block - 1) / block;
  std::atomic<std::size_t> next_block{0};
  std::mutex report;
  const std::size_t workers = thread_count(threads, blocks);
  on_worker_threads(workers, [&](std::size_t, const std::atomic<bool>& failed) {
    for (std::size_t b = next_block++; b < blocks && !failed.load(std::memory_order_relaxed); b = next_block++) {
      const std::size_t end = std::min(count, (b + 1) * block);
      for (std::size_t n = b * block; n < end; ++n) {
        SampledOrbit& s = out.orbits[n];
        const PointFeasibility point = point_feasibility(problem, orbit_at(s.elements));
        s.status = point.status;
        s.threshold_C_kg = threshold_of(point);
      }
      if (on_orbits_done) {
        const std::lock_guard lock(report);
        on_orbits_done(end - b * block);
      }
    }
  });
  return out;
}

FractionEstimate feasible_fraction(const BoxSample& sample, double q_max_C_kg) {
  const auto feasible = std::count_if(sample.orbits.begin(), sample.orbits.end(),
                                      [&](const SampledOrbit& s) { return s.threshold_C_kg <= q_max_C_kg; });
  return estimate_fraction(static_cast<std::size_t>(feasible), sample.orbits.size());
}

std::string_view to_string(ChargeLimitRole role) {
  switch (role) {
    case ChargeLimitRole::slack: return "slack";
    case ChargeLimitRole::binding: return "binding";
    case ChargeLimitRole::blocks: return "blocks";
    case ChargeLimitRole::no_usable_optimum: return "no_usable_optimum";
  }
  throw InternalError("unknown ChargeLimitRole value");
}

namespace {

ChargeLimitPoint charge_limit_point(const Summary& optimum, double q_max_C_kg) {
  ChargeLimitPoint point;
  point.q_max_C_kg = q_max_C_kg;
  point.constraints = optimum.constraints;
  const auto entry = std::find_if(point.constraints.begin(), point.constraints.end(),
                                  [](const ConstraintReport& c) { return c.kind == ConstraintKind::q_max; });
  if (entry == point.constraints.end()) throw InternalError("optimize() returned no q_max constraint report");
  const std::optional<double> least = least_peak_C_kg(optimum);
  *entry = charge_limit_report(least, q_max_C_kg);
  point.feasible = least && entry->satisfied;
  point.role = !least             ? ChargeLimitRole::no_usable_optimum
               : !entry->satisfied ? ChargeLimitRole::blocks
               : entry->active     ? ChargeLimitRole::binding
                                   : ChargeLimitRole::slack;
  return point;
}

}  // namespace

LimitsStudy limits_study(const Problem& problem, const LimitsStudyOptions& options) {
  validate(options.q_max_C_kg, "q_max_C_kg");
  if (!(options.q_max_C_kg.lo > 0.0))
    throw InputError("q_max_C_kg", format_number(options.q_max_C_kg.lo), "a lowest q_max > 0 (C/kg)");
  if (options.samples == 0) throw InputError("samples", "0", "at least 1 sample of the box");
  LimitsStudy study;
  study.optimum = optimize(problem, options.optimize);
  const std::uint64_t seed = options.optimize.seed.value_or(problem.solver.seed);
  study.sample = sample_box(problem, options.samples, seed, options.on_orbits_done, options.threads);
  constexpr double never = std::numeric_limits<double>::infinity();
  double least_sampled = never;
  for (const SampledOrbit& s : study.sample.orbits) least_sampled = std::min(least_sampled, s.threshold_C_kg);
  if (least_sampled < never) study.least_sampled_peak_C_kg = least_sampled;
  study.sample_beats_optimum = least_sampled < least_peak_C_kg(study.optimum).value_or(never);
  for (const double q_max : options.q_max_C_kg.values()) {
    ChargeLimitPoint point = charge_limit_point(study.optimum, q_max);
    point.fraction = feasible_fraction(study.sample, q_max);
    study.points.push_back(std::move(point));
  }
  return study;
}

Problem with_element_fixed(Problem problem, Element element, double value_si) {
  problem.range(element) = {value_si, value_si};
  return problem;
}

ElementSweepPoint sweep_point(const Problem& problem, Element element, double value_si, const OptimizeOptions& optimize) {
  ElementSweepPoint point{value_si, std::nullopt, {}};
  try {
    point.optimum = qbal::optimize(with_element_fixed(problem, element, value_si), optimize);
  } catch (const InputError& e) {
    // With the pipeline parsed and the range checked by sweep_least_peak, what is left is this
    // value's box, e.g. a semi-major axis too small for any orbit of the box to reach the perigee limit.
    point.refused = e.what();
  }
  return point;
}

std::string encode_sweep_point(const ElementSweepPoint& point) {
  encoding::Writer w;
  encoding::transfer_all(w, point.value_si, point.optimum, point.refused);
  return w.take();
}

ElementSweepPoint decode_sweep_point(std::string_view bytes) {
  encoding::Reader r(bytes, "a sweep point");
  ElementSweepPoint point;
  encoding::transfer_all(r, point.value_si, point.optimum, point.refused);
  r.expect_done();
  return point;
}

ElementSweep sweep_least_peak(const Problem& problem, const ElementSweepOptions& options) {
  validate(options.values, "range");
  validate(MapAxis{options.element, {options.values.lo, options.values.hi}, options.values.steps}, "range");
  ElementSweep out{options.element, options.values, {}};
  const std::vector<double> values = options.values.values();
  for (const double value : values) out.points.push_back({value, std::nullopt, {}});
  if (options.farm) {
    options.farm(out.points, options.on_points_done);
    // A point the farm never filled would pass for a refusal without a reason.
    for (std::size_t k = 0; k < values.size(); ++k) {
      const ElementSweepPoint& p = out.points[k];
      if (std::bit_cast<std::uint64_t>(p.value_si) != std::bit_cast<std::uint64_t>(values[k]) ||
          (!p.optimum && p.refused.empty()))
        throw InternalError(fmt::format("the sweep's farm left value {} of {} unsolved", k + 1, values.size()));
    }
  } else {
    for (ElementSweepPoint& point : out.points) {
      point = sweep_point(problem, options.element, point.value_si, options.optimize);
      if (options.on_points_done) options.on_points_done(1);
    }
  }
  const bool any = std::any_of(out.points.begin(), out.points.end(), [](const ElementSweepPoint& p) { return p.optimum.has_value(); });
  if (!any)
    throw InputError("sweep", std::string(element_key(options.element)),
                     fmt::format("values at which the problem can be optimized; at {} {}: {}", element_key(options.element),
                                 format_number(to_edge_units(options.element, out.points.front().value_si)),
                                 out.points.front().refused));
  return out;
}

}  // namespace qbal

#include "qbal/optimizer.hpp"

#include <algorithm>
#include <boost/random/mersenne_twister.hpp>
#include <boost/random/sobol.hpp>
#include <boost/random/uniform_01.hpp>
#include <chrono>
#include <cmath>
#include <tuple>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "qbal/errors.hpp"
#include "qbal/evaluation.hpp"
#include "qbal/formulation.hpp"
#include "qbal/ipopt_driver.hpp"
#include "qbal/nlopt_driver.hpp"
#include "qbal/vanishing_drift.hpp"

namespace qbal {

namespace {

// The multi-start: a Sobol sample of the unit box, and the best starts among it that lie at least
// start_separation apart (max norm), so that the polished runs explore different basins.
constexpr std::size_t sample_count = 4096;
constexpr std::size_t start_count = 32;
// A charge profile's window peak costs about 25 times the balance laws' (a convex solve per sun
// longitude of a search), so its multi-start is smaller.
constexpr std::size_t profile_sample_count = 256;
constexpr std::size_t profile_start_count = 4;
constexpr double start_separation = 0.125;

std::vector<std::vector<double>> multistart_points(const Formulation& f, std::uint64_t seed) {
  const std::size_t n = f.dimension();
  boost::random::mt19937_64 rng(seed);
  boost::random::uniform_01<double> uniform;
  std::vector<double> shift(n);
  for (double& s : shift) s = uniform(rng);
  boost::random::sobol sobol(static_cast<unsigned>(n));
  struct Sample {
    std::vector<double> u;
    double merit;
  };
  std::vector<Sample> samples(f.on_charge_profile() ? profile_sample_count : sample_count);
  const std::size_t starts_wanted = f.on_charge_profile() ? profile_start_count : start_count;
  for (Sample& s : samples) {
    s.u.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      // A random shift of the sequence (Cranley-Patterson rotation) makes the sample seeded.
      const double shifted = static_cast<double>(sobol()) * 0x1p-64 + shift[k];
      s.u[k] = shifted - std::floor(shifted);
    }
    s.merit = f.merit(s.u, {});
  }
  std::stable_sort(samples.begin(), samples.end(), [](const Sample& a, const Sample& b) { return a.merit < b.merit; });
  std::vector<std::vector<double>> starts;
  for (const Sample& s : samples) {
    const bool separated = std::all_of(starts.begin(), starts.end(), [&](const std::vector<double>& p) {
      double distance = 0.0;
      for (std::size_t k = 0; k < n; ++k) distance = std::max(distance, std::abs(p[k] - s.u[k]));
      return distance >= start_separation;
    });
    if (separated) starts.push_back(s.u);
    if (starts.size() == starts_wanted) break;
  }
  return starts;
}

// One local run on the epigraph form, scaled to the charge at u.
DriverResult run_polish(const Formulation& f, std::span<const double> u, const std::string& local, std::uint64_t seed) {
  const EpigraphProblem epigraph(f, EpigraphProblem::charge_scale_at(f, u));
  const std::vector<double> x0 = epigraph.start_at(u);
  if (local == "ipopt") {
    IpoptSettings settings;
    settings.constraint_tolerance = perigee_tolerance;
    return run_ipopt(epigraph, x0, settings);
  }
  NloptSettings settings;
  settings.algorithm = local;
  settings.seed = seed;
  // Near a zero charge s falls to 0 and below while the peak constraints are still being met
  // (EpigraphProblem); equal values of s there would meet any ftol_rel, so only xtol_rel stops.
  settings.ftol_rel = 0.0;
  if (f.on_charge_profile()) {
    // A profile's peak comes from a search over the sun longitude and a convex solve, smooth only
    // to about 1e-9 relative: xtol_rel alone would let SLSQP wander to its time limit. An
    // evaluation budget stops it instead, which keeps the result independent of the machine's
    // speed (ftol_rel stays off, as above: on a single date it stopped polishes after 4 steps).
    settings.max_evaluations = 120;
  }
  return run_nlopt(epigraph, x0, settings);
}

// A run's point, judged on the formulation (not on the solver's own view of it).
struct Outcome {
  std::vector<double> u;
  double peak_C_kg = 0.0;
  bool meets_perigee = false;
  bool run_usable = false;
  std::size_t run_index = 0;
};

bool better(const Outcome& a, const Outcome& b) {
  if (a.meets_perigee != b.meets_perigee) return a.meets_perigee;
  if (a.run_usable != b.run_usable) return a.run_usable;
  return a.peak_C_kg < b.peak_C_kg;
}

class Pipeline {
 public:
  Pipeline(const Problem& problem, const OptimizeOptions& options)
      : options_(options), formulation_(problem), penalized_(formulation_) {}

  const Formulation& formulation() const { return formulation_; }
  const std::vector<RunReport>& runs() const { return runs_; }
  const RunReport& run_of(const Outcome& o) const { return runs_[o.run_index]; }

  void stage(const std::string& text) const {
    if (options_.on_stage) options_.on_stage(text, elapsed_s());
  }
  double elapsed_s() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

  std::optional<Outcome> run(const PipelinePlan& plan, std::uint64_t seed) {
    std::optional<Outcome> best;
    if (!plan.global.empty()) {
      stage(fmt::format("global search with {}", plan.global));
      NloptSettings settings;
      settings.algorithm = plan.global;
      settings.seed = seed;
      const DriverResult global = run_nlopt(penalized_, formulation_.box_centre(), settings);
      // The polish may end worse than its start (a local solver wandering off a zero-charge
      // point, or stopping infeasible in its epigraph variable): the global point stays a candidate.
      if (const auto found = record("global", global))
        best = pick(found, polish_from("polish", found->u, plan.local, seed));
    } else {
      stage(fmt::format("sampling {} points of the box",
                        formulation_.on_charge_profile() ? profile_sample_count : sample_count));
      const auto starts = multistart_points(formulation_, seed);
      best = polish_each(starts, plan.local, seed);
      if (plan.ipopt_fallback && !(best && best->run_usable))
        best = pick(best, polish_each(starts, "ipopt", seed));
    }
    return best;
  }

 private:
  static std::optional<Outcome> pick(std::optional<Outcome> a, std::optional<Outcome> b) {
    if (!a) return b;
    if (!b) return a;
    return better(*b, *a) ? b : a;
  }

  std::optional<Outcome> polish_each(const std::vector<std::vector<double>>& starts, const std::string& local,
                                     std::uint64_t seed) {
    std::optional<Outcome> best;
    for (std::size_t s = 0; s < starts.size(); ++s)
      best = pick(best, polish_from(fmt::format("polish {}/{}", s + 1, starts.size()), starts[s], local, seed));
    return best;
  }

  std::optional<Outcome> polish_from(const std::string& name, const std::vector<double>& u, const std::string& local,
                                     std::uint64_t seed) {
    stage(fmt::format("{} with {}", name, local));
    const DriverResult result = run_polish(formulation_, u, local, seed);
    return record(name, result);
  }

  // A run's point, if it has one (a refused run's x is only its start); the epigraph's s is dropped.
  std::optional<Outcome> record(const std::string& stage_name, const DriverResult& result) {
    RunReport report{stage_name,     result.solver,      result.termination, result.usable,
                     result.message, result.evaluations, std::nullopt, false};
    const std::size_t n = formulation_.dimension();
    const std::span<const double> x = result.x;
    const bool has_point = result.termination != Termination::invalid_problem && x.size() >= n &&
                           std::all_of(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(n),
                                       [](double v) { return std::isfinite(v); });
    std::optional<Outcome> outcome;
    if (has_point) {
      const auto u = x.first(n);
      outcome = Outcome{std::vector<double>(u.begin(), u.end()), formulation_.peak_charge(u),
                        formulation_.perigee_margin(u, {}) <= perigee_tolerance, result.usable, runs_.size()};
      report.objective_C_kg = outcome->peak_C_kg;
      report.meets_perigee = outcome->meets_perigee;
    }
    runs_.push_back(std::move(report));
    return outcome;
  }

  const OptimizeOptions& options_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  Formulation formulation_;
  PenalizedPeakProblem penalized_;
  std::vector<RunReport> runs_;
};

// Moves a point whose perigee is within perigee_tolerance below the limit onto it, through e when
// e is free, then through a, each kept inside its range. Rounding is stepped past so that
// a(1 - e) >= the limit holds exactly where the ranges allow it.
void project_onto_perigee_limit(std::array<double, element_count>& x, const Problem& problem, double radius_min_m) {
  double& a = x[static_cast<std::size_t>(Element::a)];
  double& e = x[static_cast<std::size_t>(Element::e)];
  const ElementRange& e_range = problem.range(Element::e);
  const ElementRange& a_range = problem.range(Element::a);
  if (a * (1.0 - e) < radius_min_m && !e_range.fixed()) {
    e = std::max(e_range.lo, 1.0 - radius_min_m / a);
    while (a * (1.0 - e) < radius_min_m && e > e_range.lo) e = std::max(e_range.lo, std::nextafter(e, 0.0));
  }
  if (a * (1.0 - e) < radius_min_m && !a_range.fixed()) {
    a = std::min(a_range.hi, radius_min_m / (1.0 - e));
    while (a * (1.0 - e) < radius_min_m && a < a_range.hi) a = std::min(a_range.hi, std::nextafter(a, INFINITY));
  }
}

// The element (or set) a status of the objective's charge concerns, for its sentence.
std::string objective_element(const PeakBalancingCharges& peaks, const Objective& objective) {
  if (!objective.larger_single_element_charge) return objective.hold.to_string();
  return peaks.q_h.q_C_kg ? "g" : "h";
}

ConstraintReport bound_report(ConstraintKind kind, std::string name, std::string units, double value, double limit,
                              double scale) {
  const bool is_lower = kind == ConstraintKind::perigee_altitude_min || kind == ConstraintKind::element_min;
  const bool satisfied = is_lower ? value >= limit : value <= limit;
  const bool active = !satisfied || std::abs(value - limit) <= active_tolerance * scale;
  return {kind, std::move(name), std::move(units), value, limit, active, satisfied, std::nullopt};
}

std::vector<ConstraintReport> constraint_reports(const Problem& problem, const Orbit& orbit,
                                                 const std::array<double, element_count>& x, const Charge& objective) {
  std::vector<ConstraintReport> out;
  out.push_back(charge_limit_report(objective.q_C_kg, problem.constraints.q_max_C_kg));
  // Judged on radii in SI, as the optimizer's projection and the formulation judge it; shown as
  // altitudes in km (a km difference of two rounded altitudes could read 1 ulp short).
  const double radius_m = orbit.a_m * (1.0 - orbit.e), radius_min_m = perigee_radius_min_m(problem);
  ConstraintReport perigee = bound_report(ConstraintKind::perigee_altitude_min, "perigee_altitude_min", "km", radius_m,
                                         radius_min_m, radius_min_m);
  perigee.value = units::m_to_km(radius_m - problem.env.earth_radius_m);
  perigee.limit = units::m_to_km(problem.constraints.perigee_altitude_min_m);
  out.push_back(perigee);
  for (std::size_t k = 0; k < element_count; ++k) {
    const auto el = static_cast<Element>(k);
    const ElementRange& r = problem.range(el);
    // A free angle over a full turn has no bound that can bind: its ends are the same orbit.
    // Measured in degrees, as the range check measures it: [102, 462] deg is 2 pi - 1 ulp in radians.
    const ElementInfo& info = element_info(el);
    const bool full_turn = (el == Element::h || el == Element::g) && info.to_user(r.hi) - info.to_user(r.lo) >= 360.0;
    if (r.fixed() || full_turn) continue;
    const std::string key(info.key), unit(info.unit);
    const double width = info.to_user(r.hi) - info.to_user(r.lo);
    const double value = info.to_user(x[k]);
    for (const auto& [kind, end, limit] : {std::tuple{ConstraintKind::element_min, "_min", r.lo},
                                           std::tuple{ConstraintKind::element_max, "_max", r.hi}}) {
      out.push_back(bound_report(kind, key + end, unit, value, info.to_user(limit), width));
      out.back().element = el;
    }
  }
  return out;
}

// Only where the objective comes from the balance laws: a charge profile is the same computation
// under every law set (Gauss rates of the actual force, secular SRP rates), so re-running it with
// another would check nothing; its referees are the LP and the propagation tests.
Verification verify(const EvaluationRequest& request, const Charge& objective, const Objective& kind,
                    bool drift_vanishes) {
  EvaluationRequest referee = request;
  referee.law_set = LawSet::quadrature;
  Verification v;
  v.objective_C_kg = objective_charge(evaluate(referee).peak, kind).q_C_kg;
  if (v.objective_C_kg && objective.q_C_kg) v.difference_C_kg = *v.objective_C_kg - *objective.q_C_kg;
  if (v.objective_C_kg && objective.q_C_kg && *objective.q_C_kg > 0.0 && !drift_vanishes)
    v.relative_difference = std::abs(*v.objective_C_kg - *objective.q_C_kg) / *objective.q_C_kg;
  return v;
}

}  // namespace

Termination usable_summary_status(Termination run_termination) {
  return run_termination == Termination::infeasible ? Termination::failure : run_termination;
}

std::vector<std::string> active_constraint_names(const std::vector<ConstraintReport>& constraints) {
  std::vector<std::string> names;
  for (const ConstraintReport& c : constraints)
    if (c.active) names.push_back(c.name);
  return names;
}

std::string active_constraints_text(const std::vector<ConstraintReport>& constraints, std::string_view separator) {
  const std::vector<std::string> names = active_constraint_names(constraints);
  return names.empty() ? std::string("none") : fmt::format("{}", fmt::join(names, separator));
}

std::size_t runs_agreeing(const Summary& optimum) {
  const std::optional<double> least = least_peak_C_kg(optimum);
  if (!least) return 0;
  // At a zero of the drift every run at or below the noise floor found the zero.
  const double floor = optimum.srp_drift_vanishes ? srp_noise_floor_C_kg(*optimum.srp_scale_C_kg) : 0.0;
  const double tolerance = std::max(run_agreement_tolerance * std::abs(*least), floor);
  return static_cast<std::size_t>(std::count_if(optimum.runs.begin(), optimum.runs.end(), [&](const RunReport& r) {
    return r.stage.starts_with("polish") && r.usable && r.meets_perigee && r.objective_C_kg &&
           std::abs(*r.objective_C_kg - *least) <= tolerance;
  }));
}

ConstraintReport charge_limit_report(const std::optional<double>& peak_C_kg, double q_max_C_kg) {
  if (!peak_C_kg) return {ConstraintKind::q_max, "q_max", "C/kg", std::nullopt, q_max_C_kg, true, false, std::nullopt};
  return bound_report(ConstraintKind::q_max, "q_max", "C/kg", *peak_C_kg, q_max_C_kg, q_max_C_kg);
}

Summary optimize(const Problem& problem, const OptimizeOptions& options) {
  Summary out;
  validate(problem);
  const PipelinePlan& plan = options.pipeline ? *options.pipeline : problem.solver.pipeline;
  out.pipeline = plan.text;
  out.seed = options.seed.value_or(problem.solver.seed);
  out.objective = problem.objective;
  Pipeline pipeline(problem, options);
  const Formulation& f = pipeline.formulation();

  std::optional<Outcome> best;
  if (f.dimension() > 0) best = pipeline.run(plan, out.seed);
  const std::vector<double> u = best ? best->u : f.box_centre();
  std::array<double, element_count> x = f.elements_at(u);
  const double radius_min_m = perigee_radius_min_m(problem);
  const bool meets_perigee = best ? best->meets_perigee : f.perigee_margin(u, {}) <= perigee_tolerance;
  if (meets_perigee) project_onto_perigee_limit(x, problem, radius_min_m);
  out.orbit = orbit_at(x);
  for (const Element el : all_elements) out.orbit_edge_units[index(el)] = to_edge_units(el, x[index(el)]);

  const std::string objective_name(objective_key(problem.objective));
  const bool on_balance_laws = objective_on_balance_laws(problem.objective, problem.shadow);
  const std::string q_max_text = format_number(problem.constraints.q_max_C_kg);
  std::string head;
  if (best) {
    const RunReport& run = pipeline.run_of(*best);
    out.status = run.termination;
    head = fmt::format("{} ({}): {}", out.pipeline, run.solver, run.message);
  } else if (f.dimension() > 0) {
    out.status = Termination::failure;
    head = fmt::format("{}: no solver run returned a finite point", out.pipeline);
  } else {
    out.status = Termination::converged;
    head = "every element is fixed: the orbit was evaluated, there is nothing to optimize";
  }

  const EvaluationRequest request{problem.law_set,        out.orbit, problem.env, problem.window,
                                  problem.constraints.q_max_C_kg, {}};
  std::size_t final_evaluations = 0;
  if (!meets_perigee) {
    out.status = Termination::infeasible;
    out.message = fmt::format("{}; no point found meets the perigee altitude limit of {} km", head,
                              units::m_to_km(problem.constraints.perigee_altitude_min_m));
  } else {
    pipeline.stage("re-checking the optimum on the exact peak");
    out.peaks = evaluate(request).peak;
    ++final_evaluations;
    out.objective_value = on_balance_laws ? objective_charge(out.peaks, problem.objective)
                                          : objective_peak(problem.objective, problem.law_set, problem.shadow,
                                                           out.orbit, problem.env, problem.window)
                                                .charge;
    // Over a full year the objective is its own scale: no second peak search for it.
    if (problem.window.hi_rad - problem.window.lo_rad >= units::two_pi) {
      out.srp_scale_C_kg = out.objective_value.q_C_kg;
    } else {
      out.srp_scale_C_kg =
          srp_charge_scale_C_kg(problem.objective, problem.law_set, problem.shadow, out.orbit, problem.env);
      ++final_evaluations;
    }
    out.srp_drift_vanishes = srp_drift_vanishes(out.objective_value.q_C_kg, out.srp_scale_C_kg);
  }
  out.constraints = constraint_reports(problem, out.orbit, x, out.objective_value);
  // The box centre stands in for an orbit when no run returned one: evaluated, never a result.
  const bool solver_point = best || f.dimension() == 0;
  if (!solver_point) {
    out.status = Termination::failure;
    out.message = head + "; the orbit shown is the box centre, for reference only";
  } else if (meets_perigee && !out.objective_value.q_C_kg) {
    out.status = Termination::infeasible;
    out.message = fmt::format("{}; {} is {}", head, objective_name,
                              describe(out.objective_value.status, objective_element(out.peaks, problem.objective)));
  } else if (meets_perigee) {
    out.usable = true;
    if (out.status != usable_summary_status(out.status)) {
      out.status = usable_summary_status(out.status);
      head += " (its epigraph variable unmet; the re-check at the orbit finds it usable)";
    }
    const double q = *out.objective_value.q_C_kg;
    out.feasible = q <= problem.constraints.q_max_C_kg;
    out.message = out.feasible
                      ? fmt::format("{}; least {} = {} C/kg, within q_max = {} C/kg", head, objective_name,
                                    format_number(q), q_max_text)
                      : fmt::format("{}; least reachable {} = {} C/kg exceeds q_max = {} C/kg: the technology "
                                    "limit q_max blocks",
                                    head, objective_name, format_number(q), q_max_text);
    if (out.srp_drift_vanishes)
      out.message += "; " + describe_vanishing_drift(q, *out.srp_scale_C_kg, window_in_any_front);
    if (!on_balance_laws) {
      out.verification.skipped =
          "a charge profile is computed alike under every law set; its referees are the LP cross-check and "
          "Cartesian propagation (tests)";
    } else {
      pipeline.stage("verifying with the quadrature law set");
      out.verification = verify(request, out.objective_value, problem.objective, out.srp_drift_vanishes);
      ++final_evaluations;
    }
  }
  out.runs = pipeline.runs();
  out.evaluations = f.law_evaluations() + final_evaluations;
  out.gradients = f.gradient_source();
  out.wall_time_s = pipeline.elapsed_s();
  return out;
}

}  // namespace qbal

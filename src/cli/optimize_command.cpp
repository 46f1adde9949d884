// qbal optimize: the orbit of a problem file's box that needs the least peak charge, with the
// constraints that bind there, as a table or as one JSON object (a stable contract, docs in --help).
#include <chrono>
#include <cstdio>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <vector>

#include "commands.hpp"
#include "typed_option.hpp"
#include "output.hpp"
#include "progress.hpp"
#include "qbal/errors.hpp"
#include "qbal/feasibility_remedies.hpp"
#include "qbal/nlopt_driver.hpp"
#include "qbal/objective.hpp"
#include "qbal/optimizer.hpp"
#include "qbal/vanishing_drift.hpp"
#include "summary_json.hpp"
#include "workflow_outputs.hpp"

namespace qbal::cli {

namespace {

struct OptimizeCommandOptions {
  std::vector<std::string> files;
  std::string pipeline;
  std::uint64_t seed = 0;
  bool json = false;
  bool no_remedies = false;
};

// What would make an infeasible optimum feasible (feasibility_remedies.hpp), and why its limits
// were not searched, where they were not.
struct Remedies {
  std::optional<FeasibilityRemedies> found;
  std::string not_searched;
};

Remedies remedies_of(const Problem& problem, const Summary& s, const OptimizeOptions& options, bool search_wanted,
                     const std::string& which) {
  Remedies r;
  if (!search_wanted) r.not_searched = "--no-remedies";
  else if (!objective_on_balance_laws(problem.objective, problem.shadow))
    r.not_searched = fmt::format("an objective off the balance laws (a charge profile, or a constant charge with a "
                                 "shadow) takes seconds per optimization, up to {} per limit",
                                 remedy_most_optimizations);
  RemedyOptions remedy_options;
  remedy_options.search = r.not_searched.empty();
  remedy_options.optimize = options;
  // Each nested optimization restarts its own clock: the search reports on one clock of its own.
  remedy_options.optimize.on_stage = nullptr;
  const auto start = std::chrono::steady_clock::now();
  remedy_options.on_optimization = [&](const ConstraintReport& limit, std::size_t done, std::size_t most) {
    const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (elapsed_s >= progress_after_s)
      fmt::print(stderr, "qbal optimize: {}{:.1f} s: what would make it feasible: {}, optimization {} of at most {}\n",
                 which, elapsed_s, limit.name, done + 1, most);
  };
  r.found = feasibility_remedies(problem, s, remedy_options);
  return r;
}

// The limits sweep that traces the least peak as an element bound moves to `searched_to` (edge
// units), log-spaced for a, whose search is; empty for the perigee limit, which no sweep moves.
std::string sweep_command(const Problem& problem, const LimitRemedy& l) {
  if (!l.constraint.element) return "";
  const double lo = std::min(l.constraint.limit, l.searched_to), hi = std::max(l.constraint.limit, l.searched_to);
  const Element element = *l.constraint.element;
  return fmt::format("qbal limits {} --sweep {} --range={}:{}{}", problem.source, element_key(element),
                     format_number(lo), format_number(hi), element == Element::a ? " --log" : "");
}

nlohmann::json remedies_json(const Problem& problem, const Remedies& r) {
  if (!r.found) return nullptr;
  nlohmann::json limits = nlohmann::json::array();
  for (const LimitRemedy& l : r.found->limits)
    limits.push_back({{"name", l.constraint.name},
                      {"units", l.constraint.units},
                      {"limit", l.constraint.limit},
                      {"searched", l.searched},
                      {"no_room", l.no_room},
                      {"searched_to", l.searched_to},
                      {"feasible_at", json_or_null(l.feasible_at)},
                      {"least_peak_there_C_kg", json_or_null(l.least_peak_there_C_kg)},
                      {"optimizations", l.optimizations},
                      {"stopped", l.stopped.empty() ? nlohmann::json(nullptr) : nlohmann::json(l.stopped)},
                      {"trace", sweep_command(problem, l)}});
  return {{"q_max_needed_C_kg", r.found->q_max_needed_C_kg},
          {"not_searched", r.not_searched.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.not_searched)},
          {"limits", limits}};
}

void print_remedy(const Problem& problem, const LimitRemedy& l, const std::string& not_searched) {
  const std::string units = l.constraint.units.empty() ? "" : " " + l.constraint.units;
  const bool raising = l.constraint.kind == ConstraintKind::element_max;
  const std::string moving = fmt::format("{} {} from {:.10g}{}", raising ? "raising" : "lowering", l.constraint.name,
                                         l.constraint.limit, units);
  if (l.no_room)
    fmt::print("  {}: no room, it is at the end of its search ({:.6g}{})\n", moving, l.searched_to, units);
  else if (!l.searched)
    fmt::print("  {}: not searched ({})\n", moving, not_searched);
  else if (l.feasible_at)
    fmt::print("  {} to {:.6g}{} (the least peak is then {:.6g} C/kg, the other free elements optimized; {} "
               "optimizations)\n",
               moving, *l.feasible_at, units, *l.least_peak_there_C_kg, l.optimizations);
  else if (!l.stopped.empty())
    fmt::print("  {}: the search stopped before a feasible value ({} optimizations)\n", moving, l.optimizations);
  else
    fmt::print("  {} does not: no value {} {:.6g}{} makes the problem feasible ({} optimizations)\n", moving,
               raising ? "up to" : "down to", l.searched_to, units, l.optimizations);
  if (!l.stopped.empty()) fmt::print("    it stopped {}\n", l.stopped);
  if (l.no_room) return;
  if (const std::string trace = sweep_command(problem, l); !trace.empty()) fmt::print("    trace it: {}\n", trace);
  else if (!l.searched) fmt::print("    no sweep moves it: lower perigee_altitude_min_km in the problem file and optimize again\n");
}

void print_remedies(const Problem& problem, const Remedies& r) {
  if (!r.found) return;
  fmt::print("\nwhat would make it feasible:\n  q_max >= {:.10g} C/kg (the least peak)\n", r.found->q_max_needed_C_kg);
  for (const LimitRemedy& l : r.found->limits) print_remedy(problem, l, r.not_searched);
}

nlohmann::json summary_json(const Problem& problem, const Summary& s, const Remedies& remedies) {
  nlohmann::json out = problem_record(problem);
  nlohmann::json runs = nlohmann::json::array();
  for (const RunReport& r : s.runs)
    runs.push_back({{"stage", r.stage}, {"solver", r.solver}, {"termination", to_string(r.termination)},
                    {"usable", r.usable}, {"message", r.message}, {"evaluations", r.evaluations},
                    {"objective_C_kg", json_or_null(r.objective_C_kg)}, {"meets_perigee", r.meets_perigee}});
  out["status"] = to_string(s.status);
  out["usable"] = s.usable;
  out["feasible"] = s.feasible;
  out["message"] = s.message;
  out["objective"] = {{"name", objective_key(s.objective)},
                      {"description", describe(s.objective)},
                      {"shadow", to_string(problem.shadow)},
                      {"value_C_kg", json_or_null(s.objective_value.q_C_kg)},
                      {"charge_status", to_string(s.objective_value.status)}};
  out["orbit"] = orbit_json(s);
  out["peak"] = peaks_json(s.peaks);
  out["peak_status"] = {{"q_h", to_string(s.peaks.q_h.status)},
                        {"q_g", to_string(s.peaks.q_g.status)},
                        {"q", to_string(s.peaks.q.status)}};
  out["constraints"] = constraints_json(s.constraints);
  out["solver"] = {{"pipeline", s.pipeline},       {"seed", s.seed},       {"evaluations", s.evaluations},
                   {"wall_time_s", s.wall_time_s}, {"message", s.message}, {"gradients", to_string(s.gradients)},
                   {"runs_agreeing", runs_agreeing(s)}, {"runs", runs}};
  out["srp_drift"] = srp_drift_json(s.srp_drift_vanishes, s.srp_scale_C_kg);
  out["remedies"] = remedies_json(problem, remedies);
  out["verification"] = verification_json(s.verification);
  out["units"] = {{"charges", "C/kg"}, {"a", "km"}, {"angles", "deg"}, {"wall_time", "s"},
                  {"evaluations", "law-set evaluations (averaged rates of one orbit)"}};
  return out;
}

std::string shown(const std::optional<double>& value, std::string_view units) {
  if (!value) return "undefined";
  return units.empty() ? fmt::format("{:.10g}", *value) : fmt::format("{:.10g} {}", *value, units);
}

void print_table(const Problem& problem, const Summary& s, const Remedies& remedies) {
  const auto& x = s.orbit_edge_units;
  fmt::print("qbal {} optimize · {} ({})\n", QBAL_VERSION, problem.name, problem.source);
  fmt::print("{} · {} · R_c = {} m/s^2\n\n", describe_model(problem), describe_window(problem.window),
             problem.env.srp_accel_m_s2);
  fmt::print("{} · {}\n", s.feasible ? "FEASIBLE" : "NOT FEASIBLE", s.message);
  fmt::print("status {} · usable {}{}\n\n", to_string(s.status), s.usable ? "yes" : "no",
             s.srp_drift_vanishes ? " · SRP drift vanishes here (the least charge is zero at this date)" : "");
  fmt::print("orbit: a = {:.10g} km, e = {:.10g}, i = {:.10g} deg, h = {:.10g} deg, g = {:.10g} deg\n", x[0], x[1], x[2],
             x[3], x[4]);
  fmt::print("objective: minimize {} ({} over the window) = {}\n", objective_key(s.objective), describe(s.objective),
             format_charge(s.objective_value) + (s.objective_value.q_C_kg ? " C/kg" : ""));
  fmt::print("constant single-element charges at the optimum, peaks: q_h {} · q_g {} · larger {} (C/kg)\n\n",
             format_charge(s.peaks.q_h),
             format_charge(s.peaks.q_g), format_charge(s.peaks.q));
  fmt::print("{:<24}{:>22}{:>22}{:>10}{:>12}\n", "constraint", "value", "limit", "active", "satisfied");
  for (const ConstraintReport& c : s.constraints)
    fmt::print("{:<24}{:>22}{:>22}{:>10}{:>12}\n", c.name, shown(c.value, c.units), shown(c.limit, c.units),
               c.active ? "yes" : "no", c.satisfied ? "yes" : "no");
  fmt::print("(active: within {} of the limit, relative to its scale, or beyond it)\n\n", active_tolerance);
  const std::size_t agreeing = runs_agreeing(s);
  const std::string agreement = s.srp_drift_vanishes ? std::string("within the noise floor")
                                                     : fmt::format("within {:g} relative", run_agreement_tolerance);
  fmt::print("solver: pipeline {} · seed {} · {} runs, {} {} at the least peak ({}) · {} law evaluations · "
             "gradients by {} · {:.3f} s\n",
             s.pipeline, s.seed, s.runs.size(), agreeing, agreeing == 1 ? "polish" : "polishes", agreement,
             s.evaluations,
             to_string(s.gradients), s.wall_time_s);
  if (!s.verification.skipped.empty()) fmt::print("verification: not run: {}\n", s.verification.skipped);
  else fmt::print("verification: {} law set gives {} · difference {} · relative difference {}\n",
             to_string(s.verification.law_set), shown(s.verification.objective_C_kg, "C/kg"),
             shown(s.verification.difference_C_kg, "C/kg"),
             s.verification.relative_difference ? fmt::format("{:.3e}", *s.verification.relative_difference)
             : s.srp_drift_vanishes ? std::string("undefined (the SRP drift vanishes here: compare the "
                                                  "difference with the noise floor above)")
                                    : std::string("undefined"));
  print_remedies(problem, remedies);
}

void run_optimize(const CLI::App& cmd, const OptimizeCommandOptions& opt) {
  // Every file is read and checked before any is optimized: a bad one among several is refused
  // before anything is printed, not after the others' results.
  std::vector<Problem> problems;
  for (const std::string& file : opt.files) problems.push_back(load_problem(file));
  OptimizeOptions options;
  if (cmd.count("--pipeline") > 0) options.pipeline = parse_pipeline(opt.pipeline);
  if (cmd.count("--seed") > 0) options.seed = opt.seed;
  nlohmann::json results = nlohmann::json::array();
  std::vector<std::string> failed;
  for (std::size_t k = 0; k < problems.size(); ++k) {
    const Problem& problem = problems[k];
    const std::string which =
        problems.size() > 1 ? fmt::format("[{}/{} {}] ", k + 1, problems.size(), problem.source) : std::string();
    options.on_stage = stage_lines("qbal optimize: " + which);
    const Summary summary = optimize(problem, options);
    const Remedies remedies = remedies_of(problem, summary, options, !opt.no_remedies, which);
    if (opt.json) {
      results.push_back(summary_json(problem, summary, remedies));
    } else {
      if (k > 0) fmt::print("\n");
      print_table(problem, summary, remedies);
      std::fflush(stdout);  // each result as it is found: a long list shows its progress
    }
    // A result is a usable orbit, or a fixed orbit whose objective is undefined for a named reason
    // (a singular place); anything else means the solvers failed.
    if (!summary.usable && summary.objective_value.status == ChargeStatus::ok)
      failed.push_back(fmt::format("{}: {}", problem.source, summary.message));
  }
  if (opt.json) fmt::print("{}\n", json_text(results.size() == 1 ? results.front() : results, 2));
  if (!failed.empty())
    throw std::runtime_error(fmt::format("no usable orbit was found for {} of {} problem files: {}", failed.size(),
                                         problems.size(), fmt::join(failed, "; ")));
}

}  // namespace

void register_optimize_command(CLI::App& app) {
  auto opt = std::make_shared<OptimizeCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "optimize",
      "Find the least-peak orbit of a problem's box: the orbit that needs the least peak charge. The box\n"
      "is a problem file's (problems/*.toml, docs/problems.md); the charge per unit mass (C/kg) is the\n"
      "peak over the sun window, the perigee-altitude limit holds, and qbal says whether it stays within\n"
      "the technology limit q_max.\n"
      "Example:\n"
      "  qbal optimize problems/leo_least_peak.toml\n"
      "  qbal optimize problems/leo_least_peak.toml --pipeline GN_DIRECT_L --seed 3 --json\n"
      "  qbal optimize problems/gso_paper.toml problems/gso_infeasible.toml\n"
      "Pipelines: auto (seeded Sobol multi-start polished by LD_SLSQP, Ipopt as fallback), ipopt, an NLopt\n"
      "algorithm (a global one is followed by LD_SLSQP), or GLOBAL+LOCAL such as GN_CRS2_LM+ipopt.\n"
      "The optimum is re-checked on the exact peak. Where the objective comes from the balance laws\n"
      "(larger_single_element_charge; constant:h or constant:g without a shadow) it is then re-evaluated\n"
      "with the quadrature law set. A charge-profile objective (the default switched:h+g, any switched:SET,\n"
      "constant with a shadow) is computed alike under every law set, so that re-evaluation is skipped\n"
      "and the output says so (its referees are the LP cross-check and Cartesian propagation, in tests);\n"
      "with a shadow, constant:h or constant:g is searched as a charge profile and re-checked by the\n"
      "shadow's own peak search over the window, which locates the eclipse seasons' ends (docs/shadow.md).\n"
      "--json prints one object: status, usable, feasible, objective {name, value_C_kg}, orbit {a_km, e,\n"
      "i_deg, h_deg, g_deg}, peak {q_h, q_g, q}, constraints [{name, value, limit, active}], solver\n"
      "{pipeline, seed, evaluations, wall_time_s, message, runs_agreeing}, srp_drift {vanishes, scale_C_kg,\n"
      "noise_floor_C_kg}, remedies (null unless usable and infeasible; else q_max_needed_C_kg, not_searched\n"
      "(why, or null) and limits [{name, units, limit, searched, no_room, searched_to, feasible_at,\n"
      "least_peak_there_C_kg, optimizations, stopped, trace}]), verification {status (ran | skipped), model\n"
      "(null when skipped), objective_C_kg, difference_C_kg, relative_difference, skipped (why, or null)},\n"
      "and the model, dipole, shadow and constants used. Several files are optimized in turn, each checked\n"
      "before the first runs: their tables one after the other, or with --json an array of those objects\n"
      "in the order given. Exit status: 0 a result for every file (feasible or not), 2 bad input (nothing\n"
      "runs), 3 solver or internal failure (after every file's result). Stages are reported on stderr once\n"
      "a run lasts a second.");
  add_problem_files(*cmd, opt->files);
  cmd->add_option("--pipeline", opt->pipeline,
                  fmt::format("override the file's [solver] pipeline: {} or GLOBAL+LOCAL",
                              fmt::join(pipeline_names(), " | ")));
  add_integer_option(*cmd, "--seed", opt->seed, "override the file's [solver] seed (the multi-start and stochastic solvers)",
                     0, max_seed);
  cmd->add_flag("--json", opt->json, "print one JSON object instead of the table (an array of them for\nseveral files)");
  cmd->add_flag("--no-remedies", opt->no_remedies,
                fmt::format("for an infeasible optimum, list the active limits without searching\n"
                            "how far each must move (the search runs up to {} optimizations per\n"
                            "limit; it is skipped off the balance laws)",
                            remedy_most_optimizations));
  cmd->callback([cmd, opt] { run_optimize(*cmd, *opt); });
}

}  // namespace qbal::cli

// qbal optimize: the orbit of a problem file's box that needs the least peak charge, with the
// constraints that bind there, as a table or as one JSON object (a stable contract, docs in --help).
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "commands.hpp"
#include "typed_option.hpp"
#include "output.hpp"
#include "qbal/errors.hpp"
#include "qbal/nlopt_driver.hpp"
#include "qbal/optimizer.hpp"
#include "summary_json.hpp"
#include "workflow_outputs.hpp"

namespace qbal::cli {

namespace {

// Stage lines on stderr only once a run has lasted this long: short runs print nothing.
constexpr double progress_after_s = 1.0;

struct OptimizeCommandOptions {
  std::string file;
  std::string pipeline;
  std::uint64_t seed = 0;
  bool json = false;
};

nlohmann::json summary_json(const Problem& problem, const Summary& s) {
  nlohmann::json out = problem_record(problem);
  nlohmann::json runs = nlohmann::json::array();
  for (const RunReport& r : s.runs)
    runs.push_back({{"stage", r.stage}, {"solver", r.solver}, {"termination", to_string(r.termination)},
                    {"usable", r.usable}, {"message", r.message}, {"evaluations", r.evaluations},
                    {"objective_C_kg", json_or_null(r.objective_C_kg)}});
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
                   {"runs", runs}};
  out["verification"] = verification_json(s.verification);
  out["units"] = {{"charges", "C/kg"}, {"a", "km"}, {"angles", "deg"}, {"wall_time", "s"},
                  {"evaluations", "law-set evaluations (averaged rates of one orbit)"}};
  return out;
}

std::string shown(const std::optional<double>& value, std::string_view units) {
  if (!value) return "undefined";
  return units.empty() ? fmt::format("{:.10g}", *value) : fmt::format("{:.10g} {}", *value, units);
}

void print_table(const Problem& problem, const Summary& s) {
  const auto& x = s.orbit_edge_units;
  fmt::print("qbal {} optimize · {} ({})\n", QBAL_VERSION, problem.name, problem.source);
  fmt::print("{} · {} · R_c = {} m/s^2\n\n", describe_model(problem), describe_window(problem.window),
             problem.env.srp_accel_m_s2);
  fmt::print("{} · {}\n", s.feasible ? "FEASIBLE" : "NOT FEASIBLE", s.message);
  fmt::print("status {} · usable {}\n\n", to_string(s.status), s.usable ? "yes" : "no");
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
  fmt::print("solver: pipeline {} · seed {} · {} runs · {} law evaluations · gradients by {} · {:.3f} s\n",
             s.pipeline, s.seed, s.runs.size(), s.evaluations, to_string(s.gradients), s.wall_time_s);
  if (!s.verification.skipped.empty()) {
    fmt::print("verification: not run: {}\n", s.verification.skipped);
    return;
  }
  fmt::print("verification: {} law set gives {} · difference {} · relative difference {}\n",
             to_string(s.verification.law_set), shown(s.verification.objective_C_kg, "C/kg"),
             shown(s.verification.difference_C_kg, "C/kg"),
             s.verification.relative_difference ? fmt::format("{:.3e}", *s.verification.relative_difference)
                                                : std::string("undefined"));
}

void run_optimize(const CLI::App& cmd, const OptimizeCommandOptions& opt) {
  const Problem problem = load_problem(opt.file);
  OptimizeOptions options;
  if (cmd.count("--pipeline") > 0) options.pipeline = parse_pipeline(opt.pipeline);
  if (cmd.count("--seed") > 0) options.seed = opt.seed;
  options.on_stage = [](std::string_view stage, double elapsed_s) {
    if (elapsed_s >= progress_after_s) fmt::print(stderr, "qbal optimize: {:.1f} s: {}\n", elapsed_s, stage);
  };
  const Summary summary = optimize(problem, options);
  if (opt.json) fmt::print("{}\n", summary_json(problem, summary).dump(2));
  else print_table(problem, summary);
  // A result is a usable orbit, or a fixed orbit whose objective is undefined for a named reason
  // (a singular place); anything else means the solvers failed.
  if (!summary.usable && summary.objective_value.status == ChargeStatus::ok)
    throw std::runtime_error(fmt::format("no usable orbit was found: {}", summary.message));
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
      "{pipeline, seed, evaluations, wall_time_s, message}, verification {status (ran | skipped), model\n"
      "(null when skipped), objective_C_kg, difference_C_kg, relative_difference, skipped (why, or null)},\n"
      "and the model, dipole, shadow and constants used. Exit status: 0 a result (feasible or not), 2 bad input,\n"
      "3 solver or internal failure. Stages are reported on stderr once a run lasts a second.");
  add_problem_file(*cmd, opt->file);
  cmd->add_option("--pipeline", opt->pipeline,
                  fmt::format("override the file's [solver] pipeline: {} or GLOBAL+LOCAL",
                              fmt::join(pipeline_names(), " | ")));
  add_integer_option(*cmd, "--seed", opt->seed, "override the file's [solver] seed (the multi-start and stochastic solvers)",
                     0, max_seed);
  cmd->add_flag("--json", opt->json, "print one JSON object instead of the table");
  cmd->callback([cmd, opt] { run_optimize(*cmd, *opt); });
}

}  // namespace qbal::cli

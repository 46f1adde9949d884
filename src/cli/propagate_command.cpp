// qbal propagate: the Cartesian referee run as a designer would fly the charge. SRP alone, then SRP
// with the charge profile applied as a function of the osculating mean anomaly and re-planned every
// few orbits as the elements drift and the sun moves (profile_propagation.hpp); the osculating and
// orbit-averaged elements of both over time, the drifts measured against those predicted, and one
// picture of h, g and a with and without the charge.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "gnuplot.hpp"
#include "orbit_flags.hpp"
#include "output.hpp"
#include "progress.hpp"
#include "qbal/charge_profile.hpp"
#include "qbal/errors.hpp"
#include "qbal/objective.hpp"
#include "qbal/optimizer.hpp"
#include "qbal/problem.hpp"
#include "qbal/profile_propagation.hpp"
#include "qbal/shadow.hpp"
#include "typed_option.hpp"
#include "workflow_outputs.hpp"

namespace qbal::cli {

namespace {

constexpr int picture_width_px = 1000;
constexpr int picture_height_px = 1100;

struct PropagateOptions {
  std::string problem_file;  // empty: the flags name the orbit
  OrbitFlags orbit;
  std::string hold = "h,g";
  std::string charge = "switched";
  std::string shadow = "none";
  std::string sun = "moving";
  int orbits = 30;
  int orbits_per_plan = 2;
  int samples_per_orbit = 36;
  std::string out;  // output_dir() says where, when empty
  bool no_picture = false;
  bool json = false;
};

// The two runs, in the order of every table, CSV and picture.
struct Run {
  std::string key;    // in CSVs and JSON
  std::string label;  // for people
  ProfilePropagation result;
  SecularDrift measured;
};

// An element of a sample in edge units (km, deg), h and g continued past 0 and 360 deg from
// `previous` (the sample before), so that a drift reads as a line and not a saw.
std::array<double, element_count> edge_values(const Orbit& o, const std::array<double, element_count>* previous) {
  const std::array<double, element_count> si{o.a_m, o.e, o.i_rad, o.h_rad, o.g_rad};
  std::array<double, element_count> v{};
  for (const Element x : all_elements) v[index(x)] = to_edge_units(x, si[index(x)]);
  if (previous)
    for (const Element x : {Element::h, Element::g})
      v[index(x)] = units::continued_angle(v[index(x)], (*previous)[index(x)], 360.0);
  return v;
}

// The charge the run applied at a sample: its plan's history at the sample's mean anomaly (0 for
// SRP alone). The plan is the last one that began at or before the sample.
double applied_charge(const ProfilePropagation& run, const ElementSample& s) {
  const auto after = std::upper_bound(run.plans.begin(), run.plans.end(), s.time_s,
                                      [](double t, const ProfilePlan& plan) { return t < plan.start_time_s; });
  const ProfilePlan& plan = *std::prev(after);
  return plan.profile ? plan.profile->charge_C_kg(s.elements.mean_anomaly_rad) : 0.0;
}

std::string preamble(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& line : lines) out += "# " + line + "\n";
  return out;
}

std::string osculating_csv(const std::vector<Run>& runs, const std::vector<std::string>& lines) {
  std::string out = preamble(lines) +
                    fmt::format("# rows: the osculating elements {} times an orbit, for each run; h and g continue "
                                "past 0 and 360 deg; q_C_kg: the charge applied there\n",
                                runs.front().result.samples_per_orbit) +
                    "run,time_s,time_day,a_km,e,i_deg,h_deg,g_deg,M_deg,q_C_kg\n";
  for (const Run& run : runs) {
    std::optional<std::array<double, element_count>> previous;
    for (const ElementSample& s : run.result.samples) {
      const auto v = edge_values(s.elements.orbit, previous ? &*previous : nullptr);
      out += fmt::format("{},{},{},{},{},{},{},{},{},{}\n", run.key, s.time_s, s.time_s / seconds_per_day, v[0], v[1],
                         v[2], v[3], v[4], units::rad_to_deg(s.elements.mean_anomaly_rad),
                         without_negative_zero(applied_charge(run.result, s)));
      previous = v;
    }
  }
  return out;
}

std::string averaged_csv(const std::vector<Run>& runs, const std::vector<std::string>& lines) {
  std::string out = preamble(lines) +
                    "# rows: each orbit's time average of the osculating elements (the mean of its samples), at the "
                    "orbit's middle, for each run\n"
                    "run,orbit,time_s,time_day,a_km,e,i_deg,h_deg,g_deg\n";
  for (const Run& run : runs) {
    std::size_t orbit = 0;
    for (const ElementSample& s : run.result.orbit_averages()) {
      const auto v = edge_values(s.elements.orbit, nullptr);  // continued already
      out += fmt::format("{},{},{},{},{},{},{},{},{}\n", run.key, orbit++, s.time_s, s.time_s / seconds_per_day, v[0],
                         v[1], v[2], v[3], v[4]);
    }
  }
  return out;
}

// Three panels against time: h and g (deg) and a (km), each run's osculating elements thin and its
// orbit averages thick, so that the drift SRP causes stands beside the drift that remains.
std::string drift_script(const std::vector<Run>& runs, const std::vector<std::string>& title_lines, double days,
                         const std::filesystem::path& osculating, const std::filesystem::path& averaged,
                         const std::filesystem::path& png, const std::filesystem::path& svg) {
  constexpr std::array<const char*, 2> colours{"#7570b3", "#d95f02"};
  // Each panel: its element, its column in the averaged CSV, and where it stands (screen fractions).
  struct Panel {
    Element element;
    int column;
    double bottom, top;
  };
  constexpr std::array<Panel, 3> panels{{{Element::h, 8, 0.64, 0.86}, {Element::g, 9, 0.39, 0.61}, {Element::a, 5, 0.14, 0.36}}};
  std::string body = fmt::format("set multiplot title {} font ',10'\n", gnuplot_quote(fmt::format("{}", fmt::join(title_lines, "\n"))));
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const Panel& panel = panels[p];
    body += fmt::format("set tmargin at screen {}\nset bmargin at screen {}\nset ylabel {}\n", panel.top, panel.bottom,
                        gnuplot_quote(element_label(panel.element)));
    body += p + 1 == panels.size()
                ? "set xlabel 'time (days)'\nset key at screen 0.5, screen 0.05 center center vertical box\n"
                : "unset xlabel\nunset key\n";
    std::vector<std::string> curves;
    for (std::size_t r = 0; r < runs.size(); ++r) {
      // Time in days is column 3 of the osculating CSV, 4 of the averaged one (which has the orbit's
      // number before it), and so each element is one column further in the averaged CSV.
      curves.push_back(fmt::format("{} using 3:(strcol(1) eq '{}' ? ${} : NaN) with lines lw 0.6 lc rgb '{}' notitle",
                                   gnuplot_quote(osculating.string()), runs[r].key, panel.column - 1, colours[r]));
      curves.push_back(fmt::format("{} using 4:(strcol(1) eq '{}' ? ${} : NaN) with linespoints lw 2.5 pt 7 ps 0.5 "
                                   "lc rgb '{}' title {}",
                                   gnuplot_quote(averaged.string()), runs[r].key, panel.column, colours[r],
                                   gnuplot_quote(runs[r].label + ": orbit averages (thick), osculating (thin)")));
    }
    body += fmt::format("plot {}\n", fmt::join(curves, ", \\\n     "));
  }
  body += "unset multiplot";
  const std::string settings =
      fmt::format("set grid\nset format y '%.6g'\nset xrange [0:{:.17g}]\nset lmargin at screen 0.14\n"
                  "set rmargin at screen 0.97\n{}",
                  days, footnote_label(fmt::format("data in {} and {}", osculating.filename().string(),
                                                   averaged.filename().string())));
  return csv_picture_script(png, svg, picture_width_px, picture_height_px, settings, body);
}

nlohmann::json rates_json(const ElementRates& r) {
  nlohmann::json out;
  for (const Element x : all_elements) {
    const std::string key(element_info(x).symbol);
    out[key] = {{"si", r[x]}, {"si_unit", rate_unit(x).text}, {"user", user_rate(x, r[x]).value},
                {"user_unit", user_rate(x, r[x]).unit}};
  }
  return out;
}

// What the run starts from: the orbit and its setting, the charge and the shadow, from the flags
// or from a problem file.
struct Start {
  OrbitSetting setting;  // window.lo_rad: the sun's longitude at the start
  HeldSet held;
  ChargeFamily family = ChargeFamily::switched;
  ShadowModel shadow = ShadowModel::none;
  std::string source;           // for people: where the orbit comes from
  bool orbit_is_optimum = false;  // the optimizer's, in a problem file's box
};

// A refusal of the run named where its setting was given: a flag as typed (--hold as the user
// wrote the set), or the problem file's key (orbit.e, objective.hold; an element of its box's
// optimum said to be that); --orbits and the like are flags either way.
InputError named_where_given(const InputError& e, const PropagateOptions& opt, bool orbit_is_optimum) {
  const std::string& field = e.field();
  const bool orbit_key =
      std::any_of(all_elements.begin(), all_elements.end(), [&](Element x) { return element_key(x) == field; });
  if (!opt.problem_file.empty() && (orbit_key || field == "hold"))
    return InputError(fmt::format("{}: {}.{}{}", opt.problem_file, orbit_key ? "orbit" : "objective", field,
                                  orbit_key && orbit_is_optimum ? " (of the optimum in its box)" : ""),
                      e.value(), e.allowed());
  if (field == "hold") return InputError("--hold", opt.hold, e.allowed());
  return with_flag_names(e);
}

// The flags a problem file replaces.
constexpr std::array<const char*, 12> problem_file_flags{"--preset", "--dipole",   "--a-km",      "--e",
                                                         "--i-deg",  "--h-deg",    "--g-deg",     "--srp-accel",
                                                         "--theta-deg", "--hold", "--charge", "--shadow"};

Start start_from_flags(const CLI::App& cmd, const PropagateOptions& opt) {
  Start out;
  out.setting = read_orbit_flags(cmd, opt.orbit);
  if (out.setting.window.lo_rad != out.setting.window.hi_rad)
    throw InputError("--theta-deg", opt.orbit.theta, "one sun longitude, where the sun stands at the start (deg)");
  const HoldFlags hold = read_hold_flags(opt.hold, opt.charge);
  out.held = hold.held;
  out.family = hold.family;
  out.shadow = parse_shadow_model(opt.shadow, "--shadow");
  out.source = "the flags";
  return out;
}

// A problem file's orbit where every element is fixed, else the optimum `qbal optimize` finds in
// its box (a designer's next question: does it hold?); its environment, shadow and [objective]; the
// sun from the first longitude of its window. The plans are the secular laws' whatever the file's
// model (as with the flags): the charge profile is computed alike under every law set.
Start start_from_problem(const CLI::App& cmd, const PropagateOptions& opt) {
  for (const char* flag : problem_file_flags)
    if (cmd.count(flag))
      throw InputError(flag, "given with a problem file",
                       "only without FILE: the file sets the orbit, R_c, the dipole, the sun's longitude, the held "
                       "set, the charge and the shadow (edit it, or drop FILE and give them as flags)");
  const Problem problem = load_problem(opt.problem_file);
  const Objective& objective = problem.objective;
  if (objective.larger_single_element_charge)
    throw InputError(opt.problem_file + ": objective.minimize", "larger_single_element_charge",
                     "an objective that one charge history applies: hold and charge (the larger of two constant "
                     "charges names two histories, each holding one element)");
  Start out;
  out.setting.env = problem.env;
  out.setting.window = {problem.window.lo_rad, problem.window.lo_rad};
  out.held = objective.hold;
  out.family = objective.charge;
  out.shadow = problem.shadow;
  const bool fixed = std::all_of(all_elements.begin(), all_elements.end(),
                                 [&](Element x) { return problem.range(x).fixed(); });
  if (fixed) {
    std::array<double, element_count> x{};
    for (const Element el : all_elements) x[index(el)] = problem.range(el).lo;
    out.setting.orbit = orbit_at(x);
    out.source = fmt::format("{} (its fixed orbit)", opt.problem_file);
    return out;
  }
  OptimizeOptions options;
  options.on_stage = stage_lines(fmt::format("qbal propagate: optimizing {}: ", opt.problem_file));
  const Summary optimum = optimize(problem, options);
  // As qbal optimize fails: a solver's failure, not the user's input.
  if (!optimum.usable)
    throw std::runtime_error(fmt::format("qbal optimize found no usable orbit in the box of {} to propagate: {}",
                                         opt.problem_file, optimum.message));
  out.setting.orbit = optimum.orbit;
  out.orbit_is_optimum = true;
  out.source = fmt::format("{} (the optimum qbal optimize finds in its box: {:.6e} C/kg, {})", opt.problem_file,
                           optimum.objective_value.q_C_kg.value_or(0.0),
                           optimum.feasible ? fmt::format("within q_max = {} C/kg", problem.constraints.q_max_C_kg)
                                            : fmt::format("NOT FEASIBLE: above q_max = {} C/kg",
                                                          problem.constraints.q_max_C_kg));
  return out;
}

void run_propagate(const CLI::App& cmd, const PropagateOptions& opt) {
  // Before a problem file's optimizer runs: a typo costs no wait.
  if (opt.sun != "moving" && opt.sun != "fixed")
    throw InputError("--sun", opt.sun, "moving (one turn a year, default) or fixed (at the start's longitude all run)");
  const Start start = opt.problem_file.empty() ? start_from_flags(cmd, opt) : start_from_problem(cmd, opt);
  const OrbitSetting& setting = start.setting;
  const HeldSet& held = start.held;
  const ChargeFamily family = start.family;
  const ShadowModel shadow = start.shadow;
  const Objective objective = Objective::of_profile(held, family);

  ProfilePropagationSetup setup;
  setup.initial = setting.orbit;
  setup.env = setting.env;
  setup.family = family;
  setup.sun_longitude_rad = setting.window.lo_rad;
  setup.sun_longitude_rate_rad_s = opt.sun == "moving" ? sun_mean_motion_rad_s : 0.0;
  setup.shadow = shadow;
  setup.orbits = opt.orbits;
  setup.orbits_per_plan = opt.orbits_per_plan;
  setup.samples_per_orbit = opt.samples_per_orbit;

  StagedOutputs outputs(output_dir(opt.out, "", "propagate"), "--out");
  std::vector<Run> runs{{"srp_alone", "SRP alone", {}, {}},
                        {"srp_and_charge", fmt::format("SRP and the {} charge holding {}", to_string(family), held.to_string()), {}, {}}};
  {
    Progress progress("propagate plans", static_cast<std::size_t>(2 * opt.orbits / opt.orbits_per_plan));
    setup.plan_done = [&progress] { progress.advance(); };
    // The charged run first: a set that no history holds along the way is refused before the
    // other run is spent.
    for (Run* run : {&runs[1], &runs[0]}) {
      setup.held = run == &runs[0] ? std::nullopt : std::optional<HeldSet>(held);
      try {
        run->result = propagate_with_profile(setup);
      } catch (const InputError& e) {
        throw named_where_given(e, opt, start.orbit_is_optimum);
      }
      run->measured = fit_secular_drift(run->result.orbit_averages());
    }
  }
  const Run& alone = runs[0];
  const Run& with = runs[1];
  double least_peak = std::numeric_limits<double>::infinity(), largest_peak = 0.0;
  for (const ProfilePlan& plan : with.result.plans) {
    least_peak = std::min(least_peak, plan.profile->peak_C_kg);
    largest_peak = std::max(largest_peak, plan.profile->peak_C_kg);
  }
  const double duration_s = alone.result.samples.back().time_s;
  const std::string sun_text =
      opt.sun == "moving" ? fmt::format("sun from th = {} deg, moving {:.4f} deg/day", degrees_shown(setup.sun_longitude_rad),
                                        units::rad_to_deg(sun_mean_motion_rad_s) * seconds_per_day)
                          : fmt::format("sun fixed at th = {} deg", degrees_shown(setup.sun_longitude_rad));
  const std::vector<std::string> lines{
      fmt::format("qbal {} propagate: the Cartesian referee, SRP alone and SRP with the charge", QBAL_VERSION),
      fmt::format("orbit at t = 0 (osculating, M = 0): {}; from {}", orbit_text(setting.orbit), start.source),
      fmt::format("R_c = {} m/s^2; {}; {}", setting.env.srp_accel_m_s2, sun_text,
                  describe_model(LawSet::secular, setting.env.dipole, shadow, objective_key(objective))),
      fmt::format("{} orbits ({:.4g} days), the charge re-planned every {} orbits at the osculating elements; {} "
                  "samples per orbit; peak |q| {:.6e} to {:.6e} C/kg over the plans",
                  opt.orbits, duration_s / seconds_per_day, opt.orbits_per_plan, opt.samples_per_orbit, least_peak,
                  largest_peak),
      fmt::format("constants: {}", json_text(environment_json(setting.env)))};

  const std::string osculating = osculating_csv(runs, lines);
  const std::string averaged = averaged_csv(runs, lines);
  outputs.add("osculating.csv", osculating);
  outputs.add("averaged.csv", averaged);
  nlohmann::json record{{"qbal_version", QBAL_VERSION},
                        {"command", "propagate"},
                        {"orbit", orbit_json(setting.orbit)},
                        {"orbit_from", start.source},
                        {"law_set", to_string(LawSet::secular)},
                        {"dipole", to_string(setting.env.dipole)},
                        {"shadow", to_string(shadow)},
                        {"held", held.to_string()},
                        {"charge", to_string(family)},
                        {"objective", objective_key(objective)},
                        {"sun", {{"motion", opt.sun}, {"start_deg", degrees_shown(setup.sun_longitude_rad)},
                                 {"rate_deg_day", units::rad_to_deg(setup.sun_longitude_rate_rad_s) * seconds_per_day}}},
                        {"orbits", opt.orbits},
                        {"orbits_per_plan", opt.orbits_per_plan},
                        {"samples_per_orbit", opt.samples_per_orbit},
                        {"duration_s", duration_s},
                        {"peak_C_kg", {{"least", least_peak}, {"largest", largest_peak}}},
                        {"measured", {{"srp_alone", rates_json(alone.measured.rates())},
                                      {"srp_and_charge", rates_json(with.measured.rates())}}},
                        {"predicted", {{"srp_alone", rates_json(alone.result.predicted_srp)},
                                       {"srp_and_charge", rates_json(with.result.predicted_residual)}}},
                        {"environment", environment_json(setting.env)}};
  record["orbit"]["mean_anomaly_deg"] = 0.0;  // the run starts at perigee
  if (!opt.no_picture) {
    const std::vector<std::string> title{
        "h, g and a with SRP alone and with the charge: the drift SRP causes, and the drift that remains", lines[1],
        fmt::format("R_c = {} m/s^2; {}", setting.env.srp_accel_m_s2, sun_text),
        describe_model(LawSet::secular, setting.env.dipole, shadow, objective_key(objective)),
        fmt::format("{} orbits, re-planned every {}; peak |q| {:.6e} to {:.6e} C/kg over the plans", opt.orbits,
                    opt.orbits_per_plan, least_peak, largest_peak)};
    outputs.render(drift_script(runs, title, duration_s / seconds_per_day, outputs.scratch_file("osculating.csv", osculating),
                                outputs.scratch_file("averaged.csv", averaged), outputs.picture("drift.png"),
                                outputs.picture("drift.svg")));
  }
  outputs.add("propagate.json", json_text(record, 2) + "\n");
  const auto written = outputs.commit();

  if (opt.json) {
    fmt::print("{}\n", json_text(record, 2));
    return;
  }
  for (std::size_t k = 1; k < 4; ++k) fmt::print("{}\n", lines[k]);
  fmt::print("\nsecular drift: measured, a line through the orbit averages; predicted, the same line through the\n"
             "path the plans' secular rates make:\n");
  constexpr auto row = "  {:<8}{:>16}{:>16}{:>18}{:>18}  {}\n";
  fmt::print(row, "element", "SRP alone", "predicted", "with charge", "predicted", "unit");
  for (const Element x : all_elements) {
    const auto user = [&](double si) { return fmt::format("{:.6g}", user_rate(x, si).value); };
    std::string note;
    if (held.contains(x)) {
      const double share = std::abs(with.measured.rates()[x] / alone.measured.rates()[x]);
      note = std::isfinite(share) ? fmt::format("   held: {:.3g}% of SRP's", 100.0 * share) : "   held";
    }
    fmt::print(row, element_info(x).symbol, user(alone.measured.rates()[x]), user(alone.result.predicted_srp[x]),
               user(with.measured.rates()[x]), user(with.result.predicted_residual[x]),
               std::string(user_rate(x, 0.0).unit) + note);
  }
  std::vector<std::string> names;
  for (const auto& path : written) names.push_back(path.filename().string());
  fmt::print("\nwrote {} in {}\n", fmt::join(names, ", "), outputs.directory().string());
}

}  // namespace

void register_propagate_command(CLI::App& app) {
  auto opt = std::make_shared<PropagateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "propagate",
      "Propagate an orbit with and without the charge: integrate the Cartesian equations of motion\n"
      "(two-body gravity, SRP, the Lorentz force of the co-rotating dipole) twice, with SRP alone and\n"
      "with SRP and the least-peak charge history holding --hold, applied as a function of the\n"
      "osculating mean anomaly and re-planned every --orbits-per-plan orbits at the osculating\n"
      "elements, the sun moving. Prints the\n"
      "secular drift of a, e, i, h, g measured in each run beside the drift predicted, and writes\n"
      "osculating.csv, averaged.csv (each orbit's time average), drift.png and .svg (h, g and a against\n"
      "time, with and without the charge) and propagate.json. Examples:\n"
      "  qbal propagate --preset leo --e 0.05 --h-deg 40.107 --g-deg 63.025 --hold h,g --orbits 30\n"
      "  qbal propagate problems/leo_hold_node_perigee.toml --orbits 30     (its optimum)");
  cmd->add_option("FILE", opt->problem_file,
                  "a problem file (docs/problems.md) instead of the orbit flags: its orbit where every element\n"
                  "is fixed, else the optimum qbal optimize finds in its box (said to be feasible or not);\n"
                  "its environment (R_c, the dipole, the constants), shadow, [objective] hold and charge, and\n"
                  "the sun from its window's first longitude. The plans are secular whatever its model.")
      ->type_name("FILE");
  add_orbit_flags(*cmd, opt->orbit, "sun true longitude at the start (deg); default 0");
  cmd->add_option("--hold", opt->hold, "elements the charge holds, e.g. h,g (default)");
  cmd->add_option("--charge", opt->charge, "switched (default, any set) | constant (one element)");
  cmd->add_option("--shadow", opt->shadow,
                  "the Earth's shadow on SRP: none (default) | cylindrical | conical, in the run and in the plans");
  cmd->add_option("--sun", opt->sun,
                  "moving (default: smoothly, one turn a year; each plan's history is for the sun at the plan's\n"
                  "middle) | fixed (at the start's longitude, --theta-deg or FILE's, all run)");
  add_integer_option(*cmd, "--orbits", opt->orbits, "orbits to run (default 30), a multiple of --orbits-per-plan", 2,
                     max_propagation_orbits);
  add_integer_option(*cmd, "--orbits-per-plan", opt->orbits_per_plan,
                     "orbits between re-plans of the charge (default 2, at least 2)", 2, max_propagation_orbits);
  add_integer_option(*cmd, "--samples-per-orbit", opt->samples_per_orbit,
                     "osculating samples per orbit in the CSV and the orbit averages the drift is measured on\n"
                     "(default 36, at least 8: an orbit's average of S samples cancels the wobble's harmonics\n"
                     "below S, and at large e the wobble has many)",
                     8, 1000);
  add_out_option(*cmd, opt->out, "");
  cmd->add_flag("--no-picture", opt->no_picture, "write the CSVs and JSON only (no gnuplot)");
  cmd->add_flag("--json", opt->json, "print propagate.json instead of the table");
  cmd->callback([cmd, opt] { run_propagate(*cmd, *opt); });
}

}  // namespace qbal::cli

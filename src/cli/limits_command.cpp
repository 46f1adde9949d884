// qbal limits: constraint-limit studies of a problem file (docs/limits.md). Either the technology
// limit q_max is swept over a range (feasibility, the role of q_max and the other active
// constraints at the optimum, the feasible fraction of the box), or the least peak charge is traced
// against one orbit element. Each writes a CSV, a JSON record and a plot (PNG and SVG).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "commands.hpp"
#include "farm.hpp"
#include "mpi_world.hpp"
#include "typed_option.hpp"
#include "output.hpp"
#include "progress.hpp"
#include "qbal/errors.hpp"
#include "qbal/evaluation.hpp"
#include "qbal/limits_study.hpp"
#include "qbal/number_text.hpp"
#include "qbal/vanishing_drift.hpp"
#include "summary_json.hpp"
#include "workflow_outputs.hpp"

namespace qbal::cli {

namespace {

// Guards against a mistyped size: every sampled orbit stays in memory (about 60 bytes each).
constexpr std::uint64_t max_samples = 5'000'000;
constexpr std::uint64_t max_steps = 100'000;
// The q_max picture has two panels and their keys to the right of them (gnuplot does not draw an
// opaque key in multiplot mode, so a key inside a panel would be crossed by its curves).
constexpr int limits_picture_width = 1350;
constexpr int limits_picture_height = 950;
constexpr int sweep_picture_width = 1100;
constexpr int sweep_picture_height = 800;

struct LimitsCommandOptions {
  std::string file;
  std::string q_max;
  std::string sweep;
  std::string range;
  int steps = 40;
  bool log = false;
  long long samples = 20000;
  int threads = 0;
  int workers = 0;
  std::uint64_t seed = 0;
  bool seed_given = false;
  std::string pipeline;
  std::string out;  // output_dir() says where, when empty
  bool json = false;
  bool no_picture = false;
};

// "LO:HI" as two numbers; throws InputError naming `flag`.
std::pair<double, double> flag_range(std::string_view text, std::string_view flag, std::string_view example) {
  if (const auto range = parse_number_range(text)) return *range;
  throw InputError(std::string(flag), std::string(text), fmt::format("a range LO:HI of two numbers, e.g. {}", example));
}


OptimizeOptions optimize_options(const LimitsCommandOptions& opt) {
  OptimizeOptions o;
  if (!opt.pipeline.empty()) {
    try {
      o.pipeline = parse_pipeline(opt.pipeline);
    } catch (const InputError& e) {
      throw InputError("--pipeline", e.value(), e.allowed());  // the flag the user typed
    }
  }
  if (opt.seed_given) o.seed = opt.seed;
  return o;
}

std::string spacing_name(bool log_spacing) { return log_spacing ? "log" : "linear"; }

// A CSV field, quoted when it holds a separator, a quote or a line break.
std::string csv_field(std::string_view text) {
  if (text.find_first_of(",\"\n") == std::string_view::npos) return std::string(text);
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c == '\n' ? ' ' : c;
  }
  return out + "\"";
}

// The optimum's constraints other than q_max, whose role a q_max sweep gives per point.
std::vector<ConstraintReport> constraints_but_q_max(const Summary& s) {
  std::vector<ConstraintReport> out;
  std::copy_if(s.constraints.begin(), s.constraints.end(), std::back_inserter(out),
               [](const ConstraintReport& c) { return c.kind != ConstraintKind::q_max; });
  return out;
}

std::string orbit_text(const Summary& s) {
  const auto& x = s.orbit_edge_units;
  return fmt::format("a = {:.6g} km, e = {:.4g}, i = {:.4g} deg, h = {:.4g} deg, g = {:.4g} deg", x[0], x[1], x[2], x[3], x[4]);
}


std::string constants_text(const Environment& env) {
  return fmt::format("R_c = {} m/s^2, mu = {} km^3/s^2, B0 = {} T km^3, omega_E = {} rad/s, obliquity = {} deg, "
                     "Earth radius = {} km",
                     env.srp_accel_m_s2, env.mu_m3_s2 / 1e9, env.dipole_T_m3 / 1e9, env.earth_rotation_rad_s,
                     degrees_shown(env.obliquity_rad), units::m_to_km(env.earth_radius_m));
}

// The lines every CSV of this command starts with: what, from where, under which model.
std::string csv_preamble(const Problem& problem, std::string_view what, std::string_view record_name) {
  return fmt::format(
      "# qbal {} limits: {}; {} records everything\n"
      "# problem: {} ({})\n"
      "# {}; {}; perigee altitude >= {} km\n"
      "# constants: {}\n",
      QBAL_VERSION, what, record_name, problem.source, problem.name, describe_model(problem),
      describe_window(problem.window),
      units::m_to_km(problem.constraints.perigee_altitude_min_m), constants_text(problem.env));
}

// The optimum as found; wall time is left out so that the same input gives the same record.
nlohmann::json optimum_json(const Summary& s, const std::vector<ConstraintReport>& constraints) {
  return {{"status", to_string(s.status)},
          {"usable", s.usable},
          {"message", s.message},
          {"pipeline", s.pipeline},
          {"seed", s.seed},
          {"objective", objective_key(s.objective)},
          {"least_peak_C_kg", json_or_null(s.objective_value.q_C_kg)},
          {"least_peak_status", to_string(s.objective_value.status)},
          {"peaks_at_optimum_C_kg", peaks_json(s.peaks)},
          {"orbit", orbit_json(s)},
          {"constraints", constraints_json(constraints)},
          {"evaluations", s.evaluations},
          {"srp_drift", srp_drift_json(s.srp_drift_vanishes, s.srp_scale_C_kg)},
          {"verification", verification_json(s.verification)}};
}

// A number for a gnuplot datablock: NaN marks a missing value, which gnuplot skips.
std::string plot_number(const std::optional<double>& value) {
  return value && std::isfinite(*value) ? fmt::format("{:.17g}", *value) : std::string("NaN");
}

std::string footnote(const Problem& problem, std::string_view method, std::string_view record_name) {
  return fmt::format("qbal {} · {} · everything in {}\n{}\n{}", QBAL_VERSION, describe_model(problem), record_name,
                     constants_text(problem.env), method);
}

// Tic marks for a log x axis over [lo, hi]: gnuplot labels only powers of ten, which leaves a range
// shorter than a decade or two (7000..42164 km) with one label or none.
std::string log_axis_tics(double lo, double hi) {
  const double decades = std::log10(hi / lo);
  const std::vector<double> mantissas = decades >= 3.0  ? std::vector<double>{1.0}
                                        : decades > 1.2 ? std::vector<double>{1.0, 2.0, 5.0}
                                                        : std::vector<double>{1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0};
  std::vector<double> tics;
  for (int k = static_cast<int>(std::floor(std::log10(lo))); k <= static_cast<int>(std::ceil(std::log10(hi))); ++k)
    for (const double m : mantissas) {
      const double v = m * std::pow(10.0, k);
      if (v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9)) tics.push_back(v);
    }
  if (tics.size() < 2) tics = {lo, hi};
  std::vector<std::string> items;
  for (const double v : tics) items.push_back(fmt::format("{:.17g}", v));
  return fmt::format("set xtics ({})\n", fmt::join(items, ", "));
}

// A dashed vertical line at x on the next plot and its key entry, if x lies in [lo, hi].
struct VerticalMarker {
  std::string setup;      // `set arrow` commands
  std::string key_entry;  // ", keyentry ..." for the plot command
};
VerticalMarker vertical_marker(int tag, double x, double lo, double hi, std::string_view colour, std::string_view text) {
  if (!(x >= lo && x <= hi)) return {};
  return {fmt::format("set arrow {} from {:.17g}, graph 0 to {:.17g}, graph 1 nohead dt 2 lw 2 lc rgb '{}' back\n", tag, x,
                      x, colour),
          fmt::format(", \\\n     keyentry with lines dt 2 lw 2 lc rgb '{}' title {}", colour, gnuplot_quote(text))};
}

// ---------------------------------------------------------------- q_max study

constexpr std::string_view one_run_note =
    "one optimize() run serves every q_max: the least peak does not depend on q_max (q_max is not a constraint of the "
    "search), only whether it is feasible does";

std::string fraction_method(const LimitsStudy& study) {
  return fmt::format(
      "feasible fraction: {} points drawn independently and uniformly from the box (mt19937_64, seed {}), each "
      "evaluated once with the exact peak; the share whose perigee meets the limit and whose peak is <= q_max (the "
      "same points for every q_max); error: binomial standard error sqrt(f (1 - f) / N) and the exact {:g}% "
      "Clopper-Pearson interval",
      study.sample.orbits.size(), study.sample.seed, 100.0 * fraction_confidence);
}

std::string limits_csv(const Problem& problem, const LimitsStudy& study, const ValueSweep& sweep,
                       const std::string& record_name) {
  const Summary& s = study.optimum;
  std::string out = csv_preamble(
      problem,
      fmt::format("the technology limit q_max swept over {}..{} C/kg ({} values, {} spacing)", sweep.lo, sweep.hi,
                  sweep.steps, spacing_name(sweep.log_spacing)),
      record_name);
  out += fmt::format("# optimum: {}; optimize(): pipeline {}, seed {}, status {}\n", one_run_note, s.pipeline, s.seed,
                     to_string(s.status));
  out += fmt::format("# {}\n", fraction_method(study));
  out += fmt::format("# q_max_role: slack | binding (least peak within {} q_max below q_max) | blocks (least peak "
                     "above q_max) | no_usable_optimum; active_constraints: at the optimum, ';'-separated\n",
                     active_tolerance);
  out += "q_max_C_kg,feasible,q_max_role,active_constraints,least_peak_C_kg,a_km,e,i_deg,h_deg,g_deg,"
         "feasible_fraction,fraction_standard_error,fraction_ci95_lo,fraction_ci95_hi,feasible_samples,samples\n";
  const std::string least = least_peak_C_kg(s) ? fmt::format("{}", *least_peak_C_kg(s)) : std::string();
  const auto& x = s.orbit_edge_units;
  const std::string orbit = s.usable ? fmt::format("{:.12g},{:.12g},{:.12g},{:.12g},{:.12g}", x[0], x[1], x[2], x[3], x[4])
                                     : std::string(",,,,");
  for (const ChargeLimitPoint& p : study.points) {
    const FractionEstimate& f = p.fraction;
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}\n", p.q_max_C_kg, p.feasible ? "true" : "false",
                       to_string(p.role), active_constraints_text(p.constraints, ";"), least, orbit, f.fraction,
                       f.standard_error, f.lower, f.upper, f.feasible, f.samples);
  }
  return out;
}

nlohmann::json limits_record(const Problem& problem, const LimitsStudy& study, const ValueSweep& sweep) {
  nlohmann::json record = problem_record(problem);
  record["command"] = "limits";
  record["study"] = "q_max";
  // The file's q_max plays no part: every value of the sweep replaces it.
  record["problem_file_q_max_C_kg"] = record["q_max_C_kg"];
  record.erase("q_max_C_kg");
  record["q_max_sweep_C_kg"] = {{"lo", sweep.lo}, {"hi", sweep.hi}, {"steps", sweep.steps}, {"spacing", spacing_name(sweep.log_spacing)}};
  record["optimum"] = optimum_json(study.optimum, constraints_but_q_max(study.optimum));
  record["optimum"]["note"] = std::string(one_run_note) + "; q_max's role is given per point";
  nlohmann::json by_status = nlohmann::json::object();
  for (const SampledOrbit& o : study.sample.orbits) {
    auto& n = by_status[std::string(to_string(o.status))];
    n = n.is_null() ? 1 : n.get<std::size_t>() + 1;
  }
  record["method"] = {
      {"optimum", one_run_note},
      {"feasible_fraction", fraction_method(study)},
      {"sampling", "independent uniform points of the box (free elements uniform over their ranges), mt19937_64"},
      {"seed", study.sample.seed},
      {"samples", study.sample.orbits.size()},
      {"error", "binomial standard error sqrt(f (1 - f) / N); exact Clopper-Pearson interval"},
      {"confidence", fraction_confidence}};
  record["sample"] = {{"seed", study.sample.seed},
                      {"count", study.sample.orbits.size()},
                      {"by_status", by_status},
                      {"least_sampled_peak_C_kg", json_or_null(study.least_sampled_peak_C_kg)},
                      {"sample_beats_optimum", study.sample_beats_optimum}};
  nlohmann::json points = nlohmann::json::array();
  for (const ChargeLimitPoint& p : study.points)
    points.push_back({{"q_max_C_kg", p.q_max_C_kg},
                      {"feasible", p.feasible},
                      {"q_max_role", to_string(p.role)},
                      {"active_constraints", active_constraint_names(p.constraints)},
                      {"feasible_fraction",
                       {{"fraction", p.fraction.fraction},
                        {"standard_error", p.fraction.standard_error},
                        {"ci95", {p.fraction.lower, p.fraction.upper}},
                        {"feasible", p.fraction.feasible},
                        {"samples", p.fraction.samples}}}});
  record["points"] = points;
  return record;
}

nlohmann::json render_limits_picture(StagedOutputs& outputs, const std::string& stem, const Problem& problem,
                                     const LimitsStudy& study, const ValueSweep& sweep) {
  const std::optional<double> least = least_peak_C_kg(study.optimum);
  std::string data = "$points << EOD\n";
  for (const ChargeLimitPoint& p : study.points)
    data += fmt::format("{:.17g} {} {} {:.17g} {:.17g} {:.17g}\n", p.q_max_C_kg, plot_number(least), p.feasible ? 1 : 0,
                        p.fraction.fraction, p.fraction.lower, p.fraction.upper);
  data += "EOD\n";
  const std::string objective(objective_key(problem.objective));
  const std::string title = fmt::format(
      "qbal limits: the technology limit q_max against {}\n{} over {}; perigee altitude >= {:g} km\n{}",
      problem.name, describe_model(problem), describe_window(problem.window),
      units::m_to_km(problem.constraints.perigee_altitude_min_m),
      least ? fmt::format("least {} = {:.4e} C/kg at {}\n(one optimize() run: the least peak does not depend on q_max)",
                          objective, *least, orbit_text(study.optimum))
            : fmt::format("no usable optimum ({} at the optimizer's best orbit): no q_max makes the problem feasible",
                          format_charge(study.optimum.objective_value)));
  const bool limit_shown = technology_limit_C_kg >= sweep.lo && technology_limit_C_kg <= sweep.hi;
  const VerticalMarker limit = vertical_marker(1, technology_limit_C_kg, sweep.lo, sweep.hi, "#444444",
                                               fmt::format("{} C/kg: the technology limit", technology_limit_C_kg));
  const VerticalMarker optimum =
      least ? vertical_marker(2, *least, sweep.lo, sweep.hi, "#1a9850", "least peak: feasible to its right")
            : VerticalMarker{};
  const double charge_lo = std::min(sweep.lo, least.value_or(sweep.lo)) / 3.0;
  const double charge_hi = std::max(sweep.hi, least.value_or(sweep.hi)) * 3.0;
  const std::string method = fmt::format("feasible fraction: {} independent uniform points of the box, seed {}; band: "
                                         "exact {:g}% Clopper-Pearson interval",
                                         study.sample.orbits.size(), study.sample.seed, 100.0 * fraction_confidence);
  const std::string body = fmt::format(
      R"(set multiplot title {title}
set lmargin at screen 0.08
set rmargin at screen 0.62
{logx}set xrange [{lo:.17g}:{hi:.17g}]
set grid
set tics out
set key at screen 0.635, graph 1 left top Left reverse box
set format x '{xformat}'
set label 10 {footnote} at screen 0.01, screen 0.05 font ',8'
set tmargin at screen 0.84
set bmargin at screen 0.53
set logscale y
set yrange [{charge_lo:.17g}:{charge_hi:.17g}]
set format y '%.0e'
set ylabel 'charge (C/kg)'
unset xlabel
{markers}plot $points using 1:1 with lines lw 1.5 dt 3 lc rgb '#777777' title 'y = q_max: feasible on or below it', \
     $points using 1:($3 == 1 ? $2 : NaN) with linespoints pt 7 ps 0.9 lw 2 lc rgb '#1a9850' title 'least {objective}, feasible', \
     $points using 1:($3 == 0 ? $2 : NaN) with linespoints pt 6 ps 0.9 lw 2 lc rgb '#d73027' title 'least {objective}, infeasible: q_max blocks'{keys}
unset label 10
set tmargin at screen 0.46
set bmargin at screen 0.15
unset logscale y
set format y '%.1f'
set yrange [0:1]
set ylabel 'feasible fraction of the box'
set xlabel {xlabel}
plot $points using 1:5:6 with filledcurves lc rgb '#9ecae1' fs transparent solid 0.6 title {band}, \
     $points using 1:4 with linespoints pt 7 ps 0.6 lw 2 lc rgb '#08519c' title {fraction}{keys}
unset multiplot
)",
      fmt::arg("title", gnuplot_quote(title)),
      fmt::arg("logx", sweep.log_spacing ? "set logscale x\n" + log_axis_tics(sweep.lo, sweep.hi) : ""),
      fmt::arg("lo", sweep.lo), fmt::arg("hi", sweep.hi), fmt::arg("xformat", sweep.log_spacing ? "%.0e" : "%g"),
      fmt::arg("charge_lo", charge_lo), fmt::arg("charge_hi", charge_hi), fmt::arg("markers", limit.setup + optimum.setup),
      fmt::arg("keys", limit.key_entry + optimum.key_entry), fmt::arg("objective", objective),
      fmt::arg("footnote", gnuplot_quote(footnote(problem, method, stem + ".json"))),
      fmt::arg("xlabel",
               gnuplot_quote(fmt::format("q_max (C/kg){}{}", sweep.log_spacing ? ", log scale" : "",
                                         limit_shown ? "" : fmt::format("; {} C/kg lies outside this range", technology_limit_C_kg)))),
      fmt::arg("band", gnuplot_quote(fmt::format("{:g}% Clopper-Pearson interval", 100.0 * fraction_confidence))),
      fmt::arg("fraction", gnuplot_quote(fmt::format("feasible fraction ({} samples, seed {})",
                                                     study.sample.orbits.size(), study.sample.seed))));
  const PictureFiles files{outputs.picture(stem + ".png"), outputs.picture(stem + ".svg"), limits_picture_width, limits_picture_height};
  outputs.render(png_and_svg(files, "set encoding utf8\n" + data, body));
  return {{"files", {stem + ".png", stem + ".svg"}},
          {"width_px", limits_picture_width},
          {"height_px", limits_picture_height},
          {"technology_limit_marked", limit_shown}};
}

void print_limits(const Problem& problem, const LimitsStudy& study) {
  const std::string objective(objective_key(problem.objective));
  fmt::print("qbal limits: {} ({})\n{} over {}\n", problem.name, problem.source, describe_model(problem),
             describe_window(problem.window));
  if (const auto least = least_peak_C_kg(study.optimum)) {
    fmt::print("least {} = {:.6e} C/kg at {}; active there: {}\n", objective, *least, orbit_text(study.optimum),
               active_constraints_text(constraints_but_q_max(study.optimum), ", "));
    fmt::print("feasible exactly for q_max >= {:.6e} C/kg; below it q_max blocks\n", *least);
    if (study.optimum.srp_drift_vanishes)
      fmt::print("note: {}\n", describe_vanishing_drift(*least, *study.optimum.srp_scale_C_kg, window_in_any_front));
  } else {
    fmt::print("no usable optimum, so no q_max makes the problem feasible: {}\n", study.optimum.message);
  }
  fmt::print("({})\n{}\n", one_run_note, fraction_method(study));
  fmt::print("{:>14}  {:<8}  {:<17}  {:>9}  {:>9}  {}\n", "q_max (C/kg)", "feasible", "q_max role", "fraction",
             "std err", "95% interval");
  for (const ChargeLimitPoint& p : study.points)
    fmt::print("{:>14.6e}  {:<8}  {:<17}  {:>9.5f}  {:>9.5f}  [{:.5f}, {:.5f}]\n", p.q_max_C_kg, p.feasible ? "yes" : "no",
               to_string(p.role), p.fraction.fraction, p.fraction.standard_error, p.fraction.lower, p.fraction.upper);
}

void warn_if_sample_beats_optimum(const LimitsStudy& study) {
  if (!study.sample_beats_optimum) return;
  fmt::print(stderr,
             "qbal: warning: a sampled orbit needs {:.6e} C/kg, less than the optimizer's least peak ({}): the optimizer "
             "missed the global minimum, so between the two the feasible fraction is positive while the problem is "
             "reported infeasible; try another --pipeline or --seed\n",
             *study.least_sampled_peak_C_kg,
             least_peak_C_kg(study.optimum) ? fmt::format("{:.6e} C/kg", *least_peak_C_kg(study.optimum)) : "none usable");
}

void run_q_max_study(const LimitsCommandOptions& opt, const Problem& problem) {
  const auto [lo, hi] = flag_range(opt.q_max, "--q-max", "1e-5:0.1");
  const ValueSweep sweep{lo, hi, static_cast<std::size_t>(opt.steps), opt.log};
  validate(sweep, "--q-max");
  if (!(lo > 0.0)) throw InputError("--q-max", opt.q_max, "a range LO:HI of charges with 0 < LO < HI (C/kg)");
  const OptimizeOptions optimize = optimize_options(opt);
  // Only once the input is checked, so that every rank refuses a bad one alike: under mpirun rank 0
  // runs the study alone (one optimize() run, and its sample on threads) and writes it; the other
  // ranks wait for its stop.
  MpiWorld world;
  if (world.serves([](std::size_t) -> std::string { throw InternalError("limits --q-max sends no row to a rank"); }))
    return;
  StagedOutputs outputs(output_dir(opt.out, opt.file, "limits"), "--out");

  LimitsStudyOptions options;
  options.q_max_C_kg = sweep;
  options.samples = static_cast<std::size_t>(opt.samples);
  options.threads = static_cast<unsigned>(opt.threads);
  options.optimize = optimize;
  Progress progress("limits", options.samples);
  options.optimize.on_stage = [&progress](std::string_view stage, double) {
    try {
      progress.stage(fmt::format("optimize: {}", stage));
    } catch (...) {
      // A progress line that cannot be printed must not stop the solver (on_stage must not throw).
    }
  };
  // Progress::stage prints at once (it is not throttled): name the stage once, on the first block.
  options.on_orbits_done = [&progress, announced = false](std::size_t n) mutable {
    if (!announced) progress.stage("sampling the box");
    announced = true;
    progress.advance(n);
  };
  const LimitsStudy study = limits_study(problem, options);

  const std::string stem = "limits_q_max";
  nlohmann::json record = limits_record(problem, study, sweep);
  record["columns"] = {
      {"q_max_C_kg", "the technology limit (C/kg)"},
      {"feasible", "true when the least peak is <= q_max, else false"},
      {"q_max_role", "slack | binding | blocks | no_usable_optimum"},
      {"active_constraints", "constraints active at the optimum with this q_max, ';'-separated"},
      {"least_peak_C_kg", "the optimum's peak charge (C/kg), the same for every q_max"},
      {"a_km,e,i_deg,h_deg,g_deg", "the optimum's orbit (km, deg)"},
      {"feasible_fraction", "share of the sampled orbits that are feasible at this q_max"},
      {"fraction_standard_error", "sqrt(f (1 - f) / N)"},
      {"fraction_ci95_lo,fraction_ci95_hi", "exact 95% Clopper-Pearson interval"},
      {"feasible_samples,samples", "the counts"}};
  outputs.add(stem + ".csv", limits_csv(problem, study, sweep, stem + ".json"));
  if (!opt.no_picture) record["picture"] = render_limits_picture(outputs, stem, problem, study, sweep);
  outputs.add(stem + ".json", json_text(record, 2) + "\n");
  const auto written = outputs.commit();
  warn_if_sample_beats_optimum(study);
  if (opt.json) {
    fmt::print("{}\n", json_text(record, 2));
    return;
  }
  print_limits(problem, study);
  for (const auto& path : written) fmt::print("wrote {}\n", path.string());
}

// ---------------------------------------------------------------- element sweep

struct ResolvedSweep {
  Element element;
  ValueSweep values;  // SI
};

ResolvedSweep resolve_sweep(const LimitsCommandOptions& opt, const Problem& problem) {
  const Element element = parse_element(opt.sweep, "--sweep");
  const ElementRange range = varied_range(problem, element, opt.sweep, "--sweep", opt.range, "--range");
  const std::size_t steps = static_cast<std::size_t>(opt.steps);
  const std::string_view field = opt.range.empty() ? "--sweep" : "--range";
  // Checked in the units the user typed, so that messages show km and degrees.
  validate(ValueSweep{to_edge_units(element, range.lo), to_edge_units(element, range.hi), steps, opt.log}, field);
  validate(MapAxis{element, range, steps}, field);
  return {element, {range.lo, range.hi, steps, opt.log}};
}

std::string sweep_csv(const Problem& problem, const ElementSweep& sweep, const std::string& record_name) {
  const std::string key(element_key(sweep.element));
  std::string out = csv_preamble(
      problem,
      fmt::format("the least {} against {} over {:g}..{:g} ({} values, {} spacing), the other free elements optimized at "
                  "each value; feasible: least peak <= q_max = {} C/kg",
                  objective_key(problem.objective), key, to_edge_units(sweep.element, sweep.values.lo),
                  to_edge_units(sweep.element, sweep.values.hi), sweep.values.steps, spacing_name(sweep.values.log_spacing),
                  problem.constraints.q_max_C_kg),
      record_name);
  out += "# status: the optimizer's termination, or refused (why in note); empty charge: no usable optimum\n";
  out += fmt::format("{},least_peak_C_kg,feasible,active_constraints,status,orbit_a_km,orbit_e,orbit_i_deg,orbit_h_deg,"
                     "orbit_g_deg,note\n",
                     key);
  for (const ElementSweepPoint& p : sweep.points) {
    out += fmt::format("{:.12g},", to_edge_units(sweep.element, p.value_si));
    if (!p.optimum) {
      out += fmt::format(",false,,refused,,,,,,{}\n", csv_field(p.refused));
      continue;
    }
    const Summary& s = *p.optimum;
    const auto& x = s.orbit_edge_units;
    out += fmt::format("{},{},{},{},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{}\n",
                       least_peak_C_kg(s) ? fmt::format("{}", *least_peak_C_kg(s)) : std::string(), s.feasible ? "true" : "false",
                       active_constraints_text(s.constraints, ";"), to_string(s.status), x[0], x[1], x[2], x[3], x[4],
                       s.usable ? std::string() : csv_field(s.message));
  }
  return out;
}

nlohmann::json sweep_record(const Problem& problem, const ElementSweep& sweep) {
  nlohmann::json record = problem_record(problem);
  const Element el = sweep.element;
  record["command"] = "limits";
  record["study"] = "sweep";
  record["sweep"] = {{"element", element_key(el)},
                     {"label", element_label(el)},
                     {"lo", to_edge_units(el, sweep.values.lo)},
                     {"hi", to_edge_units(el, sweep.values.hi)},
                     {"steps", sweep.values.steps},
                     {"spacing", spacing_name(sweep.values.log_spacing)}};
  record["method"] = {
      {"sweep", fmt::format("{} fixed at each value; optimize() ranges the other free elements over the problem's box",
                            element_key(el))},
      {"feasible", "least peak <= the problem file's q_max_C_kg"}};
  nlohmann::json points = nlohmann::json::array();
  for (const ElementSweepPoint& p : sweep.points) {
    nlohmann::json point{{std::string(element_key(el)), to_edge_units(el, p.value_si)}};
    if (p.optimum) {
      point["feasible"] = p.optimum->feasible;
      point["active_constraints"] = active_constraint_names(p.optimum->constraints);
      point["optimum"] = optimum_json(*p.optimum, p.optimum->constraints);
    } else {
      point["feasible"] = false;
      point["refused"] = p.refused;
    }
    points.push_back(point);
  }
  record["points"] = points;
  return record;
}

nlohmann::json render_sweep_picture(StagedOutputs& outputs, const std::string& stem, const Problem& problem,
                                    const ElementSweep& sweep) {
  const Element el = sweep.element;
  std::string data = "$points << EOD\n";
  std::size_t refused = 0;
  for (const ElementSweepPoint& p : sweep.points) {
    if (!p.optimum) ++refused;
    const std::optional<double> least = p.optimum ? least_peak_C_kg(*p.optimum) : std::nullopt;
    data += fmt::format("{:.17g} {} {}\n", to_edge_units(el, p.value_si), plot_number(least),
                        p.optimum && p.optimum->feasible ? 1 : 0);
  }
  data += "EOD\n";
  const double q_max = problem.constraints.q_max_C_kg;
  const std::string objective(objective_key(problem.objective));
  const std::string title = fmt::format(
      "qbal limits: least {} against {}, the other free elements optimized at each value\n{}\n{}; "
      "{}; perigee altitude >= {:g} km",
      objective, element_label(el), problem.name, describe_model(problem), describe_window(problem.window), units::m_to_km(problem.constraints.perigee_altitude_min_m));
  const std::string body = fmt::format(
      R"(set title {title}
{logx}set xrange [{lo:.17g}:{hi:.17g}]
set logscale y
set format y '%.0e'
set grid
set tics out
set key at screen 0.5, screen 0.165 center top horizontal maxcols 2 box
set xlabel {xlabel}
set ylabel 'least {objective} (C/kg), log scale'
set bmargin at screen 0.26
set label 10 {footnote} at screen 0.01, screen 0.05 font ',8'
plot {q_max:.17g} with lines lw 2 dt 2 lc rgb '#444444' title {q_max_title}, \
     $points using 1:2 with lines lw 1.5 lc rgb '#999999' notitle, \
     $points using 1:($3 == 1 ? $2 : NaN) with points pt 7 ps 1.0 lc rgb '#1a9850' title 'feasible (least peak <= q_max)', \
     $points using 1:($3 == 0 ? $2 : NaN) with points pt 6 ps 1.0 lw 2 lc rgb '#d73027' title 'infeasible: q_max blocks'{refused_entry}
)",
      fmt::arg("title", gnuplot_quote(title)),
      fmt::arg("logx", sweep.values.log_spacing ? "set logscale x\n" +
                                                      log_axis_tics(to_edge_units(el, sweep.values.lo),
                                                                    to_edge_units(el, sweep.values.hi))
                                                : ""),
      fmt::arg("lo", to_edge_units(el, sweep.values.lo)), fmt::arg("hi", to_edge_units(el, sweep.values.hi)),
      fmt::arg("xlabel", gnuplot_quote(element_label(el) + (sweep.values.log_spacing ? ", log scale" : ""))),
      fmt::arg("objective", objective), fmt::arg("q_max", q_max),
      fmt::arg("q_max_title", gnuplot_quote(fmt::format("q_max = {} C/kg (problem file)", q_max))),
      fmt::arg("footnote", gnuplot_quote(footnote(problem, fmt::format("{} values; optimize() pipeline {}", sweep.points.size(),
                                                                       sweep.points.front().optimum
                                                                           ? sweep.points.front().optimum->pipeline
                                                                           : problem.solver.pipeline.text),
                                                  stem + ".json"))),
      fmt::arg("refused_entry",
               refused == 0 ? std::string()
                            : fmt::format(", \\\n     keyentry with points pt 0 lc rgb 'white' title {}",
                                          gnuplot_quote(fmt::format("{} value(s) not drawn: no orbit of the box there "
                                                                    "could be optimized (see the CSV)",
                                                                    refused)))));
  const PictureFiles files{outputs.picture(stem + ".png"), outputs.picture(stem + ".svg"), sweep_picture_width, sweep_picture_height};
  outputs.render(png_and_svg(files, "set encoding utf8\n" + data, body));
  return {{"files", {stem + ".png", stem + ".svg"}}, {"width_px", sweep_picture_width}, {"height_px", sweep_picture_height}};
}

void print_sweep(const Problem& problem, const ElementSweep& sweep) {
  const Element el = sweep.element;
  fmt::print("qbal limits: least {} against {} ({}), the other free elements optimized at each value\n"
             "{}; {}; feasible: least peak <= q_max = {} C/kg\n",
             objective_key(problem.objective), element_key(el), problem.name, describe_model(problem),
             describe_window(problem.window), problem.constraints.q_max_C_kg);
  fmt::print("{:>12}  {:>14}  {:<8}  {}\n", element_key(el), "least (C/kg)", "feasible", "active constraints / why not");
  for (const ElementSweepPoint& p : sweep.points) {
    const double shown = to_edge_units(el, p.value_si);
    if (!p.optimum) {
      fmt::print("{:>12.6g}  {:>14}  {:<8}  refused: {}\n", shown, "-", "no", p.refused);
      continue;
    }
    const auto least = least_peak_C_kg(*p.optimum);
    fmt::print("{:>12.6g}  {:>14}  {:<8}  {}\n", shown, format_optional(least),
               p.optimum->feasible ? "yes" : "no",
               p.optimum->usable ? active_constraints_text(p.optimum->constraints, ", ") : p.optimum->message);
  }
}

void run_element_sweep(const LimitsCommandOptions& opt, const Problem& problem) {
  const ResolvedSweep resolved = resolve_sweep(opt, problem);
  const Element element = resolved.element;
  const OptimizeOptions optimize = optimize_options(opt);
  const std::vector<double> values = resolved.values.values();
  const unsigned workers = worker_count(static_cast<unsigned>(opt.workers), "--workers");
  // Only once the input is checked: a bad input is refused by every rank alike. Each value is one
  // optimize() run, on a worker process or another rank (as the rows of batch --optimize).
  MpiWorld world;
  Farm farm([&](std::size_t k) { return encode_sweep_point(sweep_point(problem, element, values[k], optimize)); },
            [&](std::size_t k) {
              return fmt::format("the sweep value {} = {}", element_key(element),
                                 format_number(to_edge_units(element, values[k])));
            },
            values.size(), workers, world, RowCost::seconds);
  if (world.serves(farm.solve())) return;
  StagedOutputs outputs(output_dir(opt.out, opt.file, "limits"), "--out");
  ElementSweepOptions options;
  options.element = element;
  options.values = resolved.values;
  options.optimize = optimize;
  if (farm.elsewhere())
    options.farm = [&farm](std::span<ElementSweepPoint> points, const std::function<void(std::size_t)>& progress) {
      farm.run(0, points.size(), [&](std::size_t k, std::string bytes) {
        points[k] = decode_sweep_point(bytes);
        if (progress) progress(1);
      });
    };
  Progress progress(fmt::format("limits sweep of {}", element_key(element)), resolved.values.steps);
  options.on_points_done = [&progress](std::size_t n) { progress.advance(n); };
  const ElementSweep sweep = [&] {
    try {
      return sweep_least_peak(problem, options);
    } catch (const InputError& e) {
      if (e.field() != "sweep") throw;
      // No value of the range could be optimized: name the flags the user typed.
      throw InputError(opt.range.empty() ? "--sweep" : "--sweep, --range",
                       opt.range.empty() ? opt.sweep : fmt::format("{} {}", opt.sweep, opt.range), e.allowed());
    }
  }();

  const std::string stem = fmt::format("limits_sweep_{}", element_key(sweep.element));
  nlohmann::json record = sweep_record(problem, sweep);
  outputs.add(stem + ".csv", sweep_csv(problem, sweep, stem + ".json"));
  if (!opt.no_picture) record["picture"] = render_sweep_picture(outputs, stem, problem, sweep);
  outputs.add(stem + ".json", json_text(record, 2) + "\n");
  const auto written = outputs.commit();
  if (opt.json) {
    fmt::print("{}\n", json_text(record, 2));
    return;
  }
  print_sweep(problem, sweep);
  for (const auto& path : written) fmt::print("wrote {}\n", path.string());
}

void run_limits(const LimitsCommandOptions& opt) {
  if (opt.q_max.empty() == opt.sweep.empty())
    throw InputError("--q-max, --sweep", opt.q_max.empty() ? "neither" : "both",
                     "exactly one: --q-max LO:HI (sweep the technology limit) or --sweep ELEMENT (trace the least peak "
                     "against an orbit element)");
  const Problem problem = load_problem(opt.file);
  if (opt.sweep.empty()) run_q_max_study(opt, problem);
  else run_element_sweep(opt, problem);
}

}  // namespace

void register_limits_command(CLI::App& app) {
  auto opt = std::make_shared<LimitsCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "limits",
      "Constraint-limit studies of a problem file. Examples:\n"
      "  qbal limits problems/leo_least_peak.toml --q-max 1e-5:0.1 --steps 40 --log --out limits/\n"
      "  qbal limits problems/leo_least_peak.toml --sweep a_km --range 6900:42164 --steps 30 --log\n"
      "--q-max: for each q_max, whether the problem is feasible, the role of q_max at the optimum (slack,\n"
      "binding, blocks) and the other active constraints, and the feasible fraction of the box, estimated\n"
      "from --samples independent uniform points (seeded) with the exact peak, with its binomial standard\n"
      "error and 95% Clopper-Pearson interval. One optimize() run serves every q_max: the least peak does\n"
      "not depend on q_max, only its feasibility does. Writes limits_q_max.csv, .json, .png and .svg.\n"
      "--sweep: the least peak charge against one element, fixed at each value while the other free\n"
      "elements are optimized over their ranges; q_max (the problem file's) is marked. Writes\n"
      "limits_sweep_ELEMENT.csv, .json, .png and .svg. Every output records the law set, polarity,\n"
      "shadow model, objective, constants, seed, method and qbal version. Progress goes to stderr on long runs.");
  add_problem_file(*cmd, opt->file);
  auto* q_max = cmd->add_option("--q-max", opt->q_max, "LO:HI: the technology limits to sweep (C/kg), 0 < LO < HI");
  auto* sweep = cmd->add_option("--sweep", opt->sweep, "trace the least peak against a_km | e | i_deg | h_deg | g_deg");
  auto* range = cmd->add_option("--range", opt->range,
                                "LO:HI for --sweep in the element's units (km, deg); default: its range in the problem\n"
                                "(write --range=-10:10 for a negative LO)");
  add_integer_option(*cmd, "--steps", opt->steps, "values of the sweep, both ends included (default 40, at least 2)", 2,
                     max_steps);
  cmd->add_flag("--log", opt->log, "space the values geometrically and draw a log x axis");
  auto* samples = add_integer_option(*cmd, "--samples", opt->samples,
                                     "points of the box for the feasible fraction (default 20000)", 1, max_samples);
  auto* threads = add_integer_option(*cmd, "--threads", opt->threads,
                                     "threads that evaluate the sample (default 0: one per core; the\n"
                                     "sample's results do not depend on their number)",
                                     0, max_threads, " (0: one per core)");
  auto* workers = add_integer_option(*cmd, "--workers", opt->workers,
                                     "with --sweep: worker processes that optimize the values (default 0: one per\n"
                                     "core; 1: in this process); under mpirun the ranks are the workers",
                                     0, max_threads, " (0: one per core)");
  add_integer_option(*cmd, "--seed", opt->seed, "seed of the optimizer and of the sample (default: the problem's solver.seed)",
                     0, max_seed);
  cmd->add_option("--pipeline", opt->pipeline, "optimizer pipeline (default: the problem's solver.pipeline)");
  add_out_option(*cmd, opt->out, "FILE");
  cmd->add_flag("--json", opt->json, "print the JSON record on stdout instead of the table");
  cmd->add_flag("--no-picture", opt->no_picture, "write the CSV and JSON only (no gnuplot)");
  q_max->excludes(sweep);
  range->needs(sweep);
  samples->excludes(sweep);
  threads->excludes(sweep);
  workers->excludes(q_max);
  cmd->callback([opt, cmd] {
    opt->seed_given = cmd->count("--seed") > 0;
    run_limits(*opt);
  });
}

}  // namespace qbal::cli

// qbal batch: one orbit per row of a CSV file, evaluated as `qbal eval` would, on all cores (or,
// with --optimize, one problem per row, solved as a problem file would be, on worker processes or
// on the ranks of an MPI job: docs/scale.md). Writes
// DIR/results.csv (every row), DIR/results.json (summary, plus every row up to a size limit) and
// DIR/report.html (summary, plots, worst cases, bad rows), each atomically.
#include <array>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <fstream>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <span>
#include <sstream>
#include <string_view>
#include <tuple>
#include <unistd.h>
#include <vector>

#include "commands.hpp"
#include "typed_option.hpp"
#include "interrupt_cleanup.hpp"
#include "gnuplot.hpp"
#include "farm.hpp"
#include "mpi_world.hpp"
#include "output.hpp"
#include "workflow_outputs.hpp"
#include "progress.hpp"
#include "summary_json.hpp"
#include "qbal/batch.hpp"
#include "qbal/errors.hpp"

namespace qbal::cli {

namespace {

namespace fs = std::filesystem;
using ordered_json = nlohmann::ordered_json;

struct BatchCommandOptions {
  std::string cases;
  std::string out;
  std::string model = "secular";
  std::string dipole = "earth";
  double srp_accel = Environment{}.srp_accel_m_s2;
  std::string theta = "0";
  double q_max = technology_limit_C_kg;
  unsigned threads = 0;
  unsigned workers = 0;
  bool no_json = false;
  std::size_t json_max_rows = 10000;
  std::size_t worst = 20;
  bool optimize = false;
  std::string objective = "switched:h+g";
  double perigee_min_km = 0.0;
  std::string pipeline = "auto";
  std::uint64_t seed = 1;
};

// What the report calls things, which depends on the mode.
struct Words {
  std::string_view judged;     // the charge a row is judged by
  std::string_view undefined;  // why a good row has none
};

Words words(BatchMode mode) {
  if (mode == BatchMode::optimize)
    return {"least objective peak at the optimum", "no usable optimum (solver failure, or objective undefined)"};
  return {"peak |q| over the window", "peak undefined (e = 0, i = 0 or 180 deg, no authority)"};
}

// Rows without a shadow column are lit (there is no flag for the default): an evaluated row has
// the sunlit laws of qbal eval only, and a case's Problem the default shadow.
constexpr ShadowModel default_shadow = ShadowModel::none;

// The objective of rows without an objective column: --objective in optimize mode; in evaluate
// mode every row is judged by the larger of the constant q_h and q_g.
std::string default_objective_key(const BatchOptions& options, BatchMode mode) {
  return objective_key(mode == BatchMode::optimize ? options.optimize.objective : Objective::larger_single_element());
}

// The defaults every output of the batch names: model, polarity, shadow, objective, window, q_max.
std::string describe_defaults(const BatchOptions& options, BatchMode mode) {
  const EvaluationRequest& d = options.defaults;
  return fmt::format("{}; {}; q_max = {} C/kg",
                     describe_model(d.law_set, d.env.dipole, default_shadow, default_objective_key(options, mode)),
                     describe_window(d.window), d.q_max_C_kg);
}

// Ceilings of --json-max-rows and --worst: beyond them a results.json or an HTML table is unreadable.
constexpr std::uint64_t max_json_rows = 100'000'000;
constexpr std::uint64_t max_worst_rows = 100'000;

// The report lists this many bad rows; results.json keeps up to first_errors_kept of them.
constexpr std::size_t report_error_rows = 50;
constexpr std::size_t first_errors_kept = 1000;

std::string read_cases_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in || fs::is_directory(path))
    throw InputError("CASES", path, "a readable CSV file, one orbit per row (docs/batch.md)");
  // One read into a string of the file's size: a stream copy grows its buffer step by step.
  std::string text;
  std::error_code size_error;
  const std::uintmax_t size = fs::file_size(path, size_error);
  if (!size_error) {
    text.resize(static_cast<std::size_t>(size));
    in.read(text.data(), static_cast<std::streamsize>(size));
    text.resize(static_cast<std::size_t>(in.gcount()));
  }
  // Whatever is left: all of a pipe or a device, whose size says nothing; the rest of a file that grew.
  if (in) {
    std::ostringstream rest;
    rest << in.rdbuf();
    text += std::move(rest).str();
  }
  return text;
}

ordered_json margin_json(const BatchRow& row) {
  const auto m = margin(row);
  return {{"margin_C_kg", m ? ordered_json(m->C_kg) : ordered_json(nullptr)},
          {"margin_rel", m && m->relative ? ordered_json(*m->relative) : ordered_json(nullptr)}};
}

ordered_json charge_json(const Charge& c) { return json_or_null(c.q_C_kg); }

ordered_json evaluated_json(const BatchRow& row) {
  const Evaluation& ev = *row.evaluation;
  const CaseValues& v = row.values;
  ordered_json j;
  j["orbit"] = ordered_json::object();
  for (const Element el : {Element::a, Element::e, Element::i, Element::h, Element::g})
    j["orbit"][std::string(element_key(el))] = v.element(el);
  j["model"] = to_string(ev.request.law_set);
  j["dipole"] = to_string(ev.request.env.dipole);
  j["shadow"] = to_string(row.shadow_model());
  j["srp_accel_m_s2"] = ev.request.env.srp_accel_m_s2;
  j["sun_longitude_deg"] = {v.theta_lo_deg, v.theta_hi_deg};
  j["q_max_C_kg"] = ev.request.q_max_C_kg;
  j["srp_rates"] = {{"hdot", json_or_null(ev.srp_hdot_rad_s)}, {"gdot", json_or_null(ev.srp_gdot_rad_s)}};
  j["lorentz_rates_per_q"] = {{"hdot", json_or_null(ev.lorentz_hdot_rad_s_per_C_kg)},
                              {"gdot", json_or_null(ev.lorentz_gdot_rad_s_per_C_kg)}};
  j["q_h"] = charge_json(ev.at_lo.q_h);
  j["q_g"] = charge_json(ev.at_lo.q_g);
  j["peak"] = {{"q_h", charge_json(ev.peak.q_h)}, {"q_g", charge_json(ev.peak.q_g)}, {"q", charge_json(ev.peak.q)}};
  // With a shadow (secular laws over the lit arcs, as qbal eval --shadow): the peaks the row is judged by.
  j["shadow_peak"] = row.shadow ? ordered_json{{"shadow_fraction", row.shadow->srp.shadow_fraction},
                                               {"q_h", charge_json(row.shadow->peak.q_h)},
                                               {"q_g", charge_json(row.shadow->peak.q_g)},
                                               {"q", charge_json(row.shadow->peak.q)}}
                                : ordered_json(nullptr);
  j["feasible"] = row.feasible();
  j.update(margin_json(row));
  // Of the lit peak, as qbal eval --json gives it; null for a shadowed row, which is judged by
  // shadow_peak, whose full-year scale is not computed here.
  j["srp_drift"] = row.shadow ? ordered_json(nullptr) : ordered_json(srp_drift_json(ev.srp_drift_vanishes, ev.srp_scale_C_kg));
  j["status"] = {{"q_h", to_string(ev.peak.q_h.status)}, {"q_g", to_string(ev.peak.q_g.status)}};
  return j;
}

ordered_json optimized_json(const BatchRow& row) {
  const Problem& p = row.optimum->problem;
  const Summary& s = row.optimum->summary;
  const CaseValues& v = row.values;
  ordered_json j;
  j["box"] = ordered_json::object();
  j["optimum"] = ordered_json::object();
  for (const Element el : {Element::a, Element::e, Element::i, Element::h, Element::g}) {
    const auto k = static_cast<std::size_t>(el);
    const std::string key(element_key(el));
    const double lo = v.lo[k], hi = v.hi[k];
    j["box"][key] = lo == hi ? ordered_json(lo) : ordered_json{lo, hi};
    j["optimum"][key] = s.orbit_edge_units[k];
  }
  j["model"] = to_string(p.law_set);
  j["dipole"] = to_string(p.env.dipole);
  j["shadow"] = to_string(p.shadow);
  j["srp_accel_m_s2"] = p.env.srp_accel_m_s2;
  j["sun_longitude_deg"] = {v.theta_lo_deg, v.theta_hi_deg};
  j["q_max_C_kg"] = p.constraints.q_max_C_kg;
  j["objective"] = objective_key(p.objective);
  j["perigee_altitude_min_km"] = units::m_to_km(p.constraints.perigee_altitude_min_m);
  j["pipeline"] = s.pipeline;
  j["seed"] = s.seed;
  j["objective_C_kg"] = charge_json(s.objective_value);
  j["peak"] = {{"q_h", charge_json(s.peaks.q_h)}, {"q_g", charge_json(s.peaks.q_g)}, {"q", charge_json(s.peaks.q)}};
  j["feasible"] = s.feasible;
  j["usable"] = s.usable;
  j["active_constraints"] = active_constraint_names(s.constraints);
  j.update(margin_json(row));
  j["status"] = to_string(s.status);
  j["message"] = s.message;
  j["evaluations"] = s.evaluations;
  j["quadrature_relative_difference"] = json_or_null(s.verification.relative_difference);
  j["srp_drift"] = srp_drift_json(s.srp_drift_vanishes, s.srp_scale_C_kg);
  j["verification"] = verification_json(s.verification);
  return j;
}

ordered_json row_json(const BatchRow& row, bool with_name) {
  ordered_json j{{"line", row.line}};
  if (with_name) j["name"] = row.name;
  if (!row.good()) j["error"] = row.error;
  else j.update(row.evaluation ? evaluated_json(row) : optimized_json(row));
  return j;
}

// Quarter-decade bins as [lo, hi) in C/kg.
std::pair<double, double> bin_edges(int k) {
  const double per = BatchSummary::bins_per_decade;
  return {std::pow(10.0, k / per), std::pow(10.0, (k + 1) / per)};
}

double fraction(std::size_t part, std::size_t whole) {
  return whole == 0 ? 0.0 : static_cast<double>(part) / static_cast<double>(whole);
}

ordered_json summary_json(const BatchSummary& s) {
  ordered_json histogram = ordered_json::array();
  for (const auto& [k, bin] : s.histogram()) {
    const auto [lo, hi] = bin_edges(k);
    histogram.push_back({{"lo_C_kg", lo}, {"hi_C_kg", hi}, {"feasible", bin.feasible}, {"infeasible", bin.infeasible}});
  }
  return {{"rows", s.rows()},
          {"good_rows", s.good_rows()},
          {"bad_rows", s.bad_rows()},
          {"feasible", s.feasible()},
          {"infeasible", s.infeasible()},
          {"undefined_peak", s.undefined_peak()},
          {"feasible_fraction_of_good_rows", json_or_null(s.share_of_good_rows(s.feasible()))},
          {"min_peak_C_kg", json_or_null(s.min_peak())},
          {"max_peak_C_kg", json_or_null(s.max_peak())},
          {"peak_histogram",
           {{"bins_per_decade", BatchSummary::bins_per_decade},
            {"zero_peak_rows", s.zero_peak()},
            {"bins", histogram}}}};
}

// Why a good row's judged peak is undefined: the statuses of its charges, or the optimizer's.
std::string why_undefined(const BatchRow& row) {
  if (row.optimum) return fmt::format("{}: {}", to_string(row.optimum->summary.status), row.optimum->summary.message);
  const PeakBalancingCharges& peak = row.shadow ? row.shadow->peak : row.evaluation->peak;
  std::vector<std::string> parts;
  for (const auto& [element, charge] : {std::pair{"h", &peak.q_h}, std::pair{"g", &peak.q_g}})
    if (!charge->q_C_kg) parts.push_back(fmt::format("q_{} {}", element, describe(charge->status, element)));
  return fmt::format("{}", fmt::join(parts, "; "));
}

// The batch's record without its rows; rows are appended as text (see json_text).
ordered_json json_head(const BatchCommandOptions& opt, const BatchOptions& options, const CasesFile& cases,
                       const BatchSummary& s) {
  const EvaluationRequest& defaults = options.defaults;
  ordered_json head{
      {"qbal_version", QBAL_VERSION},
      {"input", opt.cases},
      {"mode", cases.mode == BatchMode::optimize ? "optimize" : "evaluate"},
      {"columns", ordered_json::array()},
      {"defaults",
       {{"model", to_string(defaults.law_set)},
        {"dipole", to_string(defaults.env.dipole)},
        {"shadow", to_string(default_shadow)},
        {"objective", default_objective_key(options, cases.mode)},
        {"srp_accel_m_s2", defaults.env.srp_accel_m_s2},
        {"sun_longitude_deg", {degrees_shown(defaults.window.lo_rad), degrees_shown(defaults.window.hi_rad)}},
        {"q_max_C_kg", defaults.q_max_C_kg}}},
      {"environment", environment_json(defaults.env)},
      {"units",
       {{"srp_rates", "rad/s (at the window's first longitude)"},
        {"lorentz_rates_per_q", "rad/s per C/kg"},
        {"charges", "C/kg"},
        {"margin_rel", "(q_max - judged peak) / q_max"},
        {"angles", "deg"},
        {"lengths", "km"}}},
      {"summary", summary_json(s)}};
  if (cases.mode == BatchMode::optimize)
    head["defaults"].update({{"perigee_altitude_min_km", options.optimize.perigee_altitude_min_km},
                             {"pipeline", options.optimize.pipeline.text},
                             {"seed", options.optimize.seed}});
  head["summary"]["judged_by"] = words(cases.mode).judged;
  for (const CaseColumn c : cases.layout.columns) head["columns"].push_back(column_key(c));
  const bool with_name = cases.layout.has(CaseColumn::name);
  ordered_json worst = ordered_json::array();
  for (const BatchRow& row : s.worst()) worst.push_back(row_json(row, with_name));
  head["worst_cases"] = worst;
  ordered_json errors = ordered_json::array();
  for (const BatchRow& row : s.first_errors()) errors.push_back(row_json(row, with_name));
  head["bad_rows"] = {{"count", s.bad_rows()}, {"first", errors}};
  // The line, name and why: the row's numbers are in results.csv, and in `rows` while it is kept.
  ordered_json undefined = ordered_json::array();
  for (const BatchRow& row : s.first_undefined()) {
    ordered_json entry{{"line", row.line}};
    if (with_name) entry["name"] = row.name;
    entry["why_undefined"] = why_undefined(row);
    undefined.push_back(entry);
  }
  head["undefined_peak_rows"] = {{"count", s.undefined_peak()}, {"first", undefined}};
  return head;
}

// `rows_text` holds the rows' objects, one per line, each followed by ",\n"; empty when the rows
// are left out. The head is written by json_text and the rows array spliced in before its closing
// brace, so that the rows never become one large JSON tree in memory (about 3 kB a row).
std::string results_json_text(ordered_json head, bool rows_included, std::size_t rows, std::size_t json_max_rows,
                              std::string& rows_text) {
  if (!rows_included) {
    head["rows_omitted"] = fmt::format("{} rows exceed --json-max-rows {}; every row is in results.csv", rows,
                                       json_max_rows);
    return json_text(head, 2) + "\n";
  }
  std::string text = json_text(head, 2);
  text.pop_back();  // the closing brace
  text += ",\n  \"rows\": [\n";
  if (!rows_text.empty()) rows_text.resize(rows_text.size() - 2);  // the last ",\n"
  text += rows_text;
  text += "\n  ]\n}\n";
  return text;
}

// The '#' lines results.csv starts with, as map and limits CSVs do (the cases reader skips them too).
std::string results_csv_preamble(const BatchCommandOptions& opt, const BatchOptions& options, const CasesFile& cases) {
  return fmt::format("# qbal {} batch ({} mode) of {}; results.json records everything\n"
                     "# defaults for rows without the column: {}; R_c = {} m/s^2\n"
                     "# charges C/kg, lengths km, angles deg, rates rad/s; an empty field is undefined\n",
                     QBAL_VERSION, cases.mode == BatchMode::optimize ? "optimize" : "evaluate", opt.cases,
                     describe_defaults(options, cases.mode), options.defaults.env.srp_accel_m_s2);
}

std::string html_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string shown(const std::optional<double>& x) { return x ? fmt::format("{:.4g}", *x) : std::string("undefined"); }

// The ytics of an axis of row counts up to `top`: whole numbers. Under about ten gnuplot's own
// steps are 0.5 or 0.2 (half a row); above, they are whole already.
std::string count_tics(double top) { return top < 10.0 ? "1" : "autofreq"; }

// One gnuplot SVG with two panels (one picture, so that ids in the SVG stay unique in the page):
// rows by outcome, and the distribution of peak charges on a log axis, stacked feasible /
// infeasible, with the default q_max marked. Empty when there is nothing to draw.
std::string plots_svg(const BatchSummary& s, double default_q_max, BatchMode mode) {
  if (s.rows() == 0) return {};
  const bool histogram = !s.histogram().empty();
  std::string script = fmt::format(
      "set terminal svg size {},380 dynamic font 'sans,12' background '#ffffff'\n"
      "set output '{{output}}'\n"
      "set multiplot layout 1,{}\n"
      "set style fill solid 0.85 border lc rgb '#333333'\n"
      "set grid ytics lc rgb '#dddddd'\n"
      "set key top left\n",
      histogram ? 1000 : 500, histogram ? 2 : 1);
  // gnuplot's "lc rgb variable" takes the colour as a number.
  const std::array<std::tuple<const char*, std::size_t, unsigned>, 4> outcomes{
      {{"feasible", s.feasible(), 0x2e7d32},
       {"infeasible", s.infeasible(), 0xc62828},
       {mode == BatchMode::optimize ? "no usable optimum" : "undefined peak", s.undefined_peak(), 0x9e9e9e},
       {"bad row", s.bad_rows(), 0x6d4c41}}};
  std::size_t highest = 1;
  script += "$outcomes << EOD\n";
  for (std::size_t k = 0; k < outcomes.size(); ++k) {
    const auto& [label, count, color] = outcomes[k];
    highest = std::max(highest, count);
    script += fmt::format("{} \"{}\" {} {} {:.1f}\n", k, label, count, color,
                          100.0 * fraction(count, s.rows()));
  }
  script += fmt::format(
      "EOD\n"
      "set title 'Rows by outcome ({} rows; shares of all rows)'\n"
      "set ylabel 'rows'\n"
      "set xrange [-0.6:3.6]\n"
      "set yrange [0:{}]\n"
      "set ytics {}\n"
      "set boxwidth 0.6\n"
      "unset key\n"
      "plot $outcomes using 1:3:4:xtic(2) with boxes lc rgb variable, \\\n"
      "     $outcomes using 1:3:(sprintf('%d (%.1f%%)', $3, $5)) with labels offset 0,0.8\n",
      s.rows(), static_cast<double>(highest) * 1.15, count_tics(static_cast<double>(highest) * 1.15));
  if (histogram) {
    double top = 1.0;
    script += "$bins << EOD\n";
    for (const auto& [k, bin] : s.histogram()) {
      const auto [lo, hi] = bin_edges(k);
      script += fmt::format("{} {} {} {}\n", lo, hi, bin.feasible, bin.infeasible);
      top = std::max(top, static_cast<double>(bin.feasible + bin.infeasible));
    }
    const double pad = std::pow(10.0, 1.0 / BatchSummary::bins_per_decade);
    const double x_lo = std::min(bin_edges(s.histogram().begin()->first).first, default_q_max) / pad;
    const double x_hi = std::max(bin_edges(s.histogram().rbegin()->first).second, default_q_max) * pad;
    script += fmt::format(
        "EOD\n"
        "set title 'Rows per bin of 1/{} decade ({} rows with a value > 0)'\n"
        "set xlabel '{} (C/kg, log scale)'\n"
        "set logscale x\n"
        "set format x '10^{{%L}}'\n"
        "set xrange [{}:{}]\n"
        "set yrange [0:{}]\n"
        "set ytics {}\n"
        "set xtics auto\n"
        "set key below horizontal maxrows 1\n"
        "set arrow 1 from {},graph 0 to {},graph 1 nohead front lw 2 dt 2 lc rgb '#1565c0'\n"
        "plot $bins using (sqrt($1*$2)):($3/2):1:2:(0):3 with boxxyerror lc rgb '#2e7d32' title 'feasible', \\\n"
        "     $bins using (sqrt($1*$2)):($3+$4/2):1:2:3:($3+$4) with boxxyerror lc rgb '#c62828' title 'infeasible', \\\n"
        "     NaN with lines lw 2 dt 2 lc rgb '#1565c0' title 'q_{{max}} = {} C/kg (default)'\n",
        BatchSummary::bins_per_decade, s.feasible() + s.infeasible() - s.zero_peak(), words(mode).judged, x_lo, x_hi,
        top * 1.15, count_tics(top * 1.15), default_q_max, default_q_max, default_q_max);
  }
  script += "unset multiplot\n";

  const fs::path svg = fs::temp_directory_path() /
                       fmt::format("qbal-batch-{}-{}.svg", ::getpid(), std::random_device{}());
  const RemoveOnInterrupt interrupted(svg);
  const std::string placeholder = "{output}";
  script.replace(script.find(placeholder), placeholder.size(), svg.string());
  std::string text;
  try {
    run_gnuplot(script, {svg});
    std::ifstream in(svg);
    std::ostringstream content;
    content << in.rdbuf();
    text = std::move(content).str();
  } catch (...) {
    std::error_code ec;
    fs::remove(svg, ec);
    throw;
  }
  std::error_code ec;
  fs::remove(svg, ec);
  // Inline in HTML: drop the XML prolog, and gnuplot's <title>, which browsers show as a tooltip.
  text.erase(0, text.find("<svg"));
  if (const auto t = text.find("<title>Gnuplot</title>"); t != std::string::npos)
    text.erase(t, std::string_view("<title>Gnuplot</title>").size());
  return text;
}

constexpr std::string_view report_style = R"(
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1150px; padding: 0 1em; color: #222; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
h2 { font-size: 1.2em; margin-top: 1.6em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.85em; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.45em; text-align: right; white-space: nowrap; }
td.reason, #defaults td.text { white-space: normal; text-align: left; }
.wide { overflow-x: auto; }
#worst-cases { font-size: 0.8em; }
th { background: #f0f0f0; }
td.text, th.text { text-align: left; }
tr.infeasible td { background: #fdecea; }
.figure svg { width: 100%; height: auto; }
.note { color: #555; font-size: 0.9em; }
code { background: #f4f4f4; padding: 0 0.2em; }
)";

std::string summary_table(const BatchSummary& s, BatchMode mode) {
  const Words w = words(mode);
  const auto line = [](std::string_view what, std::string value) {
    return fmt::format("<tr><th class=\"text\">{}</th><td>{}</td></tr>\n", what, value);
  };
  // Each share names its base: a newcomer read "55.6%" here (of good rows) against "41.7%" in the
  // chart (of all rows) for the same count. The chart's figure is the second one.
  const auto of_all = [&](std::size_t part) {
    return fmt::format("{} ({:.1f}% of all rows)", part, 100.0 * fraction(part, s.rows()));
  };
  const auto of_good = [&](std::size_t part) {
    const std::optional<double> share = s.share_of_good_rows(part);
    if (!share) return fmt::format("{} (no good rows)", part);
    return fmt::format("{} ({:.1f}% of good rows, {:.1f}% of all rows)", part, 100.0 * *share,
                       100.0 * fraction(part, s.rows()));
  };
  std::string t = "<table id=\"summary\">\n";
  t += line("rows in the file", fmt::format("{}", s.rows()));
  t += line(mode == BatchMode::optimize ? "good rows (optimized)" : "good rows (evaluated)", fmt::format("{}", s.good_rows()));
  t += line("bad rows (refused, see <a href=\"#bad-rows\">below</a>)", of_all(s.bad_rows()));
  t += line(fmt::format("feasible: {} &le; q_max", html_escape(w.judged)), of_good(s.feasible()));
  t += line("infeasible: above q_max", of_good(s.infeasible()));
  t += line(fmt::format("{} (see <a href=\"#undefined-rows\">below</a>)", w.undefined), of_good(s.undefined_peak()));
  t += line(fmt::format("smallest {} (C/kg)", html_escape(w.judged)), shown(s.min_peak()));
  t += line(fmt::format("largest {} (C/kg)", html_escape(w.judged)), shown(s.max_peak()));
  t += "</table>\n";
  return t;
}

std::string defaults_table(const BatchOptions& options, const CasesFile& cases) {
  const EvaluationRequest& d = options.defaults;
  std::string optimize_rows;
  if (cases.mode == BatchMode::optimize)
    optimize_rows = fmt::format(
        "<tr><th class=\"text\">perigee altitude min (km)</th><td class=\"text\">{}</td></tr>\n"
        "<tr><th class=\"text\">pipeline, seed</th><td class=\"text\">{}, {}</td></tr>\n",
        options.optimize.perigee_altitude_min_km, html_escape(options.optimize.pipeline.text), options.optimize.seed);
  std::string given;
  for (const CaseColumn c : cases.layout.columns) given += fmt::format("{}<code>{}</code>", given.empty() ? "" : " ", column_key(c));
  return fmt::format(
      "<table id=\"defaults\">\n"
      "<tr><th class=\"text\">columns in the file</th><td class=\"text\">{}</td></tr>\n"
      "<tr><th class=\"text\">law set, dipole polarity, shadow, objective (what a row is judged by)</th>"
      "<td class=\"text\">{}</td></tr>\n"
      "<tr><th class=\"text\">SRP acceleration R_c (m/s^2)</th><td class=\"text\">{}</td></tr>\n"
      "<tr><th class=\"text\">sun longitude window (deg)</th><td class=\"text\">[{}, {}]</td></tr>\n"
      "<tr><th class=\"text\">q_max (C/kg)</th><td class=\"text\">{}</td></tr>\n{}"
      "</table>\n"
      "<p class=\"note\">The defaults hold for rows without the column; a column overrides them row by row "
      "(docs/batch.md).</p>\n",
      given, html_escape(describe_model(d.law_set, d.env.dipole, default_shadow, default_objective_key(options, cases.mode))),
      d.env.srp_accel_m_s2,
      degrees_shown(d.window.lo_rad), degrees_shown(d.window.hi_rad), d.q_max_C_kg, optimize_rows);
}

std::string worst_table(const BatchSummary& s, BatchMode mode, bool with_name) {
  if (s.worst().empty()) return "<p>No good row has a defined peak charge.</p>\n";
  // An optimized row is judged by its objective: its constant single-element peaks (in
  // results.csv) would widen the table past a 1400 px window.
  const bool optimizing = mode == BatchMode::optimize;
  std::string t = fmt::format(
      "{}<div class=\"wide\"><table id=\"worst-cases\">\n<tr><th>line</th>{}<th>a<br>(km)</th><th>e</th>"
      "<th>i<br>(deg)</th><th>h<br>(deg)</th><th>g<br>(deg)</th><th class=\"text\">model</th>{}<th>q_max<br>(C/kg)</th>"
      "<th>margin<br>(C/kg)</th><th>margin<br>/ q_max</th><th class=\"text\">feasible</th></tr>\n",
      optimizing ? "<p class=\"note\">a, e, i, h, g: the optimum found in the row's box (6 digits here; all of "
                   "them, and the constant single-element peaks q_h, q_g, in results.csv).</p>\n"
                 : "",
      with_name ? "<th class=\"text\">name</th>" : "",
      optimizing ? "<th class=\"text\">objective</th><th>objective<br>(C/kg)</th>"
                 : "<th>peak q_h<br>(C/kg)</th><th>peak q_g<br>(C/kg)</th><th>peak q<br>(C/kg)</th>");
  for (const BatchRow& row : s.worst()) {
    const Margin m = *margin(row);
    std::array<double, element_count> orbit = row.values.lo;
    std::string_view model;
    std::string charges;
    if (row.evaluation) {
      model = to_string(row.evaluation->request.law_set);
      const PeakBalancingCharges& peaks = row.shadow ? row.shadow->peak : row.evaluation->peak;
      charges = fmt::format("<td>{}</td><td>{}</td><td>{}</td>", shown(peaks.q_h.q_C_kg), shown(peaks.q_g.q_C_kg),
                            shown(peaks.q.q_C_kg));
    } else {
      const OptimizedCase& o = *row.optimum;
      orbit = o.summary.orbit_edge_units;
      model = to_string(o.problem.law_set);
      charges = fmt::format("<td class=\"text\">{}</td><td>{}</td>", objective_key(o.problem.objective),
                            shown(o.summary.objective_value.q_C_kg));
    }
    t += fmt::format(
        "<tr{}><td>{}</td>{}<td>{:.6g}</td><td>{:.6g}</td><td>{:.6g}</td><td>{:.6g}</td><td>{:.6g}</td><td class=\"text\">{}</td>{}"
        "<td>{}</td><td>{:.4g}</td><td>{}</td><td class=\"text\">{}</td></tr>\n",
        row.feasible() ? "" : " class=\"infeasible\"", row.line,
        with_name ? fmt::format("<td class=\"text\">{}</td>", html_escape(row.name)) : "", orbit[0], orbit[1],
        orbit[2], orbit[3], orbit[4], model, charges, row.q_max_C_kg(), m.C_kg,
        m.relative ? fmt::format("{:.3g}", *m.relative) : "undefined (overflows)", row.feasible() ? "yes" : "no");
  }
  return t + "</table></div>\n";
}

// A report table of some rows, line, name and a reason each: the first report_error_rows of
// `rows`, which are the first of `count`; `none` when there are none, `more` for the rest.
struct RowsTable {
  std::string_view id, reason_heading, none, more;
};
std::string rows_table(const RowsTable& table, const std::vector<BatchRow>& rows, std::size_t count, bool with_name,
                       const std::function<std::string(const BatchRow&)>& reason) {
  if (count == 0) return fmt::format("<p id=\"{}\">{}</p>\n", table.id, table.none);
  std::string t = fmt::format("<table id=\"{}\">\n<tr><th>line</th>{}<th class=\"text\">{}</th></tr>\n", table.id,
                              with_name ? "<th class=\"text\">name</th>" : "", table.reason_heading);
  const std::size_t shown_rows = std::min(report_error_rows, rows.size());
  for (std::size_t k = 0; k < shown_rows; ++k)
    t += fmt::format("<tr><td>{}</td>{}<td class=\"reason\">{}</td></tr>\n", rows[k].line,
                     with_name ? fmt::format("<td class=\"text\">{}</td>", html_escape(rows[k].name)) : "",
                     html_escape(reason(rows[k])));
  t += "</table>\n";
  if (count > shown_rows) t += fmt::format("<p class=\"note\">{} {}</p>\n", count - shown_rows, table.more);
  return t;
}

std::string undefined_rows_table(const BatchSummary& s, bool with_name) {
  return rows_table({"undefined-rows", "why its peak is undefined", "Every good row has a defined peak.",
                     "more such rows: see the status columns of results.csv."},
                    s.first_undefined(), s.undefined_peak(), with_name, why_undefined);
}

std::string bad_rows_table(const BatchSummary& s, bool with_name) {
  return rows_table({"bad-rows", "why it was refused", "No bad rows.",
                     "more bad rows: see the <code>error</code> column of results.csv."},
                    s.first_errors(), s.bad_rows(), with_name, [](const BatchRow& row) { return row.error; });
}

std::string html_report(const BatchCommandOptions& opt, const BatchOptions& options, const CasesFile& cases,
                        const BatchSummary& s) {
  const EvaluationRequest& defaults = options.defaults;
  const bool with_name = cases.layout.has(CaseColumn::name);
  std::string figure;
  if (s.rows() == 0) figure = "<p>The file has no rows.</p>\n";
  else if (!gnuplot_available()) figure = "<p class=\"note\">Plots need gnuplot (Debian: gnuplot-nox), which was not found on PATH.</p>\n";
  else figure = "<div class=\"figure\">\n" + plots_svg(s, defaults.q_max_C_kg, cases.mode) + "</div>\n";
  return fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      "<title>qbal batch report: {0}</title>\n<style>{1}</style>\n</head>\n<body>\n"
      "<h1>qbal batch report{8}</h1>\n"
      "<p>Input <code>{0}</code> &middot; qbal {2} &middot; charges per unit mass q in C/kg; "
      "peaks are max |q| over each row's sun-longitude window; a row is judged by its {9}; "
      "margin = q_max &minus; that peak.</p>\n"
      "<h2>Summary</h2>\n{3}"
      "<h2>Defaults</h2>\n{4}"
      "<h2>Feasibility and peak charges</h2>\n{5}"
      "<h2>Worst cases (largest judged peak / q_max)</h2>\n"
      "<p class=\"note\">Peaks are magnitudes and do not depend on the dipole polarity.</p>\n{6}"
      "<h2>Rows with an undefined peak</h2>\n{10}"
      "<h2>Bad rows</h2>\n{7}"
      "<p class=\"note\">Every row, with all its numbers, is in <code>results.csv</code>; "
      "<code>results.json</code> has this summary, and every row too up to <code>--json-max-rows</code>.</p>\n"
      "</body>\n</html>\n",
      html_escape(opt.cases), report_style, QBAL_VERSION, summary_table(s, cases.mode), defaults_table(options, cases),
      figure, worst_table(s, cases.mode, with_name), bad_rows_table(s, with_name),
      cases.mode == BatchMode::optimize ? " (optimize)" : "", html_escape(words(cases.mode).judged),
      undefined_rows_table(s, with_name));
}

BatchOptions batch_options(const BatchCommandOptions& opt) {
  BatchOptions options;
  options.threads = opt.threads;
  EvaluationRequest& d = options.defaults;
  d.law_set = parse_law_set(opt.model, "--model");
  d.env.dipole = parse_dipole_polarity(opt.dipole, "--dipole");
  d.env.srp_accel_m_s2 = opt.srp_accel;
  d.window = parse_sun_window_deg(opt.theta, "--theta-deg");
  d.q_max_C_kg = opt.q_max;
  validate(d.env);
  // The defaults are checked by the same functions as every row, under the flag the user typed.
  const auto as_flag = [](const char* flag, const auto& check) {
    try {
      check();
    } catch (const InputError& e) {
      throw InputError(flag, e.value(), e.allowed());
    }
  };
  as_flag("--q-max", [&] { validate_q_max(d.q_max_C_kg); });
  options.optimize.objective = parse_objective(opt.objective, "--objective");
  as_flag("--perigee-min-km", [&] { validate_perigee_altitude_min(units::km_to_m(opt.perigee_min_km)); });
  options.optimize.perigee_altitude_min_km = opt.perigee_min_km;
  as_flag("--pipeline", [&] { options.optimize.pipeline = parse_pipeline(opt.pipeline); });
  options.optimize.seed = opt.seed;
  return options;
}

// The farm of optimized rows (farm.hpp) as BatchOptions::farm takes it: empty when the rows are
// solved in this process.
RowFarm row_farm(Farm& farm) {
  if (!farm.elsewhere()) return {};
  return [&farm](std::size_t first, std::span<BatchRow> rows, const std::function<void(std::size_t)>& progress) {
    farm.run(first, rows.size(), [&](std::size_t index, std::string bytes) {
      rows[index - first] = decode_row(bytes);
      if (progress) progress(1);
    });
  };
}

void run_batch_command(const BatchCommandOptions& opt) {
  BatchOptions options = batch_options(opt);
  const std::string text = read_cases_text(opt.cases);
  const CasesFile cases = read_cases(text, opt.cases, opt.optimize ? BatchMode::optimize : BatchMode::evaluate);
  const unsigned workers = worker_count(opt.workers, "--workers");
  // Only once the input is read and checked: a bad input is refused by every rank alike, before
  // any rank waits for another.
  MpiWorld world;
  Farm farm(
      [&cases, options](std::size_t index) { return encode_row(optimize_case(cases.layout, cases.rows[index], options)); },
      [&cases](std::size_t index) { return fmt::format("line {} of {}", cases.rows[index].line, cases.source); },
      cases.rows.size(), opt.optimize ? workers : 1, world, RowCost::milliseconds);
  // Rank 0 alone writes and prints; in evaluate mode it runs every row on its own threads and
  // sends the others nothing but the stop.
  if (world.serves(farm.solve())) return;
  if (opt.optimize) options.farm = row_farm(farm);
  const fs::path dir = output_dir(opt.out, opt.cases, "batch");
  const bool with_name = cases.layout.has(CaseColumn::name);
  const bool json_rows = !opt.no_json && cases.rows.size() <= opt.json_max_rows;

  BatchSummary summary(opt.worst, first_errors_kept);
  std::string json_rows_text;
  // results.csv, results.json and report.html are committed together, or none of them.
  StagedOutputs outputs(dir, "--out");
  {
    Progress progress("qbal batch", cases.rows.size());
    outputs.stream("results.csv", [&](std::ostream& csv) {
      csv << results_csv_preamble(opt, options, cases) << results_csv_header(cases);
      run_batch(
          cases, options,
          [&](const BatchBlock& block) {
            for (const std::string& chunk : block.csv) csv.write(chunk.data(), static_cast<std::streamsize>(chunk.size()));
            // errno is this thread's, and the stream has just failed on this thread's write.
            if (!csv)
              throw std::runtime_error(
                  fmt::format("writing {} failed: {}", (dir / "results.csv").string(), std::strerror(errno)));
            summary.add(block.rows);
            if (json_rows)
              for (const BatchRow& row : block.rows) json_rows_text += "    " + json_text(row_json(row, with_name)) + ",\n";
          },
          [&](std::size_t done) { progress.advance(done); });
    });
  }
  if (!opt.no_json)
    outputs.add("results.json", results_json_text(json_head(opt, options, cases, summary), json_rows,
                                                  cases.rows.size(), opt.json_max_rows, json_rows_text));
  outputs.add("report.html", html_report(opt, options, cases, summary));
  outputs.commit();

  const EvaluationRequest& d = options.defaults;
  fmt::print("qbal batch: {} · {} rows: {} good, {} bad (their reason is in the error column)\n", opt.cases,
             summary.rows(), summary.good_rows(), summary.bad_rows());
  const Words w = words(cases.mode);
  const std::optional<double> feasible_share = summary.share_of_good_rows(summary.feasible());
  fmt::print("feasible ({} <= q_max): {} of {} good rows ({}) · infeasible {} · {} {}\n", w.judged,
             summary.feasible(), summary.good_rows(),
             feasible_share ? fmt::format("{:.1f}%", 100.0 * *feasible_share) : std::string("no good rows"),
             summary.infeasible(), w.undefined, summary.undefined_peak());
  if (!summary.worst().empty()) {
    const BatchRow& worst = summary.worst().front();
    fmt::print("worst: line {}{}, {} = {:.6e} C/kg = {:.4g} x q_max\n", worst.line,
               worst.name.empty() ? "" : fmt::format(" ({})", worst.name), w.judged, *worst.judged_peak_C_kg(),
               *peak_to_limit(worst));
  }
  fmt::print("defaults: {} · R_c {} m/s^2\n", describe_defaults(options, cases.mode), d.env.srp_accel_m_s2);
  fmt::print("wrote {}: results.csv, {}report.html\n", dir.string(),
             opt.no_json ? "" : json_rows ? "results.json (all rows), " : "results.json (summary; rows in the CSV), ");
}

}  // namespace

void register_batch_command(CLI::App& app) {
  auto opt = std::make_shared<BatchCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "batch",
      "Evaluate many orbits: one per row of a CSV file (columns a_km, e, i_deg, h_deg, g_deg; optional name,\n"
      "model, dipole, shadow, srp_accel_m_s2, sun_longitude_deg or theta_lo_deg + theta_hi_deg, q_max_C_kg; see\n"
      "docs/batch.md). Each row gives what `qbal eval` gives; a bad row is reported in its error column and\n"
      "the others go on. With --optimize each row is a problem whose elements may be free ranges LO:HI.\n"
      "Writes DIR/results.csv, DIR/results.json and DIR/report.html. Example:\n"
      "  qbal batch problems/cases_example.csv --out results --theta-deg 0:360");
  cmd->add_option("CASES", opt->cases, "the cases file (CSV with a header line)")->required();
  add_out_option(*cmd, opt->out, "CASES");
  cmd->add_option("--model", opt->model, "law set for rows without a model column: secular (default) | paper | quadrature");
  cmd->add_option("--dipole", opt->dipole, "polarity for rows without a dipole column: earth (m = -z, default) | paper (m = +z)");
  cmd->add_option("--srp-accel", opt->srp_accel, "R_c (m/s^2) for rows without srp_accel_m_s2; default 9.2e-5");
  cmd->add_option("--theta-deg", opt->theta, "sun longitude T or window LO:HI (deg) for rows without one; default 0");
  cmd->add_option("--q-max", opt->q_max, "limit on peak |q| (C/kg) for rows without q_max_C_kg; default 0.03");
  add_integer_option(*cmd, "--threads", opt->threads,
                     "worker threads (default: one per core; not for --optimize)", 0, max_threads,
                     " (0: one per core)");
  add_integer_option(*cmd, "--workers", opt->workers,
                     "with --optimize: worker processes (default: one per core; 1: in this process); under\n"
                     "mpirun the ranks are the workers",
                     0, max_threads, " (0: one per core)");
  cmd->add_flag("--no-json", opt->no_json, "do not write results.json");
  add_integer_option(*cmd, "--json-max-rows", opt->json_max_rows,
                     "results.json lists every row only up to this many rows (default 10000); beyond, the summary only",
                     0, max_json_rows);
  add_integer_option(*cmd, "--worst", opt->worst, "rows in the worst-cases table (default 20)", 0, max_worst_rows);
  cmd->add_flag("--optimize", opt->optimize,
                "each row is a problem: a_km..g_deg may be free ranges LO:HI, and qbal finds the orbit in that box\n"
                "needing the least peak charge (on --workers processes, or the ranks of mpirun; optional columns\n"
                "objective, perigee_altitude_min_km, pipeline, seed)");
  cmd->add_option("--objective", opt->objective,
                  "with --optimize, for rows without one: switched:h+g (default) | switched:SET | constant:X |\n"
                  "larger_single_element_charge (the larger of the constant q_h and q_g, for comparison)");
  cmd->add_option("--perigee-min-km", opt->perigee_min_km, "with --optimize: least perigee altitude (km), default 0");
  cmd->add_option("--pipeline", opt->pipeline, "with --optimize: solver pipeline (default auto; see docs/problems.md)");
  add_integer_option(*cmd, "--seed", opt->seed, "with --optimize: seed of the pipeline's random start points (default 1)",
                     0, max_seed);
  cmd->callback([cmd, opt] {
    // Settings that would silently do nothing are refused instead.
    if (!opt->optimize)
      for (const char* flag : {"--objective", "--perigee-min-km", "--pipeline", "--seed", "--workers"})
        if (cmd->count(flag) != 0) throw InputError(flag, "given without --optimize", "only with --optimize");
    run_batch_command(*opt);
  });
}

}  // namespace qbal::cli

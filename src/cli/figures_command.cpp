// qbal figures: the paper's Figures 1-16 (Mostafa et al. 2020, section 7) redrawn from its printed
// laws with its polarity (m = +z), with the secular (time-averaged) laws overlaid on each, so that
// the difference between the two shows. One CSV, PNG and SVG per figure, and a JSON record.
#include <array>
#include <cmath>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.hpp"
#include "output.hpp"
#include "paper_cases.hpp"
#include "qbal/errors.hpp"
#include "qbal/evaluation.hpp"
#include "workflow_outputs.hpp"

namespace qbal::cli {

namespace {

constexpr double inclination_deg = paper_leo.i_deg;  // the same for both cases
constexpr double sun_longitude_deg = paper_leo.sun_longitude_deg;

enum class Balanced { node, perigee };  // the figure shows q_h, resp. q_g

// One figure: the charge against `varied` for each value of `family`, the third of e, h, g held.
// Edge units (deg, or none for e) throughout.
struct FigureSpec {
  int number;
  Balanced balanced;
  PaperCase orbit;
  Element varied;
  double lo, hi;
  Element family;
  std::vector<double> family_values;
  double e, h_deg, g_deg;  // the held values (those of `varied` and `family` are ignored)
  const char* caption;     // the paper's
};

// The captions say what varies and which parameter takes "different values"; the values are ours.
// The paper's LEO range is 0 < e < 0.1 and its GSO range 0 < e < 1; at GSO the perigee reaches the
// Earth's surface at e = 0.8487, so e stops at 0.84. q_g grows as 1/e, so its e axes start at 0.01.
const std::vector<FigureSpec>& figure_specs() {
  using enum Element;
  // At th = 0 SRP drives h through sin h alone, so h and 180 deg - h would draw the same curve.
  const std::vector<double> angles{30.0, 60.0, 90.0, 135.0};
  const std::vector<double> angles_from_zero{0.0, 30.0, 60.0, 90.0};
  const std::vector<double> leo_e{0.01, 0.05, 0.1};
  const std::vector<double> gso_e{0.1, 0.3, 0.5, 0.7};
  static const std::vector<FigureSpec> specs{
      {1, Balanced::node, paper_leo, g, 0, 360, h, angles, 0.05, 0, 0,
       "Charge value versus the argument of perigee with different values for the longitude of node at LEO"},
      {2, Balanced::node, paper_leo, g, 0, 360, e, leo_e, 0, 90, 0,
       "Charge value versus the argument of perigee with different values for the eccentricity at LEO"},
      {3, Balanced::node, paper_gso, g, 0, 360, h, angles, 0.3, 0, 0,
       "Charge value versus the argument of perigee with different values for the longitude of node at GSO"},
      {4, Balanced::node, paper_gso, g, 0, 360, e, gso_e, 0, 90, 0,
       "Charge value versus the argument of perigee with different values for the eccentricity at GSO"},
      {5, Balanced::node, paper_leo, h, 0, 360, g, angles, 0.05, 0, 0,
       "Charge value versus the longitude of node with different values for the argument of perigee at LEO"},
      {6, Balanced::node, paper_leo, h, 0, 360, e, leo_e, 0, 0, 90,
       "Charge value versus the longitude of node with different values for the eccentricity at LEO"},
      {7, Balanced::node, paper_gso, h, 0, 360, g, angles, 0.3, 0, 0,
       "Charge value versus the longitude of node with different values for the argument of perigee at GSO"},
      {8, Balanced::node, paper_gso, h, 0, 360, e, gso_e, 0, 0, 90,
       "Charge value versus the longitude of node with different values for the eccentricity at GSO"},
      {9, Balanced::node, paper_leo, e, 0, 0.1, h, angles, 0, 0, 90,
       "Charge value versus the eccentricity with different values for the longitude of node at LEO"},
      {10, Balanced::node, paper_gso, e, 0, 0.84, h, angles, 0, 0, 90,
       "Charge value versus the eccentricity with different values for the longitude of node at GSO"},
      {11, Balanced::perigee, paper_leo, g, 0, 360, h, angles_from_zero, 0.05, 0, 0,
       "Charge value versus the argument of perigee at different values for the longitude of node at LEO"},
      {12, Balanced::perigee, paper_leo, g, 0, 360, e, leo_e, 0, 30, 0,
       "Charge value versus the argument of perigee at different values for the eccentricity at LEO"},
      {13, Balanced::perigee, paper_leo, h, 0, 360, g, angles_from_zero, 0.05, 0, 0,
       "Charge value versus the longitude of node at different values for the argument of perigee at LEO"},
      {14, Balanced::perigee, paper_leo, h, 0, 360, e, leo_e, 0, 0, 30,
       "Charge value versus the longitude of node at different values for the eccentricity at LEO"},
      {15, Balanced::perigee, paper_leo, e, 0.01, 0.1, h, angles_from_zero, 0, 0, 30,
       "Charge value versus the eccentricity at different values for the longitude of node at LEO"},
      {16, Balanced::perigee, paper_leo, e, 0.01, 0.1, g, angles_from_zero, 0, 30, 0,
       "Charge value versus the eccentricity at different values for the argument of perigee at LEO"},
  };
  return specs;
}

constexpr std::array<LawSet, 2> law_sets{LawSet::paper, LawSet::secular};
constexpr std::array<const char*, 4> colours{"#1b9e77", "#d95f02", "#7570b3", "#e7298a"};
constexpr std::size_t samples = 361;
constexpr int picture_width = 1000;
constexpr int picture_height = 650;

const char* charge_key(Balanced b) { return b == Balanced::node ? "q_h" : "q_g"; }

std::string family_label(Element family, double value) {
  return family == Element::e ? fmt::format("e = {:g}", value)
                              : fmt::format("{} = {:g} deg", element_info(family).symbol, value);
}

// The balancing charge (C/kg) at the paper's sun longitude, as `qbal eval` computes it.
std::optional<double> balancing_charge(const FigureSpec& spec, LawSet law_set, double varied, double family) {
  std::array<double, element_count> edge{spec.orbit.a_km, spec.e, inclination_deg, spec.h_deg, spec.g_deg};
  edge[static_cast<std::size_t>(spec.varied)] = varied;
  edge[static_cast<std::size_t>(spec.family)] = family;
  EvaluationRequest rq;
  rq.law_set = law_set;
  rq.env.dipole = DipolePolarity::paper;
  rq.env.srp_accel_m_s2 = spec.orbit.srp_accel_m_s2;
  rq.orbit = orbit_from_km_deg(edge[0], edge[1], edge[2], edge[3], edge[4]);
  rq.window = SunWindow::at(units::deg_to_rad(sun_longitude_deg));
  const Evaluation ev = evaluate(rq);
  return (spec.balanced == Balanced::node ? ev.at_lo.q_h : ev.at_lo.q_g).q_C_kg;
}

std::string column_name(const FigureSpec& spec, LawSet law_set, double family) {
  return fmt::format("{}_C_kg_{}_{}_{:g}", charge_key(spec.balanced), to_string(law_set), element_key(spec.family), family);
}

std::string held_text(const FigureSpec& spec) {
  std::vector<std::string> parts;
  for (const Element el : {Element::e, Element::h, Element::g}) {
    if (el == spec.varied || el == spec.family) continue;
    const double value = el == Element::e ? spec.e : el == Element::h ? spec.h_deg : spec.g_deg;
    parts.push_back(family_label(el, value));
  }
  return fmt::format("{}", fmt::join(parts, ", "));
}

std::string setting_text(const FigureSpec& spec) {
  return fmt::format("{}: a = {:g} km, R_c = {:g} m/s^2, i = {:g} deg, th = {:g} deg, {}", spec.orbit.name, spec.orbit.a_km,
                     spec.orbit.srp_accel_m_s2, inclination_deg, sun_longitude_deg, held_text(spec));
}

std::string figure_csv(const FigureSpec& spec, const Environment& env) {
  std::string out = fmt::format(
      "# qbal {} figure {}: {} (Mostafa et al. 2020)\n"
      "# balancing charge {} (C/kg) at sun longitude {} deg; {}\n"
      "# law sets: paper (the printed equations) and secular (time averages); dipole: {}\n"
      "# constants: {}\n"
      "# empty: the charge is undefined there\n",
      QBAL_VERSION, spec.number, spec.caption, charge_key(spec.balanced), sun_longitude_deg, setting_text(spec),
      describe_polarity(DipolePolarity::paper), environment_json(env).dump());
  out += element_key(spec.varied);
  for (const double f : spec.family_values)
    for (const LawSet law : law_sets) out += "," + column_name(spec, law, f);
  out += '\n';
  for (std::size_t k = 0; k < samples; ++k) {
    const double x = std::lerp(spec.lo, spec.hi, static_cast<double>(k) / static_cast<double>(samples - 1));
    out += fmt::format("{:.12g}", x);
    for (const double f : spec.family_values)
      for (const LawSet law : law_sets) {
        const std::optional<double> q = balancing_charge(spec, law, x, f);
        out += q ? fmt::format(",{}", *q) : std::string(",");
      }
    out += '\n';
  }
  return out;
}

std::string figure_script(const FigureSpec& spec, const std::filesystem::path& csv, const std::filesystem::path& png,
                          const std::filesystem::path& svg) {
  std::string plot = "plot ";
  std::size_t column = 2;
  for (std::size_t f = 0; f < spec.family_values.size(); ++f)
    for (const LawSet law : law_sets) {
      const bool paper = law == LawSet::paper;
      plot += fmt::format("{} using 1:{} with lines lw 2 dt {} lc rgb '{}' {}, \\\n     ", gnuplot_quote(csv.string()),
                          column++, paper ? 1 : 2, colours[f % colours.size()],
                          paper ? "title " + gnuplot_quote(family_label(spec.family, spec.family_values[f])) : "notitle");
    }
  plot += "keyentry with lines lw 2 dt 1 lc rgb 'black' title 'paper law set (printed eqs.)', \\\n"
          "     keyentry with lines lw 2 dt 2 lc rgb 'black' title 'secular law set (time averages)'";
  const std::string title = fmt::format("Figure {}: {}\n{}, dipole {}", spec.number, spec.caption, setting_text(spec),
                                        describe_polarity(DipolePolarity::paper));
  const std::string ylabel = fmt::format("balancing charge {} (C/kg), signed", charge_key(spec.balanced));
  return fmt::format(
      R"(reset
set encoding utf8
set datafile separator comma
set title {title} font ',11'
set xlabel {xlabel}
set ylabel {ylabel}
set xrange [{lo:.17g}:{hi:.17g}]
{xtics}
set format y '%.2e'
set grid
set xzeroaxis lt -1 lw 0.5
set lmargin at screen 0.12
set rmargin at screen 0.97
set tmargin at screen 0.88
set bmargin at screen 0.25
set key at screen 0.5, screen 0.125 center center horizontal maxrows 2 samplen 3 width 2 box
set label 1 {footnote} at screen 0.01, screen 0.02 font ',8'
set terminal pngcairo size {w},{h} font 'DejaVu Sans,11' noenhanced
set output {png}
{plot}
set terminal svg size {w},{h} font 'DejaVu Sans,11' noenhanced
set output {svg}
replot
unset output
)",
      fmt::arg("title", gnuplot_quote(title)), fmt::arg("xlabel", gnuplot_quote(element_label(spec.varied))),
      fmt::arg("ylabel", gnuplot_quote(ylabel)), fmt::arg("lo", spec.lo), fmt::arg("hi", spec.hi),
      fmt::arg("xtics", spec.varied == Element::e ? "" : "set xtics 0, 45, 360"),
      fmt::arg("footnote", gnuplot_quote(fmt::format("qbal {} | data in {}; constants in figures.json", QBAL_VERSION,
                                                     csv.filename().string()))),
      fmt::arg("w", picture_width), fmt::arg("h", picture_height), fmt::arg("png", gnuplot_quote(png.string())),
      fmt::arg("svg", gnuplot_quote(svg.string())), fmt::arg("plot", plot));
}

void run_figures(const std::string& out) {
  StagedOutputs outputs(out, "--out");
  Environment env;
  env.dipole = DipolePolarity::paper;
  nlohmann::json record{{"qbal_version", QBAL_VERSION},
                        {"command", "figures"},
                        {"source", "Mostafa et al. 2020, Symmetry 12, 1423, section 7, Figures 1-16"},
                        {"law_sets", {{"paper", "solid lines: the printed equations"},
                                      {"secular", "dashed lines: the time averages"}}},
                        {"dipole", to_string(DipolePolarity::paper)},
                        {"dipole_moment", "+z"},
                        {"inclination_deg", inclination_deg},
                        {"sun_longitude_deg", sun_longitude_deg},
                        {"charges", "balancing charge per unit mass at the sun longitude, signed, C/kg"},
                        {"figures", nlohmann::json::array()}};
  std::string script;
  for (const FigureSpec& spec : figure_specs()) {
    env.srp_accel_m_s2 = spec.orbit.srp_accel_m_s2;
    const std::string stem = fmt::format("figure_{:02d}", spec.number);
    const std::string csv = figure_csv(spec, env);
    outputs.add(stem + ".csv", csv);
    const auto csv_path = outputs.scratch_file(stem + ".csv", csv);
    script += figure_script(spec, csv_path, outputs.picture(stem + ".png"), outputs.picture(stem + ".svg"));
    record["figures"].push_back({{"number", spec.number},
                                 {"caption", spec.caption},
                                 {"charge", charge_key(spec.balanced)},
                                 {"case", spec.orbit.name},
                                 {"a_km", spec.orbit.a_km},
                                 {"varied", element_key(spec.varied)},
                                 {"range", {spec.lo, spec.hi}},
                                 {"family", element_key(spec.family)},
                                 {"family_values", spec.family_values},
                                 {"held", held_text(spec)},
                                 {"environment", environment_json(env)},
                                 {"files", {stem + ".csv", stem + ".png", stem + ".svg"}}});
  }
  outputs.render(script);
  outputs.add("figures.json", record.dump(2) + "\n");
  const auto written = outputs.commit();
  fmt::print("qbal figures: the paper's Figures 1-16 (paper law set, solid; secular, dashed; dipole {})\n",
             describe_polarity(DipolePolarity::paper));
  fmt::print("wrote {} files in {}\n", written.size(), outputs.directory().string());
}

}  // namespace

void register_figures_command(CLI::App& app) {
  auto out = std::make_shared<std::string>(".");
  CLI::App* cmd = app.add_subcommand(
      "figures",
      "Redraw the paper's Figures 1-16 (Mostafa et al. 2020, section 7): the balancing charge q_h (Figs. 1-10)\n"
      "or q_g (Figs. 11-16) against g, h or e for LEO (a 7100 km, R_c 9.2e-5 m/s^2) and GSO (a 42160 km,\n"
      "R_c 4.2e-5 m/s^2), i 45 deg, sun at th 0, with the paper's printed laws and polarity (m = +z), solid,\n"
      "and the secular (time-averaged) laws dashed in the same colours. Writes figure_NN.csv, .png, .svg\n"
      "and figures.json. Example:  qbal figures --out figures/");
  cmd->add_option("--out", *out, "directory for the outputs (default: the current directory)");
  cmd->callback([out] { run_figures(*out); });
}

}  // namespace qbal::cli

// qbal figures: the paper's Figures 1-16 (Mostafa et al. 2020, section 7) redrawn from its printed
// laws with its polarity (m = +z), with the secular (time-averaged) laws overlaid on each, so that
// the difference between the two shows. One CSV, PNG and SVG per figure, and a JSON record.
#include <array>
#include <cmath>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.hpp"
#include "output.hpp"
#include "paper_cases.hpp"
#include "profile_picture.hpp"
#include "qbal/charge_profile.hpp"
#include "qbal/errors.hpp"
#include "qbal/evaluation.hpp"
#include "qbal/objective.hpp"
#include "shadow_output.hpp"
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
const Charge& balanced_charge(const BalancingCharges& charges, Balanced b) {
  return b == Balanced::node ? charges.q_h : charges.q_g;
}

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
  return balanced_charge(ev.at_lo, spec.balanced).q_C_kg;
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
      describe_polarity(DipolePolarity::paper), json_text(environment_json(env)));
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

// The footnote of every figure: where its numbers are.
std::string figures_footnote_text(const std::filesystem::path& csv) {
  return fmt::format("data in {}; constants in figures.json", csv.filename().string());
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
  const std::string settings = fmt::format(
      R"(set title {title} font ',11'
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
)",
      fmt::arg("title", gnuplot_quote(title)), fmt::arg("xlabel", gnuplot_quote(element_label(spec.varied))),
      fmt::arg("ylabel", gnuplot_quote(ylabel)), fmt::arg("lo", spec.lo), fmt::arg("hi", spec.hi),
      fmt::arg("xtics", spec.varied == Element::e ? "" : "set xtics 0, 45, 360"));
  return csv_picture_script(png, svg, picture_width, picture_height, settings + footnote_label(figures_footnote_text(csv)), plot);
}

// ---------------------------------------------------------------------------------------------
// qbal's own figures, not the paper's: what the Earth's shadow does to q_h and q_g over a year,
// and the switched charge that holds h and g at once. Secular laws and the Earth's polarity, the
// defaults of `qbal eval`, so that each curve is what `qbal eval` prints for its orbit.

constexpr DipolePolarity own_figures_dipole = DipolePolarity::earth;

Environment leo_environment() {
  Environment env;
  env.dipole = own_figures_dipole;
  env.srp_accel_m_s2 = paper_leo.srp_accel_m_s2;
  return env;
}

// One of qbal's own figures: its file stem, the data and script it is drawn from, its record.
struct OwnFigure {
  std::string stem;
  std::string csv;
  std::function<std::string(const std::filesystem::path& csv, const std::filesystem::path& png,
                            const std::filesystem::path& svg)>
      script;
  nlohmann::json record;
};

// The shadow year: the paper's LEO case at the worked point of docs/physics.md (e = 0.05,
// h = 0.7 rad, g = 1.1 rad), th over a full year.
constexpr std::array year_shadow_models{ShadowModel::none, ShadowModel::cylindrical, ShadowModel::conical};
constexpr std::array year_charges{Balanced::node, Balanced::perigee};
constexpr int year_picture_height = 1000;
const char* const year_caption = "q_h and q_g over a year of sun longitude, with and without the Earth's shadow, at LEO";

constexpr double year_e = 0.05, year_h_rad = 0.7, year_g_rad = 1.1;

Orbit year_orbit() {
  return {units::km_to_m(paper_leo.a_km), year_e, units::deg_to_rad(paper_leo.i_deg), year_h_rad, year_g_rad};
}

std::string year_setting_text() {
  return fmt::format("{}, the paper's worked point: a = {:g} km, e = {:g}, i = {:g} deg, h = {:g} rad, g = {:g} rad, "
                     "R_c = {:g} m/s^2",
                     paper_leo.name, paper_leo.a_km, year_e, paper_leo.i_deg, year_h_rad, year_g_rad,
                     paper_leo.srp_accel_m_s2);
}

std::vector<std::string_view> year_shadow_names() {
  std::vector<std::string_view> names;
  for (const ShadowModel model : year_shadow_models) names.push_back(to_string(model));
  return names;
}

std::string year_column(Balanced charge, ShadowModel model) {
  return fmt::format("{}_C_kg_shadow_{}", charge_key(charge), to_string(model));
}

// The constant balancing charges at each th, as `qbal eval --theta-deg th --shadow MODEL` forms
// them (evaluate_shadow: the secular SRP rates over the lit arcs, none included).
std::string year_csv(const Environment& env) {
  EvaluationRequest rq;
  rq.env = env;
  rq.orbit = year_orbit();
  std::string rows, status;
  for (std::size_t k = 0; k < samples; ++k) {
    const double th_deg = std::lerp(0.0, 360.0, static_cast<double>(k) / static_cast<double>(samples - 1));
    rq.window = SunWindow::at(units::deg_to_rad(th_deg));
    std::vector<ShadowEvaluation> by_model;
    for (const ShadowModel model : year_shadow_models) by_model.push_back(evaluate_shadow(rq, model));
    rows += fmt::format("{:.12g}", th_deg);
    for (const Balanced charge : year_charges)
      for (const ShadowEvaluation& s : by_model) {
        const std::optional<double> q = balanced_charge(s.at_lo, charge).q_C_kg;
        rows += q ? fmt::format(",{}", *q) : std::string(",");
      }
    for (std::size_t m = 1; m < by_model.size(); ++m) rows += fmt::format(",{}", by_model[m].srp.shadow_fraction);
    rows += '\n';
    // A charge's status is the same at every date and with every shadow (balance.hpp).
    if (k == 0)
      status = fmt::format("q_h {}, q_g {}", to_string(by_model[0].at_lo.q_h.status),
                           to_string(by_model[0].at_lo.q_g.status));
  }
  std::string out = fmt::format(
      "# qbal {}: {}\n"
      "# {}\n"
      "# in degrees: {}\n"
      "# balancing charges, constant along the orbit, signed, C/kg: q_h holds the node, q_g the perigee; "
      "shadow fraction: of the period (time)\n"
      "# law set: secular (SRP over the lit arcs); dipole: {}; shadow models: {}\n"
      "# status: {} (the same at every th; an undefined charge is an empty cell)\n"
      "# constants: {}\n"
      "th_deg",
      QBAL_VERSION, year_caption, year_setting_text(), orbit_text(year_orbit()), describe_polarity(env.dipole),
      fmt::join(year_shadow_names(), ", "), status,
      json_text(environment_json(env)));
  for (const Balanced charge : year_charges)
    for (const ShadowModel model : year_shadow_models) out += "," + year_column(charge, model);
  for (std::size_t m = 1; m < year_shadow_models.size(); ++m)
    out += fmt::format(",shadow_fraction_{}", to_string(year_shadow_models[m]));
  return out + '\n' + rows;
}

// Three panels on one th axis: q_h, q_g, and the shadow fraction that makes them differ.
std::string year_script(const std::filesystem::path& csv, const std::filesystem::path& png,
                        const std::filesystem::path& svg) {
  constexpr std::array<const char*, 3> looks{"lw 2 dt 1 lc rgb '#1b9e77'", "lw 2 dt 1 lc rgb '#d95f02'",
                                             "lw 2 dt 2 lc rgb '#7570b3'"};
  const auto curves = [&](std::size_t first_column, std::size_t first_model) {
    std::vector<std::string> parts;
    for (std::size_t m = first_model; m < year_shadow_models.size(); ++m)
      parts.push_back(fmt::format("{} using 1:{} with lines {} notitle", gnuplot_quote(csv.string()),
                                  first_column + m - first_model, looks[m]));
    return fmt::format("{}", fmt::join(parts, ", \\\n     "));
  };
  std::vector<std::string> keys;
  for (std::size_t m = 0; m < year_shadow_models.size(); ++m)
    keys.push_back(fmt::format("keyentry with lines {} title {}", looks[m],
                               gnuplot_quote(fmt::format("shadow {}", to_string(year_shadow_models[m])))));
  const std::size_t models = year_shadow_models.size();
  const std::string title =
      fmt::format("{}\n{}\nsecular laws (SRP over the lit arcs), dipole {}; conical dashed over cylindrical",
                  year_caption, year_setting_text(), describe_polarity(own_figures_dipole));
  const std::string settings = R"(set xrange [0:360]
set xtics 0, 30, 360
set grid
set xzeroaxis lt -1 lw 0.5
set lmargin at screen 0.12
set rmargin at screen 0.97
)";
  const std::string drawing = fmt::format(
      R"(set multiplot title {title} font ',11'
{footnote}set tmargin at screen 0.88
set bmargin at screen 0.64
set format x ''
set format y '%.1e'
set ylabel 'q_h (C/kg), holds the node h'
plot {q_h}
unset label 1
set tmargin at screen 0.61
set bmargin at screen 0.37
set ylabel 'q_g (C/kg), holds the perigee g'
plot {q_g}
set tmargin at screen 0.34
set bmargin at screen 0.18
set format x '%g'
set format y '%.2f'
set yrange [0:*]
set xlabel 'sun true longitude th (deg)'
set ylabel 'shadow fraction'
set key at screen 0.5, screen 0.075 center center horizontal samplen 3 width 2 box
plot {fraction}, \
     {keys}
unset multiplot)",
      fmt::arg("title", gnuplot_quote(title)), fmt::arg("footnote", footnote_label(figures_footnote_text(csv))), fmt::arg("q_h", curves(2, 0)),
      fmt::arg("q_g", curves(2 + models, 0)), fmt::arg("fraction", curves(2 + 2 * models, 1)),
      fmt::arg("keys", fmt::join(keys, ", \\\n     ")));
  return csv_picture_script(png, svg, picture_width, year_picture_height, settings, drawing);
}

OwnFigure year_figure() {
  const Environment env = leo_environment();
  return {"shadow_year", year_csv(env),
          year_script,
          {{"name", "shadow_year"},
           {"caption", year_caption},
           {"case", paper_leo.name},
           {"orbit", orbit_json(year_orbit())},
           {"orbit_source", year_setting_text()},
           {"law_set", to_string(LawSet::secular)},
           {"dipole", to_string(own_figures_dipole)},
           {"shadow_models", year_shadow_names()},
           {"varied", "th_deg"},
           {"range", {0.0, 360.0}},
           {"charges", "q_h and q_g, constant balancing charges per unit mass, signed, C/kg"},
           {"environment", environment_json(env)}}};
}

// The hold profile: the least-peak switched charge holding h and g, at the optimum that
// `qbal optimize problems/leo_hold_node_perigee.toml` reports (its digits as printed; seed 1, a and
// e at their lower bounds), at the date of the problem's window (a full year) where its peak is
// largest. The problem's settings: secular laws, the Earth's polarity, no shadow.
const char* const hold_caption = "least-peak switched charge q(M) holding h and g at once, along one orbit";
const char* const hold_problem = "problems/leo_hold_node_perigee.toml";
const HeldSet hold_elements{Element::h, Element::g};

Orbit hold_orbit() { return orbit_from_km_deg(6878.0, 0.001, 45.0, 180.0, 270.0); }

ChargeProfile hold_profile(const Environment& env) {
  const ChargeProfile p = peak_charge_profile(hold_orbit(), env, hold_elements, ChargeFamily::switched,
                                              SunWindow::full_year(), ShadowModel::none);
  if (p.status != ProfileStatus::ok)
    throw InternalError(fmt::format("the hold profile of figure {} is {}: {}", hold_problem, to_string(p.status), p.reason));
  return p;
}

ProfileDescription hold_description(const ChargeProfile& p, const Environment& env, const std::filesystem::path& csv) {
  return {hold_caption,
          profile_setting_lines(p, hold_orbit(), env, SunWindow::full_year(), fmt::format("optimum of {}", hold_problem)),
          figures_footnote_text(csv)};
}

OwnFigure hold_figure() {
  const Environment env = leo_environment();
  const ChargeProfile p = hold_profile(env);
  return {"hold_profile", profile_csv(p, hold_orbit(), env, hold_description(p, env, "hold_profile.csv")),
          [p, env](const std::filesystem::path& csv, const std::filesystem::path& png, const std::filesystem::path& svg) {
            return profile_script(p, hold_orbit(), env, hold_description(p, env, csv), csv, png, svg);
          },
          {{"name", "hold_profile"},
           {"caption", hold_caption},
           {"problem", hold_problem},
           {"orbit", orbit_json(hold_orbit())},
           {"orbit_source", fmt::format("the optimum qbal optimize {} reports (seed 1), as printed", hold_problem)},
           {"law_set", to_string(LawSet::secular)},
           {"dipole", to_string(own_figures_dipole)},
           {"shadow", to_string(p.shadow)},
           {"held", p.held.to_string()},
           {"charge", to_string(p.family)},
           {"objective", objective_key(Objective::switched(p.held))},
           {"window_deg", {0.0, 360.0}},
           {"sun_longitude_deg", degrees_shown(p.sun_longitude_rad)},
           {"peak_C_kg", p.peak_C_kg},
           {"q_at_perigee_C_kg", p.sign_at_perigee * p.peak_C_kg},
           {"switch_mean_anomalies_deg", switch_anomalies_deg(p)},
           {"fraction_positive", p.fraction_positive},
           {"environment", environment_json(env)}}};
}

void run_figures(const std::string& out) {
  StagedOutputs outputs(output_dir(out, "", "figures"), "--out");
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
  record["qbal_figures"] = nlohmann::json::array();
  for (const OwnFigure& figure : {year_figure(), hold_figure()}) {
    outputs.add(figure.stem + ".csv", figure.csv);
    const auto csv_path = outputs.scratch_file(figure.stem + ".csv", figure.csv);
    script += figure.script(csv_path, outputs.picture(figure.stem + ".png"), outputs.picture(figure.stem + ".svg"));
    nlohmann::json entry = figure.record;
    entry["files"] = {figure.stem + ".csv", figure.stem + ".png", figure.stem + ".svg"};
    record["qbal_figures"].push_back(entry);
  }
  outputs.render(script);
  outputs.add("figures.json", json_text(record, 2) + "\n");
  const auto written = outputs.commit();
  fmt::print("qbal figures: the paper's Figures 1-16 (paper law set, solid; secular, dashed; dipole {})\n",
             describe_polarity(DipolePolarity::paper));
  fmt::print("and qbal's own: q_h, q_g over a year with and without the shadow (shadow_year), the switched q(M) "
             "holding h, g (hold_profile); secular, dipole {}\n",
             describe_polarity(own_figures_dipole));
  fmt::print("wrote {} files in {}\n", written.size(), outputs.directory().string());
}

}  // namespace

void register_figures_command(CLI::App& app) {
  auto out = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "figures",
      "Redraw the paper's Figures 1-16: Mostafa et al. 2020, section 7, the balancing charge q_h (Figs. 1-10)\n"
      "or q_g (Figs. 11-16) against g, h or e for LEO (a 7100 km, R_c 9.2e-5 m/s^2) and GSO (a 42160 km,\n"
      "R_c 4.2e-5 m/s^2), i 45 deg, sun at th 0, with the paper's printed laws and polarity (m = +z), solid,\n"
      "and the secular (time-averaged) laws dashed in the same colours. Writes figure_NN.csv, .png, .svg.\n"
      "And two of qbal's own, with the secular laws and the Earth's polarity (m = -z):\n"
      "  shadow_year: q_h and q_g against the sun's longitude th over a year (0..360 deg) at the paper's\n"
      "    LEO worked point (e 0.05, h 0.7 rad, g 1.1 rad), with shadow none, cylindrical and conical, and\n"
      "    the shadow fraction;\n"
      "  hold_profile: the least-peak switched charge q(M) holding h and g at once along one orbit (mean\n"
      "    anomaly M 0..360 deg, +-t* with the switches marked) over the rates of h and g per unit charge,\n"
      "    at the optimum of problems/leo_hold_node_perigee.toml, at the sun longitude of its peak over\n"
      "    the year (qbal eval --hold ... --profile FILE.csv draws the same for any orbit).\n"
      "Each as .csv, .png and .svg, all recorded in figures.json. Example:  qbal figures --out figures/");
  add_out_option(*cmd, *out, "");
  cmd->callback([out] { run_figures(*out); });
}

}  // namespace qbal::cli

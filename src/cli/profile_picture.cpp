#include "profile_picture.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "gnuplot.hpp"
#include "output.hpp"
#include "qbal/objective.hpp"
#include "workflow_outputs.hpp"
#include "qbal/errors.hpp"
#include "qbal/lorentz_gauss_rates.hpp"

namespace qbal::cli {

namespace {

constexpr int picture_width_px = 1000;
constexpr int picture_height_px = 650;
constexpr int steps_per_orbit = 720;  // 0.5 deg of M: smooth rates, and the step drawn exactly at the switches

struct ProfileRow {
  double m_deg;
  double q_C_kg;
  ElementRates gamma;  // per C/kg
};

// The rows of profile_csv. Arc k (between switch k - 1 and switch k) holds the charge
// sign_at_perigee * peak * (-1)^k; a grid point on a switch is left to the switch's pair.
std::vector<ProfileRow> profile_rows(const ChargeProfile& p, const Orbit& orbit, const Environment& env) {
  if (p.status != ProfileStatus::ok)
    throw InternalError(fmt::format("a {} profile has no charge history to write", to_string(p.status)));
  const std::vector<double>& switches = p.switch_mean_anomalies_rad;
  std::vector<ProfileRow> rows;
  const auto add = [&](double m_deg, double m_rad, double q) {
    rows.push_back({m_deg, q, lorentz_gauss_rates(orbit, env, m_rad)});
  };
  double q = p.sign_at_perigee * p.peak_C_kg;
  std::size_t next = 0;  // the next switch
  for (std::size_t step = 0; step <= steps_per_orbit; ++step) {
    const double m_deg = 360.0 * static_cast<double>(step) / steps_per_orbit;  // exact: 0.5 deg steps
    for (; next < switches.size() && units::rad_to_deg(switches[next]) <= m_deg; ++next) {
      const double switch_deg = units::rad_to_deg(switches[next]);
      add(switch_deg, switches[next], q);
      q = -q;
      add(switch_deg, switches[next], q);
    }
    if (next > 0 && units::rad_to_deg(switches[next - 1]) == m_deg) continue;
    add(m_deg, units::deg_to_rad(m_deg), q);
  }
  return rows;
}

std::string gamma_column(Element x) { return fmt::format("Gamma_{}_{}_per_C_kg", element_info(x).symbol, rate_unit(x).key); }

// The largest |Gamma_x| along the orbit, which the picture divides Gamma_x by.
double largest_rate(const std::vector<ProfileRow>& rows, Element x) {
  double largest = 0.0;
  for (const ProfileRow& r : rows) largest = std::max(largest, std::abs(r.gamma[x]));
  return largest;
}

std::string switches_text(const ChargeProfile& p) {
  const std::vector<double> switches = switch_anomalies_deg(p);
  return switches.empty() ? std::string("no switch: a constant charge")
                          : fmt::format("switches at M = {} deg", fmt::join(switches, ", "));
}

}  // namespace

std::vector<std::string> profile_setting_lines(const ChargeProfile& p, const Orbit& orbit, const Environment& env,
                                               const SunWindow& window, const std::string& source) {
  const Objective objective = Objective::of_profile(p.held, p.family);
  const std::string date = window.lo_rad == window.hi_rad
                               ? fmt::format("th = {} deg", degrees_shown(p.sun_longitude_rad))
                               : fmt::format("th = {} deg, where the peak over the {} is largest",
                                             degrees_shown(p.sun_longitude_rad), describe_window(window));
  return {source.empty() ? orbit_text(orbit) : fmt::format("{}: {}", source, orbit_text(orbit)),
          fmt::format("R_c = {} m/s^2, {}", env.srp_accel_m_s2, date),
          describe_model(LawSet::secular, env.dipole, p.shadow, objective_key(objective))};
}

std::vector<double> switch_anomalies_deg(const ChargeProfile& p) {
  std::vector<double> out;
  for (const double m : p.switch_mean_anomalies_rad) out.push_back(units::rad_to_deg(m));
  return out;
}

std::string profile_csv(const ChargeProfile& p, const Orbit& orbit, const Environment& env,
                        const ProfileDescription& d) {
  const std::vector<ProfileRow> rows = profile_rows(p, orbit, env);
  const std::vector<Element> held = p.held.elements();
  std::string header = "M_deg,q_C_kg";
  for (const Element x : held) header += fmt::format(",{}", gamma_column(x));
  std::string body;
  for (const ProfileRow& r : rows) {
    body += fmt::format("{},{}", r.m_deg, r.q_C_kg);
    for (const Element x : held) body += fmt::format(",{}", r.gamma[x]);
    body += '\n';
  }
  return fmt::format(
      "# qbal {}: {}\n"
      "# {}\n"
      "# peak |q| = t* = {} C/kg; q at perigee {:+} C/kg; {}; fraction of the period at +t*: {}\n"
      "# rows: every {} deg of mean anomaly M from perigee, and each switch twice (the charge just before it, "
      "then just after)\n"
      "# Gamma_x: the Gauss rate of held element x per unit charge at M (SI: m/s, 1/s or rad/s per C/kg); "
      "q(M) drives x at the time average of q Gamma_x\n"
      "# constants: {}\n"
      "{}\n{}",
      QBAL_VERSION, d.caption, fmt::join(d.setting_lines, "\n# "), p.peak_C_kg, p.sign_at_perigee * p.peak_C_kg,
      switches_text(p), p.fraction_positive, 360.0 / steps_per_orbit, json_text(environment_json(env)), header, body);
}

std::string profile_script(const ChargeProfile& p, const Orbit& orbit, const Environment& env,
                           const ProfileDescription& d, const std::filesystem::path& csv,
                           const std::filesystem::path& png, const std::filesystem::path& svg) {
  constexpr double narrow_arc_deg = 3.6;  // 1% of the orbit: a few pixels wide
  constexpr std::array<const char*, element_count> rate_colours{"#66a61e", "#e6ab02", "#a6761d", "#1b9e77", "#e7298a"};
  const std::vector<ProfileRow> rows = profile_rows(p, orbit, env);
  const std::vector<double> switches = switch_anomalies_deg(p);
  // Arrows 1..n are the switches' lines, and the pointers at narrow arcs come after them: an
  // arrow's tag names it, and a second `set arrow` of one tag would redraw the first.
  std::string marks;
  int arrow = 0;
  for (const double m : switches)
    marks += fmt::format("set arrow {0} from {1:.17g}, graph 0 to {1:.17g}, graph 1 nohead dt 3 lw 1.5 lc rgb '#7570b3'\n",
                         ++arrow, m);
  int label = 1;  // label 1 is the footnote
  for (std::size_t k = 0; k + 1 < switches.size(); ++k) {
    const double lo = switches[k], hi = switches[k + 1];
    if (hi - lo >= narrow_arc_deg) continue;
    const double mid = 0.5 * (lo + hi), q = p.charge_C_kg(units::deg_to_rad(mid));
    const bool room_right = mid + 100.0 < 360.0;  // the label is about 90 deg of M wide
    marks += fmt::format(
        "set label {label} {text} at {x:.17g}, {y:.17g} {side} front\n"
        "set arrow {arrow} from {x:.17g}, {y:.17g} to {mid:.17g}, {q:.17g} head filled size screen 0.01, 20 lc rgb 'black'\n",
        fmt::arg("label", ++label), fmt::arg("arrow", ++arrow),
        fmt::arg("text", gnuplot_quote(fmt::format("{:+.6e} C/kg on\nM {:.4f}..{:.4f} deg", q, lo, hi))),
        fmt::arg("x", room_right ? mid + 8.0 : mid - 8.0), fmt::arg("y", 0.5 * q), fmt::arg("side", room_right ? "left" : "right"),
        fmt::arg("mid", mid), fmt::arg("q", q));
  }
  const std::string history_line =
      switches.empty() ? switches_text(p)
                       : fmt::format("switches at M = {:.4f} deg; +t* on {:.1f}% of the period", fmt::join(switches, ", "),
                                     100.0 * p.fraction_positive);
  const std::string settings = fmt::format(
      R"(set title {title} font ',10'
set xlabel 'mean anomaly M from perigee (deg)'
set ylabel 'charge per unit mass q (C/kg)'
set y2label 'held rate per unit charge, Γ_x(M) / max over M of |Γ_x|'
set xrange [0:360]
set xtics 0, 45, 360
set yrange [{lo:.17g}:{hi:.17g}]
set y2range [-1.3:1.3]
set ytics nomirror
set y2tics -1, 0.5, 1
set format y '%.2e'
set grid
set xzeroaxis lt -1 lw 0.5
set lmargin at screen 0.12
set rmargin at screen 0.90
set tmargin at screen 0.82
set bmargin at screen 0.29
{marks}set key at screen 0.5, screen 0.13 center center vertical maxrows 3 samplen 3 width 2 box
{footnote})",
      fmt::arg("title",
               gnuplot_quote(fmt::format("{}\n{}\n{}", d.caption, fmt::join(d.setting_lines, "\n"), history_line))),
      fmt::arg("lo", -1.3 * p.peak_C_kg), fmt::arg("hi", 1.3 * p.peak_C_kg), fmt::arg("marks", marks),
      fmt::arg("footnote", footnote_label(d.footnote)));
  const std::string data = gnuplot_quote(csv.string());
  std::string rates;
  std::size_t column = 3;
  for (const Element x : p.held.elements()) {
    // Not zero: a held element whose rate vanished all along the orbit would make the profile's
    // status no_authority or dependent_rates, and there would be no profile to draw.
    const double largest = largest_rate(rows, x);
    rates += fmt::format(
        ", \\\n     {data} using 1:(${column} / {scale:.17g}) axes x1y2 with lines lw 1.5 lc rgb '{colour}' title {title}",
        fmt::arg("data", data), fmt::arg("column", column++), fmt::arg("scale", largest),
        fmt::arg("colour", rate_colours[index(x)]),
        fmt::arg("title", gnuplot_quote(fmt::format("Γ_{}(M) / {:.3e} {} per C/kg", element_info(x).symbol, largest,
                                                    rate_unit(x).text))));
  }
  const std::string drawing = fmt::format(
      "plot {data} using 1:2 with lines lw 2.5 lc rgb '#d95f02' title {history}, \\\n"
      "     {t:.17g} with lines lw 1 dt 2 lc rgb 'black' title {peak}, \\\n"
      "     {minus_t:.17g} with lines lw 1 dt 2 lc rgb 'black' notitle{switch_key}{rates}",
      fmt::arg("data", data),
      fmt::arg("history", gnuplot_quote(p.family == ChargeFamily::switched ? "q(M), switched between +t* and -t*"
                                                                           : "q(M), constant along the orbit")),
      fmt::arg("t", p.peak_C_kg), fmt::arg("minus_t", -p.peak_C_kg),
      fmt::arg("peak", gnuplot_quote(fmt::format("+-t* = +-{:.6e} C/kg, the least peak", p.peak_C_kg))),
      fmt::arg("switch_key", switches.empty() ? ""
                                              : ", \\\n     keyentry with lines dt 3 lw 1.5 lc rgb '#7570b3' title "
                                                "'a switch of q(M)'"),
      fmt::arg("rates", rates));
  return csv_picture_script(png, svg, picture_width_px, picture_height_px, settings, drawing);
}

}  // namespace qbal::cli

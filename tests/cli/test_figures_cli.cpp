// `qbal figures`: the paper's Figures 1-16 as CSV, PNG and SVG, their data checked against
// `qbal eval --json` (the paper law set and polarity, and the secular overlay); qbal's own two
// (shadow_year: q_h, q_g over a year with and without the shadow, checked against `qbal eval
// --shadow ... --json`; hold_profile: the switched q(M) holding h and g, checked against `qbal eval
// --hold h,g`); pictures checked as real PNG and SVG files, and a bad --out or a failing gnuplot
// leaving no file behind.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/workflow_cli.hpp"

namespace {

using nlohmann::json;
using namespace workflow_cli;

// All figures are drawn once for the whole suite: one gnuplot run makes the 36 pictures.
class FiguresCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir();
    run_ = new CliRun(qbal({"figures", "--out", (*dir_ / "figs").string()}));
  }
  static void TearDownTestSuite() {
    delete run_;
    delete dir_;
  }
  static fs::path out() { return *dir_ / "figs"; }
  static std::string stem(int n) { return (n < 10 ? "figure_0" : "figure_") + std::to_string(n); }
  // The record of one of qbal's own figures, by name.
  static json own_record(const std::string& name) {
    const json record = json::parse(slurp(out() / "figures.json"));
    for (const json& figure : record.at("qbal_figures"))
      if (figure.at("name") == name) return figure;
    ADD_FAILURE() << "no figure " << name << " in figures.json";
    return json::object();
  }

  static ScratchDir* dir_;
  static CliRun* run_;
};
ScratchDir* FiguresCli::dir_ = nullptr;
CliRun* FiguresCli::run_ = nullptr;

TEST_F(FiguresCli, WritesSixteenFiguresWithTheirDataAndARecord) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  EXPECT_EQ(files_in(out()).size(), 18u * 3u + 1u);
  for (int n = 1; n <= 16; ++n) {
    const auto [width, height] = png_size(out() / (stem(n) + ".png"));
    EXPECT_EQ(width, 1000u) << stem(n);
    EXPECT_EQ(height, 650u) << stem(n);
    expect_svg(out() / (stem(n) + ".svg"), 1000, 650);
    const std::string csv = slurp(out() / (stem(n) + ".csv"));
    EXPECT_NE(csv.find("dipole: paper (m = +z)"), std::string::npos) << stem(n);
    EXPECT_NE(csv.find("\"srp_accel_m_s2\""), std::string::npos) << stem(n);
  }
  const json record = json::parse(slurp(out() / "figures.json"));
  EXPECT_EQ(record.at("dipole_moment"), "+z");
  EXPECT_FALSE(record.at("qbal_version").get<std::string>().empty());
  ASSERT_EQ(record.at("figures").size(), 16u);
  EXPECT_EQ(record.at("figures")[0].at("charge"), "q_h");
  EXPECT_EQ(record.at("figures")[15].at("charge"), "q_g");
}

// Reads one figure's columns: the varied element, then <charge>_C_kg_<law set>_<family>_<value>.
struct FigureColumn {
  std::string law_set;
  std::string family;
  std::string value;
};
FigureColumn parse_column(const std::string& name) {
  const std::string marker = "_C_kg_";
  const auto at = name.find(marker);
  EXPECT_NE(at, std::string::npos) << name;
  const std::string rest = name.substr(at + marker.size());  // e.g. "paper_h_deg_30"
  const auto law_end = rest.find('_'), value_start = rest.rfind('_');
  FigureColumn column{rest.substr(0, law_end), rest.substr(law_end + 1, value_start - law_end - 1),
                      rest.substr(value_start + 1)};
  EXPECT_TRUE(column.law_set == "paper" || column.law_set == "secular") << name;
  EXPECT_TRUE(column.family == "e" || column.family == "h_deg" || column.family == "g_deg") << name;
  return column;
}

// Each figure's data against `qbal eval --json` with the same orbit: the signed balancing charge
// at the window's start (th = 0).
TEST_F(FiguresCli, DataAgreesWithEvalForBothLawSets) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  const json record = json::parse(slurp(out() / "figures.json"));
  for (const json& figure : record.at("figures")) {
    const int n = figure.at("number").get<int>();
    const Csv csv = read_csv(out() / (stem(n) + ".csv"));
    ASSERT_EQ(csv.rows.size(), 361u) << n;
    ASSERT_EQ(csv.columns.size(), 1u + 2u * figure.at("family_values").size()) << n;
    const std::string varied = csv.columns[0];
    EXPECT_EQ(varied, figure.at("varied").get<std::string>());
    const std::string charge = figure.at("charge");
    // The held element of e, h, g, from the record ("e = 0.05" or "g = 90 deg").
    const std::string held_text = figure.at("held");
    ASSERT_EQ(held_text.substr(1, 3), " = ") << held_text;
    const std::string held_symbol = held_text.substr(0, 1);
    const std::string held_value = held_text.substr(4, held_text.find(' ', 4) - 4);
    const std::string held_key = held_symbol == "e" ? "e" : held_symbol + "_deg";
    // One row and one family value per figure (both law sets), different from figure to figure.
    const std::size_t families = figure.at("family_values").size();
    const std::size_t row = (40 + 23 * static_cast<std::size_t>(n)) % csv.rows.size();
    const std::size_t first = 1 + 2 * (static_cast<std::size_t>(n) % families);
    for (std::size_t c = first; c < first + 2; ++c) {
      const FigureColumn col = parse_column(csv.columns[c]);
      std::map<std::string, std::string> orbit{{varied, csv.rows[row][0]}, {col.family, col.value}, {held_key, held_value}};
      const CliRun ev = qbal({"eval", "--json", "--preset", figure.at("case") == "LEO" ? "leo" : "gso", "--model",
                              col.law_set, "--dipole", "paper", "--e", orbit.at("e"), "--h-deg", orbit.at("h_deg"),
                              "--g-deg", orbit.at("g_deg")});
      ASSERT_EQ(ev.exit_code, 0) << ev.err;
      const json expected = json::parse(ev.out).at(charge);
      const std::string& cell = csv.rows[row][c];
      if (expected.is_null()) {
        EXPECT_EQ(cell, "");
      } else {
        EXPECT_NEAR(std::stod(cell), expected.get<double>(), 1e-9 * std::abs(expected.get<double>()))
            << stem(n) << " row " << row << " " << csv.columns[c];
      }
    }
  }
}

// The overlay is there to show how far the printed laws are from the time averages.
TEST_F(FiguresCli, PaperAndSecularCurvesDiffer) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  for (int n = 1; n <= 16; ++n) {
    const Csv csv = read_csv(out() / (stem(n) + ".csv"));
    double largest_paper = 0.0, largest_difference = 0.0;
    for (const auto& row : csv.rows)
      for (std::size_t c = 1; c + 1 < row.size(); c += 2) {
        if (row[c].empty() || row[c + 1].empty()) continue;
        const double paper = std::stod(row[c]), secular = std::stod(row[c + 1]);
        largest_paper = std::max(largest_paper, std::abs(paper));
        largest_difference = std::max(largest_difference, std::abs(paper - secular));
      }
    EXPECT_GT(largest_difference, 0.1 * largest_paper) << stem(n);
  }
}

TEST_F(FiguresCli, OwnFiguresArePicturesNamingTheirModel) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  for (const auto& [name, height] : {std::pair{"shadow_year", 1000u}, std::pair{"hold_profile", 650u}}) {
    const json record = own_record(name);
    EXPECT_EQ(record.at("files"), json({std::string(name) + ".csv", std::string(name) + ".png", std::string(name) + ".svg"}));
    EXPECT_EQ(record.at("dipole"), "earth") << name;
    EXPECT_EQ(record.at("law_set"), "secular") << name;
    EXPECT_EQ(png_size(out() / (std::string(name) + ".png")), std::pair(1000u, height)) << name;
    expect_svg(out() / (std::string(name) + ".svg"), 1000, static_cast<int>(height));
    const std::string csv = slurp(out() / (std::string(name) + ".csv"));
    EXPECT_NE(csv.find("earth (m = -z)"), std::string::npos) << name;
    EXPECT_NE(csv.find("shadow"), std::string::npos) << name;
    EXPECT_NE(csv.find("C/kg"), std::string::npos) << name;
    EXPECT_NE(csv.find("\"srp_accel_m_s2\":9.2e-05"), std::string::npos) << name;
    for (const char* bad : {"nan", "inf"}) EXPECT_EQ(csv.find(bad), std::string::npos) << name << ": " << bad;
  }
}

// The SVG is drawn as the PNG is: its numeric tick labels span the figure's data. (Drawn twice from one
// body, the year's SVG once kept the last panel's y range [0:*], which cut both charges' panels off
// below zero, while the PNG was right.)
TEST_F(FiguresCli, EachOwnSvgsAxesSpanItsData) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  // Every column of shadow_year against every number label; hold_profile's q alone against the
  // labels of its q axis (written %.2e: its rates are drawn scaled, against an axis of their own).
  for (const std::string name : {"shadow_year", "hold_profile"}) {
    const bool q_alone = name == "hold_profile";
    const Csv csv = read_csv(out() / (name + ".csv"));
    const std::size_t columns = q_alone ? 1 : csv.columns.size() - 1;
    double lo = 0, hi = 0;
    for (const auto& row : csv.rows)
      for (std::size_t k = 1; k <= columns && k < row.size(); ++k)
        if (!row[k].empty()) {
          lo = std::min(lo, std::stod(row[k]));
          hi = std::max(hi, std::stod(row[k]));
        }
    const std::string svg = slurp(out() / (name + ".svg"));
    double label_lo = 0, label_hi = 0;
    for (std::size_t at = svg.find("<text>"); at != std::string::npos; at = svg.find("<text>", at + 1)) {
      const std::string text = svg.substr(at + 6, svg.find("</text>", at) - at - 6);
      char* end = nullptr;
      const double value = std::strtod(text.c_str(), &end);
      if (!text.empty() && end == text.c_str() + text.size() && (!q_alone || text.find('e') != std::string::npos)) {
        label_lo = std::min(label_lo, value);
        label_hi = std::max(label_hi, value);
      }
    }
    EXPECT_LE(label_lo, lo) << name << ": the SVG's axes stop above the data's least value";
    EXPECT_GE(label_hi, hi) << name << ": the SVG's axes stop below the data's largest value";
  }
}

// The orbit of an own figure as `qbal eval` flags, its numbers as figures.json prints them.
std::vector<std::string> orbit_flags(const json& orbit) {
  std::vector<std::string> flags;
  for (const auto& [key, flag] : {std::pair{"a_km", "--a-km"}, std::pair{"e", "--e"}, std::pair{"i_deg", "--i-deg"},
                                  std::pair{"h_deg", "--h-deg"}, std::pair{"g_deg", "--g-deg"}}) {
    flags.push_back(flag);
    flags.push_back(orbit.at(key).dump());
  }
  return flags;
}

// shadow_year against `qbal eval --json` at several th: shadow none against eval's own balance
// (evaluate, not the shadow path), cylindrical and conical against its shadow block.
TEST_F(FiguresCli, ShadowYearAgreesWithEval) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  const json record = own_record("shadow_year");
  EXPECT_EQ(record.at("orbit").at("a_km"), 7100.0);
  EXPECT_EQ(record.at("orbit").at("e"), 0.05);
  EXPECT_NEAR(record.at("orbit").at("h_deg").get<double>(), 40.10704565915762, 1e-12);
  const Csv csv = read_csv(out() / "shadow_year.csv");
  ASSERT_EQ(csv.rows.size(), 361u);
  ASSERT_EQ(csv.columns.size(), 9u);
  EXPECT_NE(slurp(out() / "shadow_year.csv").find("# status: q_h ok, q_g ok"), std::string::npos);
  for (const auto& row : csv.rows)
    for (const std::string& cell : row) EXPECT_FALSE(cell.empty()) << row[0];  // every charge is defined here
  // The tolerance of each column: 1e-10 of its largest value (a charge crosses zero in the year).
  const auto scale = [&](std::size_t column) {
    double largest = 0.0;
    for (const auto& row : csv.rows) largest = std::max(largest, std::abs(std::stod(row[column])));
    return largest;
  };
  for (const int th : {0, 100, 323}) {
    const auto& row = csv.rows[static_cast<std::size_t>(th)];
    EXPECT_EQ(std::stod(row[csv.column("th_deg")]), th);
    std::vector<std::string> base{"eval", "--json", "--preset", "leo", "--theta-deg", std::to_string(th)};
    const std::vector<std::string> orbit = orbit_flags(record.at("orbit"));
    base.insert(base.end(), orbit.begin(), orbit.end());
    for (const std::string model : {"none", "cylindrical", "conical"}) {
      std::vector<std::string> args = base;
      args.insert(args.end(), {"--shadow", model});
      const CliRun ev = qbal(args);
      ASSERT_EQ(ev.exit_code, 0) << ev.err;
      const json result = json::parse(ev.out);
      ASSERT_EQ(result.at("dipole"), "earth");
      const json& charges = model == "none" ? result : result.at("shadow");
      for (const std::string charge : {"q_h", "q_g"}) {
        const std::size_t c = csv.column(charge + "_C_kg_shadow_" + model);
        EXPECT_NEAR(std::stod(row[c]), charges.at(charge).get<double>(), 1e-10 * scale(c))
            << "th " << th << " " << csv.columns[c];
      }
      if (model != "none") {
        EXPECT_NEAR(std::stod(row[csv.column("shadow_fraction_" + model)]), charges.at("shadow_fraction").get<double>(),
                    1e-12)
            << "th " << th << " " << model;
      }
    }
  }
  // docs/shadow.md's worked point (m = +z there; the Earth's polarity flips every charge): at th = 0
  // q_h is 2.480084e-5 C/kg lit and 8.145288e-5 with the cylindrical shadow, and over the year
  // the cylindrical |q_h| peaks at 1.264793e-4 (th = 323.77 deg), the lit one at 2.742281e-5.
  const auto& first = csv.rows[0];
  EXPECT_NEAR(std::stod(first[csv.column("q_h_C_kg_shadow_none")]), -2.480084e-5, 1e-11);
  EXPECT_NEAR(std::stod(first[csv.column("q_h_C_kg_shadow_cylindrical")]), -8.145288e-5, 1e-11);
  EXPECT_NEAR(std::stod(first[csv.column("shadow_fraction_cylindrical")]), 0.338637, 1e-6);
  EXPECT_NEAR(scale(csv.column("q_h_C_kg_shadow_cylindrical")), 1.264793e-4, 1e-3 * 1.264793e-4);
  EXPECT_NEAR(scale(csv.column("q_h_C_kg_shadow_none")), 2.742281e-5, 1e-3 * 2.742281e-5);
}

// The text `qbal eval --hold` prints after `label` on its line, e.g. "0.0006874574 C/kg".
std::string printed_after(const std::string& text, const std::string& label) {
  const auto at = text.find(label);
  EXPECT_NE(at, std::string::npos) << label << " in\n" << text;
  if (at == std::string::npos) return "";
  const auto begin = at + label.size();
  return text.substr(begin, text.find('\n', begin) - begin);
}

std::vector<double> numbers_in(std::string text) {
  std::replace(text.begin(), text.end(), ',', ' ');
  std::istringstream in(text);
  std::vector<double> out;
  for (double x; in >> x;) out.push_back(x);
  return out;
}

// hold_profile's history against `qbal eval --hold h,g` of the same orbit over the problem's
// window: the peak, the charge at perigee, the switches and the fraction at +t*.
TEST_F(FiguresCli, HoldProfileAgreesWithEvalHold) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  const json record = own_record("hold_profile");
  EXPECT_EQ(record.at("held"), "h,g");
  EXPECT_EQ(record.at("shadow"), "none");
  const ProfileCsv profile = read_profile_csv(out() / "hold_profile.csv");
  EXPECT_EQ(profile.csv.columns,
            (std::vector<std::string>{"M_deg", "q_C_kg", "Gamma_h_rad_s_per_C_kg", "Gamma_g_rad_s_per_C_kg"}));
  const double peak = profile.peak_C_kg;
  const std::vector<double>& switches = profile.switches_deg;
  std::vector<std::string> args{"eval", "--srp-accel", "9.2e-5", "--theta-deg", "0:360", "--hold", "h,g"};
  const std::vector<std::string> orbit = orbit_flags(record.at("orbit"));
  args.insert(args.end(), orbit.begin(), orbit.end());
  const CliRun ev = qbal(args);
  ASSERT_EQ(ev.exit_code, 0) << ev.err;
  ASSERT_NE(ev.out.find("dipole: earth"), std::string::npos) << ev.out;
  const std::vector<double> printed_peak = numbers_in(printed_after(ev.out, "least peak |q|"));
  ASSERT_EQ(printed_peak.size(), 1u);
  EXPECT_NEAR(peak, printed_peak[0], 1e-7 * peak);
  const std::string switch_line = printed_after(ev.out, "switches at M");
  const std::vector<double> printed_switches = numbers_in(switch_line.substr(0, switch_line.find("deg")));
  ASSERT_EQ(switches.size(), printed_switches.size()) << switch_line;
  for (std::size_t k = 0; k < switches.size(); ++k) EXPECT_NEAR(switches[k], printed_switches[k], 5.1e-5) << k;
  const std::vector<double> at_perigee = numbers_in(printed_after(switch_line, "(q = "));
  ASSERT_FALSE(at_perigee.empty()) << switch_line;
  EXPECT_NEAR(std::stod(profile.csv.rows[0][1]), at_perigee[0], 1e-7 * peak);
  const std::vector<double> fraction = numbers_in(printed_after(ev.out, "fraction of orbit at +t"));
  ASSERT_EQ(fraction.size(), 1u);
  EXPECT_NEAR(record.at("fraction_positive").get<double>(), fraction[0], 5.1e-7);
  const std::vector<double> th = numbers_in(printed_after(ev.out, "with a switched charge (sun longitude"));
  ASSERT_FALSE(th.empty());
  EXPECT_NEAR(record.at("sun_longitude_deg").get<double>(), th[0], 5e-4 * th[0]);
  // docs/charge_profiles.md: the optimum of problems/leo_hold_node_perigee.toml needs 6.874574e-4 C/kg.
  EXPECT_NEAR(peak, 6.874574e-4, 5e-11);
  EXPECT_EQ(record.at("peak_C_kg").get<double>(), peak);
}

TEST(FiguresCliFailures, BadOutOrFailingGnuplotLeaveNoFile) {
  const ScratchDir dir;
  write(dir / "a_file", "keep");
  const CliRun onto_file = qbal({"figures", "--out", (dir / "a_file").string()});
  EXPECT_EQ(onto_file.exit_code, 2) << onto_file.err;
  EXPECT_NE(onto_file.err.find("--out"), std::string::npos) << onto_file.err;
  EXPECT_EQ(slurp(dir / "a_file"), "keep");

  make_failing_gnuplot(dir / "bin");
  const CliRun failing = qbal({"figures", "--out", (dir / "figs").string()}, path_first(dir / "bin"));
  EXPECT_EQ(failing.exit_code, 3) << failing.err;
  EXPECT_TRUE(files_in(dir / "figs").empty());
  EXPECT_EQ(files_in(dir.path()).size(), 3u);  // a_file, bin, bin/gnuplot
}

}  // namespace

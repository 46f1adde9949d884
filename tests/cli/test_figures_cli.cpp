// `qbal figures`: the paper's Figures 1-16 as CSV, PNG and SVG, their data checked against
// `qbal eval --json` (the paper law set and polarity, and the secular overlay), pictures checked as
// real PNG and SVG files, and a bad --out or a failing gnuplot leaving no file behind.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli/workflow_cli.hpp"

namespace {

using nlohmann::json;
using namespace workflow_cli;

// All figures are drawn once for the whole suite: one gnuplot run makes the 32 pictures.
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

  static ScratchDir* dir_;
  static CliRun* run_;
};
ScratchDir* FiguresCli::dir_ = nullptr;
CliRun* FiguresCli::run_ = nullptr;

TEST_F(FiguresCli, WritesSixteenFiguresWithTheirDataAndARecord) {
  ASSERT_EQ(run_->exit_code, 0) << run_->err;
  EXPECT_EQ(files_in(out()).size(), 16u * 3u + 1u);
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

// What every output says it was computed with: the shadow model and the objective beside the law
// set and polarity (map, region, limits, batch), help that says which objectives are verified and
// how a map cell is computed, a skipped verification that says so, and angles typed in degrees
// that print as typed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli/workflow_cli.hpp"

namespace {

using nlohmann::json;
using namespace workflow_cli;

const std::string problems = std::string(QBAL_SOURCE_DIR) + "/problems/";

// One date, 30 deg (which is 29.999999999999996 deg once through radians and back), a cylindrical
// shadow and a constant charge holding h: the charge-profile path, cheap at a single date.
const char* const shadow_problem_toml = R"(name = "output record test: LEO, cylindrical shadow"
model = "secular"
dipole = "paper"

[environment]
srp_accel_m_s2 = 9.2e-5
sun_longitude_deg = 30
shadow = "cylindrical"

[orbit]
a_km = 7100
e = [0.02, 0.1]
i_deg = 45
h_deg = 40
g_deg = [0, 90]

[objective]
hold = ["h"]
charge = "constant"

[constraints]
q_max_C_kg = 0.03
)";

constexpr const char* shadow_named = "shadow: cylindrical";
constexpr const char* objective_named = "objective: constant:h";

class OutputRecordCli : public ::testing::Test {
 protected:
  void SetUp() override { write(problem(), shadow_problem_toml); }
  fs::path problem() const { return dir_ / "problem.toml"; }
  ScratchDir dir_;
};

void expect_names_model(const std::string& text, const std::string& what) {
  EXPECT_NE(text.find("dipole: paper (m = +z)"), std::string::npos) << what << ":\n" << text;
  EXPECT_NE(text.find(shadow_named), std::string::npos) << what << ":\n" << text;
  EXPECT_NE(text.find(objective_named), std::string::npos) << what << ":\n" << text;
}

// Fields of a line are separated by " · " in every text and picture, as eval and optimize print
// them; " | " is left to lists of alternatives ("slack | binding"), which these outputs do not hold.
void expect_dot_separators(const std::string& text, const std::string& what) {
  EXPECT_EQ(text.find(" | "), std::string::npos) << what << ":\n" << text;
  EXPECT_NE(text.find(" · "), std::string::npos) << what << ":\n" << text;
}

// Runs a verb that writes STEM.csv and, where gnuplot is installed, STEM.svg into `out`, and checks
// that its text, its CSV and its picture all name the model and the objective.
void expect_outputs_name_model(std::vector<std::string> args, const fs::path& out, const std::string& stem) {
  const bool pictures = on_path("gnuplot");
  args.insert(args.end(), {"--out", out.string()});
  if (!pictures) args.push_back("--no-picture");
  const CliRun run = qbal(args);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  expect_names_model(run.out, args.front() + " text");
  expect_names_model(slurp(out / (stem + ".csv")), stem + ".csv");
  if (pictures) {
    const std::string svg = slurp(out / (stem + ".svg"));
    expect_names_model(svg, stem + ".svg");
    expect_dot_separators(svg, stem + ".svg");
  }
}

TEST_F(OutputRecordCli, MapSummaryCsvAndPictureNameShadowAndObjective) {
  expect_outputs_name_model({"map", problem().string(), "--x", "e", "--y", "g_deg", "--nx", "3", "--ny", "3"},
                            dir_ / "map", "map_e_g_deg");
}

TEST_F(OutputRecordCli, RegionTextNamesShadowAndObjective) {
  const CliRun run = qbal({"region", problem().string(), "--vary", "e", "--scan", "5"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  expect_names_model(run.out, "region text");
  expect_dot_separators(run.out, "region text");
}

TEST_F(OutputRecordCli, LimitsCsvTextAndPicturesNameShadowAndObjective) {
  expect_outputs_name_model(
      {"limits", problem().string(), "--q-max", "1e-5:0.1", "--steps", "3", "--log", "--samples", "20"},
      dir_ / "q_max", "limits_q_max");
  expect_outputs_name_model({"limits", problem().string(), "--sweep", "e", "--range", "0.02:0.1", "--steps", "2"},
                            dir_ / "sweep", "limits_sweep_e");
}

// results.csv of a batch of one row: its three '#' lines exactly (the version as results.json
// records it), then the header on line 4 and the row on line 5.
void expect_batch_csv_preamble(const fs::path& out, const std::string& mode, const fs::path& cases,
                               const std::string& defaults) {
  const std::string version = json::parse(slurp(out / "results.json")).at("qbal_version");
  std::istringstream in(slurp(out / "results.csv"));
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines[0], "# qbal " + version + " batch (" + mode + " mode) of " + cases.string() +
                          "; results.json records everything");
  EXPECT_EQ(lines[1], "# defaults for rows without the column: " + defaults);
  EXPECT_EQ(lines[2], "# charges C/kg, lengths km, angles deg, rates rad/s; an empty field is undefined");
  EXPECT_TRUE(lines[3].starts_with("line,a_km,e,i_deg,h_deg,g_deg,model,dipole,shadow,srp_accel_m_s2,")) << lines[3];
  EXPECT_TRUE(lines[3].ends_with(",error")) << lines[3];
  EXPECT_TRUE(lines[4].starts_with("2,7100,")) << lines[4];
}

TEST_F(OutputRecordCli, BatchReportJsonAndCsvNameShadowAndObjective) {
  write(dir_ / "cases.csv", "a_km,e,i_deg,h_deg,g_deg\n7100,0.05,45,40,63\n");
  const fs::path out = dir_ / "out";
  const CliRun run = qbal({"batch", (dir_ / "cases.csv").string(), "--out", out.string(), "--theta-deg", "30"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  // Evaluate mode judges a row by the larger of the constant q_h and q_g; rows are always lit.
  for (const auto& [what, text] : {std::pair{"batch stdout", run.out}, std::pair{"report.html", slurp(out / "report.html")},
                                   std::pair{"results.csv", slurp(out / "results.csv")}}) {
    EXPECT_NE(text.find("shadow: none"), std::string::npos) << what << ":\n" << text;
    EXPECT_NE(text.find("larger_single_element_charge"), std::string::npos) << what << ":\n" << text;
  }
  const json j = json::parse(slurp(out / "results.json"));
  EXPECT_EQ(j.at("defaults").at("shadow"), "none");
  EXPECT_EQ(j.at("defaults").at("objective"), "larger_single_element_charge");
  EXPECT_EQ(j.at("rows").at(0).at("shadow"), "none");
  // The CSV's '#' lines come first; its header and rows follow unchanged.
  expect_batch_csv_preamble(out, "evaluate", dir_ / "cases.csv",
                            "model: secular; dipole: earth (m = -z); shadow: none; objective: "
                            "larger_single_element_charge; sun longitude 30 deg; q_max = 0.03 C/kg; R_c = 9.2e-05 m/s^2");
}

TEST_F(OutputRecordCli, BatchOptimizeNamesTheObjectiveAndEachRowsShadow) {
  write(dir_ / "cases.csv", "a_km,e,i_deg,h_deg,g_deg\n7100,0.02:0.1,45,40,63\n");
  const fs::path out = dir_ / "out";
  const CliRun run = qbal({"batch", (dir_ / "cases.csv").string(), "--optimize", "--objective", "constant:h", "--out",
                           out.string(), "--workers", "1"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("shadow: none; objective: constant:h"), std::string::npos) << run.out;
  EXPECT_NE(slurp(out / "report.html").find("constant:h"), std::string::npos);
  const json j = json::parse(slurp(out / "results.json"));
  EXPECT_EQ(j.at("defaults").at("objective"), "constant:h");
  EXPECT_EQ(j.at("rows").at(0).at("shadow"), "none");
  EXPECT_EQ(j.at("rows").at(0).at("objective"), "constant:h");
  expect_batch_csv_preamble(out, "optimize", dir_ / "cases.csv",
                            "model: secular; dipole: earth (m = -z); shadow: none; objective: constant:h; sun "
                            "longitude 0 deg; q_max = 0.03 C/kg; R_c = 9.2e-05 m/s^2");
}

TEST(OutputHelpCli, OptimizeAndMapHelpSayWhatEachObjectiveGets) {
  const CliRun optimize = qbal({"optimize", "--help"});
  ASSERT_EQ(optimize.exit_code, 0) << optimize.err;
  EXPECT_NE(one_line(optimize.out).find("re-evaluation is skipped"), std::string::npos) << optimize.out;
  EXPECT_NE(one_line(optimize.out).find("status (ran | skipped)"), std::string::npos) << optimize.out;
  const CliRun map = qbal({"map", "--help"});
  ASSERT_EQ(map.exit_code, 0) << map.err;
  EXPECT_EQ(one_line(map.out).find("sun window in closed form"), std::string::npos) << map.out;
  EXPECT_NE(one_line(map.out).find("solves a charge profile in every cell"), std::string::npos) << map.out;
  EXPECT_NE(one_line(map.out).find("closed-form balancing laws"), std::string::npos) << map.out;
}

TEST_F(OutputRecordCli, SkippedVerificationSaysSoAndNamesNoModel) {
  const CliRun profile = qbal({"optimize", problem().string(), "--json"});
  ASSERT_EQ(profile.exit_code, 0) << profile.err;
  const json skipped = json::parse(profile.out).at("verification");
  EXPECT_EQ(skipped.at("status"), "skipped") << skipped;
  EXPECT_TRUE(skipped.at("model").is_null()) << skipped;
  EXPECT_TRUE(skipped.at("skipped").is_string()) << skipped;
  EXPECT_TRUE(skipped.at("objective_C_kg").is_null()) << skipped;

  const CliRun balance = qbal({"optimize", problems + "leo_least_peak.toml", "--json"});
  ASSERT_EQ(balance.exit_code, 0) << balance.err;
  const json ran = json::parse(balance.out).at("verification");
  EXPECT_EQ(ran.at("status"), "ran") << ran;
  EXPECT_EQ(ran.at("model"), "quadrature") << ran;
  EXPECT_TRUE(ran.at("skipped").is_null()) << ran;
}

// 30 deg goes to radians and back as 29.999999999999996; -0 as -0. Both print as typed (0 for -0).
TEST(OutputDegreesCli, AnglesTypedInDegreesPrintAsTyped) {
  const std::vector<std::string> orbit{"eval", "--a-km", "7100", "--e", "0.05", "--i-deg", "30", "--h-deg", "-0",
                                       "--g-deg", "30", "--theta-deg", "30", "--srp-accel", "9.2e-5"};
  const CliRun text = qbal(orbit);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("i = 30 deg, h = 0 deg, g = 30 deg"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("sun longitude window: [30, 30] deg"), std::string::npos) << text.out;
  std::vector<std::string> as_json = orbit;
  as_json.push_back("--json");
  const CliRun j = qbal(as_json);
  ASSERT_EQ(j.exit_code, 0) << j.err;
  EXPECT_EQ(j.out.find("29.99999"), std::string::npos) << j.out;
  const json parsed = json::parse(j.out);
  EXPECT_EQ(parsed.at("sun_longitude_deg").at(0).get<double>(), 30.0);
  EXPECT_EQ(parsed.at("orbit").at("i_deg").get<double>(), 30.0);
  const double h = parsed.at("orbit").at("h_deg").get<double>();
  EXPECT_EQ(h, 0.0);
  EXPECT_FALSE(std::signbit(h)) << "h_deg printed as -0";
}

TEST_F(OutputRecordCli, OptimizeAndMapRecordsPrintTheTypedSunLongitude) {
  const CliRun table = qbal({"optimize", problem().string()});
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("sun longitude 30 deg · "), std::string::npos) << table.out;
  const CliRun j = qbal({"optimize", problem().string(), "--json"});
  ASSERT_EQ(j.exit_code, 0) << j.err;
  EXPECT_EQ(j.out.find("29.99999"), std::string::npos) << j.out;
  const CliRun map = qbal({"map", problem().string(), "--x", "e", "--y", "g_deg", "--nx", "2", "--ny", "2", "--out",
                           (dir_ / "out").string(), "--no-picture"});
  ASSERT_EQ(map.exit_code, 0) << map.err;
  EXPECT_NE(map.out.find("sun longitude 30 deg"), std::string::npos) << map.out;
  for (const char* file : {"map_e_g_deg.csv", "map_e_g_deg.json"})
    EXPECT_EQ(slurp(dir_ / "out" / file).find("29.99999"), std::string::npos) << file;
}

// Without --out, each verb writes into "<input stem>-<verb>" in the working directory, and nothing
// beside it: one rule for map, limits and batch (batch had it alone; the others wrote into ".").
TEST(OutputDirCli, WithoutOutEachVerbWritesIntoADirectoryNamedAfterItsInputAndItself) {
  ScratchDir cwd;
  const std::string in_cwd = "cd '" + cwd.path().string() + "'";
  const std::string leo = problems + "leo_paper.toml", cases = problems + "cases_example.csv";
  const std::vector<std::vector<std::string>> runs = {
      {"map", leo, "--x", "e", "--y", "g_deg", "--nx", "3", "--ny", "3", "--no-picture"},
      {"limits", leo, "--sweep", "e", "--range", "0.01:0.1", "--steps", "2", "--no-picture"},
      {"batch", cases}};
  for (const auto& args : runs) {
    const CliRun run = qbal_after(in_cwd, args);
    EXPECT_TRUE(run.exit_code == 0) << args.front() << ": " << run.err;
  }
  EXPECT_TRUE(fs::is_regular_file(cwd / "leo_paper-map" / "map_e_g_deg.csv"));
  EXPECT_TRUE(fs::is_regular_file(cwd / "leo_paper-limits" / "limits_sweep_e.csv"));
  EXPECT_TRUE(fs::is_regular_file(cwd / "cases_example-batch" / "results.csv"));
  std::vector<std::string> entries;
  for (const auto& entry : fs::directory_iterator(cwd.path())) entries.push_back(entry.path().filename().string());
  std::sort(entries.begin(), entries.end());
  EXPECT_EQ(entries, (std::vector<std::string>{"cases_example-batch", "leo_paper-limits", "leo_paper-map"}));
  const CliRun help = qbal({"figures", "--help"});
  EXPECT_NE(one_line(help.out).find("(default: figures in the working directory)"), std::string::npos) << help.out;
}

}  // namespace

// `qbal map` and `qbal region` as a user runs them: cells checked against `qbal eval --json` at the
// same orbits, results independent of the thread count, pictures that are real PNG and SVG files,
// regions consistent with the map, and bad input or a failing gnuplot leaving no file behind.
#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/signal_cli.hpp"
#include "cli/workflow_cli.hpp"

namespace {

using nlohmann::json;
using namespace workflow_cli;

// The paper's LEO case with a partial sun window, e from 0 (where q_g is undefined) and a tight limit.
const char* const problem_toml = R"(name = "map test: LEO, partial window"
model = "paper"
dipole = "paper"

[environment]
srp_accel_m_s2 = 9.2e-5
sun_longitude_deg = [10, 100]

[orbit]
a_km = 7100
e = [0, 0.1]
i_deg = 45
h_deg = [0, 360]
g_deg = [0, 360]

[objective]
minimize = "larger_single_element_charge"

[constraints]
q_max_C_kg = 0.005
)";

class MapCli : public ::testing::Test {
 protected:
  void SetUp() override { write(problem(), problem_toml); }
  fs::path problem() const { return dir_ / "problem.toml"; }
  ScratchDir dir_;
};

void expect_charge(const std::string& cell, const json& value, const std::string& what) {
  if (value.is_null()) {
    EXPECT_EQ(cell, "") << what;
  } else {
    ASSERT_FALSE(cell.empty()) << what;
    const double expected = value.get<double>();
    EXPECT_NEAR(std::stod(cell), expected, 1e-9 * std::abs(expected)) << what;
  }
}

TEST_F(MapCli, CellsAgreeWithEvalAtSampledPoints) {
  const CliRun run = qbal({"map", problem().string(), "--x", "e", "--y", "g_deg", "--nx", "21", "--ny", "13", "--out",
                           (dir_ / "out").string(), "--no-picture"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const Csv csv = read_csv(dir_ / "out" / "map_e_g_deg.csv");
  ASSERT_EQ(csv.columns, (std::vector<std::string>{"e", "g_deg", "peak_q_h_C_kg", "peak_q_g_C_kg",
                                                   "larger_single_element_charge_C_kg", "objective_peak_C_kg",
                                                   "feasible", "status"}));
  ASSERT_EQ(csv.rows.size(), 21u * 13u);
  std::size_t feasible = 0;
  for (const auto& row : csv.rows) {
    EXPECT_TRUE(row[6] == "true" || row[6] == "false") << row[6];  // spelt as batch and limits spell it
    EXPECT_EQ(row[5], row[4]);  // the problem minimizes the larger single-element charge
    feasible += row[6] == "true";
  }
  EXPECT_GT(feasible, 0u);
  EXPECT_LT(feasible, csv.rows.size());
  // e = 0 (undefined q_g), the grid's corners, and a few cells in between.
  for (const std::size_t k : {0ul, 20ul, 27ul, 100ul, 139ul, 200ul, 272ul}) {
    const auto& row = csv.rows[k];
    const CliRun ev = qbal({"eval", "--json", "--model", "paper", "--dipole", "paper", "--a-km", "7100", "--e", row[0],
                            "--i-deg", "45", "--h-deg", "180", "--g-deg", row[1], "--srp-accel", "9.2e-5",
                            "--theta-deg", "10:100", "--q-max", "0.005"});
    ASSERT_EQ(ev.exit_code, 0) << ev.err;
    const json j = json::parse(ev.out);
    const std::string where = "row " + std::to_string(k) + ": e = " + row[0] + ", g = " + row[1];
    expect_charge(row[2], j.at("peak").at("q_h"), where);
    expect_charge(row[3], j.at("peak").at("q_g"), where);
    expect_charge(row[4], j.at("peak").at("q"), where);
    EXPECT_EQ(row[6] == "true", j.at("feasible").get<bool>()) << where;
    EXPECT_EQ(row[7], row[0] == "0" ? "circular_orbit" : "ok") << where;
  }
  const json record = json::parse(slurp(dir_ / "out" / "map_e_g_deg.json"));
  EXPECT_EQ(record.at("model"), "paper");
  EXPECT_EQ(record.at("dipole"), "paper");
  EXPECT_EQ(record.at("dipole_moment"), "+z");
  EXPECT_EQ(record.at("environment").at("srp_accel_m_s2").get<double>(), 9.2e-5);
  EXPECT_FALSE(record.at("qbal_version").get<std::string>().empty());
  EXPECT_EQ(record.at("held").at("h_deg").at("value").get<double>(), 180.0);
  EXPECT_EQ(record.at("cells").at("feasible").get<std::size_t>(), feasible);
  // The CSV carries the record's essentials too.
  const std::string text = slurp(dir_ / "out" / "map_e_g_deg.csv");
  EXPECT_NE(text.find("# qbal "), std::string::npos);
  EXPECT_NE(text.find("model: paper; dipole: paper (m = +z)"), std::string::npos);
}

TEST_F(MapCli, IdenticalOutputWhateverTheThreadCount) {
  std::string first;
  for (const char* threads : {"1", "2", "5"}) {
    const fs::path out = dir_ / (std::string("out") + threads);
    const CliRun run = qbal({"map", problem().string(), "--x", "h_deg", "--y", "e", "--nx", "37", "--ny", "29",
                             "--threads", threads, "--out", out.string(), "--no-picture"});
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const std::string csv = slurp(out / "map_h_deg_e.csv");
    ASSERT_FALSE(csv.empty());
    if (first.empty()) first = csv;
    else EXPECT_EQ(csv, first) << threads << " threads";
  }
}

TEST_F(MapCli, DrawsAPngAndAnSvgHeatmap) {
  const CliRun run = qbal({"map", problem().string(), "--x", "e", "--y", "g_deg", "--nx", "60", "--ny", "50", "--out",
                           (dir_ / "out").string()});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto [width, height] = png_size(dir_ / "out" / "map_e_g_deg.png");
  EXPECT_EQ(width, 1100u);
  EXPECT_EQ(height, 850u);
  expect_svg(dir_ / "out" / "map_e_g_deg.svg", 1100, 850);
  const json record = json::parse(slurp(dir_ / "out" / "map_e_g_deg.json"));
  EXPECT_TRUE(record.at("picture").at("q_max_contour").get<bool>());
  EXPECT_EQ(files_in(dir_ / "out").size(), 4u);  // csv, json, png, svg and nothing left over
  // The contour's key names the side of the lower charges, not "the low side" (of an axis?).
  const std::string legend = record.at("picture").at("q_max_contour_legend").get<std::string>();
  EXPECT_NE(legend.find("the peak is below q_max on its darker side"), std::string::npos) << legend;
  EXPECT_NE(slurp(dir_ / "out" / "map_e_g_deg.svg").find(legend), std::string::npos) << legend;
}

// A free element held at its midpoint is said to be, and how to minimize over it instead; a map
// with no free element off its axes says nothing of the kind.
TEST_F(MapCli, AFreeElementHeldAtItsMidpointIsSaidWithTheWayToOptimizeIt) {
  const CliRun run = qbal({"map", std::string(QBAL_SOURCE_DIR) + "/problems/leo_paper.toml", "--x", "e", "--y", "g_deg",
                           "--nx", "5", "--ny", "5", "--no-picture", "--out", (dir_ / "held").string()});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("h = 180 deg (midpoint)"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("the free h_deg is held at the midpoint of its range; --optimize-rest minimizes over it in "
                         "every cell"),
            std::string::npos)
      << run.out;
  const CliRun fixed = qbal({"map", std::string(QBAL_SOURCE_DIR) + "/problems/leo_year_shadow.toml", "--x", "e", "--y",
                             "g_deg", "--nx", "4", "--ny", "4", "--no-picture", "--out", (dir_ / "fixed").string()});
  ASSERT_EQ(fixed.exit_code, 0) << fixed.err;
  EXPECT_EQ(fixed.out.find("--optimize-rest"), std::string::npos) << fixed.out;
}

// --json prints the record the run wrote, for a script to read without finding the file.
TEST_F(MapCli, JsonPrintsTheRecordItWrote) {
  const fs::path out = dir_ / "json";
  const CliRun run = qbal({"map", std::string(QBAL_SOURCE_DIR) + "/problems/leo_paper.toml", "--x", "e", "--y", "g_deg",
                           "--nx", "4", "--ny", "3", "--no-picture", "--json", "--out", out.string()});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json printed = json::parse(run.out);
  EXPECT_EQ(printed, json::parse(slurp(out / "map_e_g_deg.json")));
  EXPECT_EQ(printed.at("cells").at("total").get<int>(), 12);
}

// Cells whose perigee is under the problem's minimum altitude are drawn in an opaque grey, so that
// they look like their key swatch; translucent, they took the heatmap's colour under them.
TEST_F(MapCli, OverlaysAreOpaqueSoThatTheyLookLikeTheirKey) {
  const fs::path out = dir_ / "altitude";
  const CliRun run = qbal({"map", std::string(QBAL_SOURCE_DIR) + "/problems/leo_year_shadow.toml", "--x", "e", "--y",
                           "g_deg", "--nx", "12", "--ny", "8", "--out", out.string()});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json overlays = json::parse(slurp(out / "map_e_g_deg.json")).at("picture").at("overlays");
  bool altitude_limit_drawn = false;
  for (const json& overlay : overlays) {
    EXPECT_EQ(overlay.at("rgba").at(3).get<int>(), 255) << overlay.dump();
    altitude_limit_drawn |= overlay.at("legend").get<std::string>().find("minimum altitude") != std::string::npos;
  }
  EXPECT_TRUE(altitude_limit_drawn) << "e up to 0.1 at a = 7100 km puts the perigee under 300 km: " << overlays.dump();
}

// A map whose charges span less than a decade: gnuplot labels a log colour bar at powers of ten
// only, so the bar had no label at all. Its ticks are now chosen by qbal, recorded, and drawn.
TEST_F(MapCli, TheColourBarIsLabelledWhenTheChargesSpanLessThanADecade) {
  const fs::path out = dir_ / "narrow";
  const CliRun run = qbal({"map", std::string(QBAL_SOURCE_DIR) + "/problems/leo_least_peak.toml", "--x", "h_deg",
                           "--y", "g_deg", "--nx", "40", "--ny", "40", "--out", out.string()});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json picture = json::parse(slurp(out / "map_h_deg_g_deg.json")).at("picture");
  const auto range = picture.at("colour_range_C_kg").get<std::vector<double>>();
  ASSERT_LT(range.at(1), 10 * range.at(0)) << "this case is meant to span less than a decade";
  const auto ticks = picture.at("colour_ticks_C_kg").get<std::vector<double>>();
  EXPECT_GE(ticks.size(), 3u);
  const std::string svg = slurp(out / "map_h_deg_g_deg.svg");
  for (const double tick : ticks) {
    EXPECT_GE(tick, range.at(0));
    EXPECT_LE(tick, range.at(1));
    EXPECT_NE(svg.find(fmt::format("<text>{:.3g}</text>", tick)), std::string::npos) << tick << " is not drawn";
  }
  // Many decades: powers of ten only, at most ten of them.
  const CliRun wide = qbal({"map", problem().string(), "--x", "e", "--y", "g_deg", "--nx", "40", "--ny", "40", "--out",
                            (dir_ / "wide").string()});
  ASSERT_EQ(wide.exit_code, 0) << wide.err;
  const auto wide_ticks =
      json::parse(slurp(dir_ / "wide" / "map_e_g_deg.json")).at("picture").at("colour_ticks_C_kg").get<std::vector<double>>();
  EXPECT_GE(wide_ticks.size(), 3u);
  EXPECT_LE(wide_ticks.size(), 10u);
  for (const double tick : wide_ticks) EXPECT_DOUBLE_EQ(std::pow(10.0, std::round(std::log10(tick))), tick);
}

// Without pictures a map needs no TMPDIR (its scratch directory is for gnuplot's files alone).
// Old code: exit 3, "filesystem error: temp_directory_path".
TEST_F(MapCli, WithoutPicturesNoTmpdirIsNeeded) {
  const CliRun run = qbal({"map", problem().string(), "--x", "e", "--y", "g_deg", "--nx", "5", "--ny", "5", "--out",
                           (dir_ / "out").string(), "--no-picture"},
                          {{"TMPDIR", (dir_ / "no such directory").string()}});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(files_in(dir_ / "out").size(), 2u);  // the CSV and the JSON
  // With pictures it does, and a missing one is bad input naming TMPDIR, not an internal failure.
  const std::string missing = (dir_ / "no such directory").string();
  const CliRun pictures = qbal({"map", problem().string(), "--x", "e", "--y", "g_deg", "--nx", "5", "--ny", "5", "--out",
                                (dir_ / "pictures").string()},
                               {{"TMPDIR", missing}});
  EXPECT_EQ(pictures.exit_code, 2) << pictures.err;
  EXPECT_NE(pictures.err.find("TMPDIR = " + missing + " is not allowed: a writable directory"), std::string::npos)
      << pictures.err;
  EXPECT_TRUE(files_in(dir_ / "pictures").empty());
}

TEST_F(MapCli, FailingGnuplotLeavesNoFile) {
  make_failing_gnuplot(dir_ / "bin");
  const fs::path out = dir_ / "out";
  const CliRun run = qbal({"map", problem().string(), "--x", "e", "--y", "g_deg", "--nx", "20", "--ny", "20", "--out",
                           out.string()},
                          path_first(dir_ / "bin"));
  EXPECT_EQ(run.exit_code, 3) << run.err;
  EXPECT_NE(run.err.find("simulated gnuplot failure"), std::string::npos) << run.err;
  EXPECT_TRUE(files_in(out).empty());
}

// Interrupted (SIGINT, as Ctrl-C sends it) mid-run: the scratch directory for the pictures is gone
// from TMPDIR, and the output directory holds what it held before, untouched. The signal is sent
// once the scratch directory exists, while a one-thread quadrature map still has seconds to go.
TEST_F(MapCli, AnInterruptedRunLeavesNothingBehind) {
  std::string slow = problem_toml;
  const std::string paper = "model = \"paper\"";
  ASSERT_NE(slow.find(paper), std::string::npos);
  write(dir_ / "slow.toml", slow.replace(slow.find(paper), paper.size(), "model = \"quadrature\""));
  const fs::path tmp = dir_ / "tmp", out = dir_ / "out";
  fs::create_directories(tmp);
  fs::create_directories(out);
  write(out / "earlier.csv", "an earlier result\n");

  const pid_t pid = signal_cli::spawn_qbal({"map", (dir_ / "slow.toml").string(), "--x", "e", "--y", "g_deg", "--nx",
                                           "400", "--ny", "400", "--threads", "1", "--out", out.string()},
                                          tmp, "/dev/null");
  ASSERT_GT(pid, 0);

  bool staged = false;
  for (int k = 0; k < 3000 && !staged; ++k) {
    staged = !files_in(tmp).empty();
    if (!staged) ::usleep(10000);
  }
  ::kill(pid, SIGINT);
  const signal_cli::Ending ending = signal_cli::wait_for(pid);
  ASSERT_TRUE(ending.hung.empty()) << "still running after its time limit, so killed:\n" << ending.hung;
  const int status = ending.status;
  ASSERT_TRUE(staged) << "no scratch directory appeared in TMPDIR within 30 s";
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT)
      << "qbal was not ended by the interrupt (it finished first, or handled it otherwise): status " << status;
  EXPECT_TRUE(files_in(tmp).empty()) << files_in(tmp).front();
  ASSERT_EQ(files_in(out).size(), 1u) << files_in(out).back();
  EXPECT_EQ(slurp(out / "earlier.csv"), "an earlier result\n");
}

TEST_F(MapCli, BadInputIsRefusedWithExitTwoAndNoFile) {
  write(dir_ / "a_file", "not a directory");
  const std::string p = problem().string();
  const std::string out = (dir_ / "out").string();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{"map", p, "--x", "ecc", "--y", "g_deg", "--out", out}, "--x"},
      {{"map", p, "--x", "e", "--y", "e", "--out", out}, "--y"},
      {{"map", p, "--x", "a_km", "--y", "e", "--out", out}, "--x-range"},
      {{"map", p, "--x", "e", "--y", "g_deg", "--nx", "1", "--out", out}, "--nx"},
      {{"map", p, "--x", "e", "--y", "g_deg", "--x-range", "0:1.5", "--out", out}, "--x-range"},
      {{"map", p, "--x", "e", "--y", "g_deg", "--y-range", "ten:20", "--out", out}, "--y-range"},
      {{"map", p, "--x", "e", "--y", "g_deg", "--out", (dir_ / "a_file").string()}, "--out"},
      {{"map", p, "--x", "e", "--y", "g_deg", "--out", (dir_ / "a_file" / "sub").string()}, "--out"},
      {{"map", (dir_ / "missing.toml").string(), "--x", "e", "--y", "g_deg", "--out", out}, "missing.toml"},
  };
  for (const auto& [args, named] : cases) {
    const CliRun run = qbal(args);
    std::string shown;
    for (const auto& a : args) shown += a + " ";
    EXPECT_EQ(run.exit_code, 2) << shown << "\n" << run.err;
    EXPECT_NE(run.err.find(named), std::string::npos) << shown << "\n" << run.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  EXPECT_EQ(slurp(dir_ / "a_file"), "not a directory");
  EXPECT_EQ(files_in(dir_.path()).size(), 2u);  // problem.toml and a_file
}

TEST_F(MapCli, AFixedElementBecomesAnAxisWithAnExplicitRange) {
  const CliRun run = qbal({"map", problem().string(), "--x", "a_km", "--x-range", "7000:7400", "--y", "e", "--nx", "5",
                           "--ny", "4", "--out", (dir_ / "out").string(), "--no-picture"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const Csv csv = read_csv(dir_ / "out" / "map_a_km_e.csv");
  ASSERT_EQ(csv.rows.size(), 20u);
  EXPECT_EQ(csv.rows[0][0], "7000");
  EXPECT_EQ(csv.rows[4][0], "7400");
  EXPECT_EQ(csv.rows[19][1], "0.1");
}

TEST_F(MapCli, OptimizeRestMinimizesOverTheOtherFreeElement) {
  const std::vector<std::string> grid{"--x", "e", "--y", "g_deg", "--nx", "9", "--ny", "7", "--no-picture"};
  std::vector<std::string> held{"map", problem().string()}, optimized{"map", problem().string(), "--optimize-rest"};
  held.insert(held.end(), grid.begin(), grid.end());
  optimized.insert(optimized.end(), grid.begin(), grid.end());
  held.insert(held.end(), {"--out", (dir_ / "held").string()});
  optimized.insert(optimized.end(), {"--out", (dir_ / "optimized").string()});
  const CliRun h = qbal(held), o = qbal(optimized);
  ASSERT_EQ(h.exit_code, 0) << h.err;
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const Csv at_midpoint = read_csv(dir_ / "held" / "map_e_g_deg.csv");
  const Csv best = read_csv(dir_ / "optimized" / "map_e_g_deg.csv");
  ASSERT_EQ(best.columns.back(), "h_deg_opt");
  ASSERT_EQ(best.rows.size(), at_midpoint.rows.size());
  std::size_t improved = 0;
  for (std::size_t k = 0; k < best.rows.size(); ++k) {
    const auto& row = best.rows[k];
    if (row[4].empty()) continue;  // e = 0: undefined whatever h is
    EXPECT_LE(std::stod(row[4]), std::stod(at_midpoint.rows[k][4]) * (1.0 + 1e-9)) << "cell " << k;
    improved += std::stod(row[4]) < 0.99 * std::stod(at_midpoint.rows[k][4]);
    if (k % 10 != 3) continue;
    // The cell is the exact evaluation at its coordinates and the optimal h.
    const CliRun ev = qbal({"eval", "--json", "--model", "paper", "--dipole", "paper", "--a-km", "7100", "--e", row[0],
                            "--i-deg", "45", "--h-deg", row[8], "--g-deg", row[1], "--srp-accel", "9.2e-5",
                            "--theta-deg", "10:100", "--q-max", "0.005"});
    ASSERT_EQ(ev.exit_code, 0) << ev.err;
    EXPECT_NEAR(std::stod(row[4]), json::parse(ev.out).at("peak").at("q").get<double>(), 1e-9 * std::stod(row[4]));
  }
  EXPECT_GT(improved, 0u);
  // With h fixed too, nothing is left to optimize once e and g are the axes.
  std::string fixed_node = problem_toml;
  fixed_node.replace(fixed_node.find("h_deg = [0, 360]"), 16, "h_deg = 40");
  write(dir_ / "fixed_node.toml", fixed_node);
  const CliRun nothing = qbal({"map", (dir_ / "fixed_node.toml").string(), "--x", "e", "--y", "g_deg",
                               "--optimize-rest", "--out", (dir_ / "nothing").string()});
  EXPECT_EQ(nothing.exit_code, 2) << nothing.err;
  EXPECT_NE(nothing.err.find("--optimize-rest"), std::string::npos) << nothing.err;
  EXPECT_FALSE(fs::exists(dir_ / "nothing"));
}

TEST_F(MapCli, RegionBoundariesSolvePeakEqualsQMaxAndMatchTheMap) {
  const CliRun run = qbal({"region", problem().string(), "--vary", "e", "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json region = json::parse(run.out);
  EXPECT_EQ(region.at("model"), "paper");
  EXPECT_EQ(region.at("dipole_moment"), "+z");
  const json& intervals = region.at("intervals");
  ASSERT_FALSE(intervals.empty());
  std::size_t charge_limited = 0;
  for (const json& interval : intervals)
    for (const char* side : {"lo", "hi"}) {
      const json& b = interval.at(side);
      if (b.at("kind") != "charge_limit") continue;
      ++charge_limited;
      EXPECT_NEAR(b.at("peak_C_kg").get<double>() / 0.005, 1.0, 1e-9) << b;
    }
  EXPECT_GT(charge_limited, 0u);

  // Along the map's row at g = 180 deg (the region's held value), feasible cells lie inside the
  // intervals and infeasible ones outside.
  const CliRun map = qbal({"map", problem().string(), "--x", "e", "--y", "g_deg", "--nx", "201", "--ny", "3", "--out",
                           (dir_ / "out").string(), "--no-picture"});
  ASSERT_EQ(map.exit_code, 0) << map.err;
  const Csv csv = read_csv(dir_ / "out" / "map_e_g_deg.csv");
  std::size_t checked = 0;
  for (const auto& row : csv.rows) {
    if (row[1] != "180") continue;
    const double e = std::stod(row[0]);
    bool inside = false;
    for (const json& interval : intervals)
      inside |= e >= interval.at("lo").at("value").get<double>() && e <= interval.at("hi").at("value").get<double>();
    EXPECT_EQ(inside, row[6] == "true") << "e = " << row[0];
    ++checked;
  }
  EXPECT_EQ(checked, 201u);
}

TEST_F(MapCli, RegionTextAndBadInput) {
  const CliRun text = qbal({"region", problem().string(), "--vary", "g_deg"});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("dipole: paper (m = +z)"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("feasible"), std::string::npos) << text.out;
  EXPECT_EQ(qbal({"region", problem().string(), "--vary", "a_km"}).exit_code, 2);
  EXPECT_EQ(qbal({"region", problem().string(), "--vary", "a_km", "--range", "7000:7400"}).exit_code, 0);
  EXPECT_EQ(qbal({"region", problem().string(), "--vary", "omega"}).exit_code, 2);
  EXPECT_EQ(qbal({"region", problem().string(), "--vary", "e", "--scan", "1"}).exit_code, 2);
  EXPECT_EQ(qbal({"region", problem().string(), "--vary", "i_deg", "--range", "0:200"}).exit_code, 2);
}

}  // namespace

// qbal optimize as a user runs it: the JSON contract, checked against qbal eval at the reported
// orbit; the exit statuses (0 for any result, feasible or not; 2 for bad input); the table; and the
// same JSON, bar the wall time, for the same input and seed; several files in turn; what would make
// an infeasible optimum feasible; a zero of the SRP drift named.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/workflow_cli.hpp"

namespace {

using nlohmann::json;
using workflow_cli::qbal;

const std::string problems = std::string(QBAL_SOURCE_DIR) + "/problems/";

json parsed(const workflow_cli::CliRun& run) {
  EXPECT_EQ(run.exit_code, 0) << run.err;
  return json::parse(run.out);
}

// A copy of the LEO problem with some lines replaced (key = value, matched on the key).
std::string leo_with(const std::vector<std::pair<std::string, std::string>>& replacements) {
  std::string text = workflow_cli::slurp(problems + "leo_least_peak.toml");
  for (const auto& [key, line] : replacements) {
    const auto at = text.find("\n" + key + " ");
    EXPECT_NE(at, std::string::npos) << key;
    const auto end = text.find('\n', at + 1);
    text.replace(at + 1, end - at - 1, line);
  }
  return text;
}

TEST(OptimizeCli, JsonContract) {
  const json j = parsed(qbal({"optimize", problems + "leo_least_peak.toml", "--json"}));
  EXPECT_EQ(j["status"], "converged");
  EXPECT_EQ(j["usable"], true);
  EXPECT_EQ(j["feasible"], true);
  EXPECT_EQ(j["objective"]["name"], "larger_single_element_charge");
  EXPECT_EQ(j["model"], "secular");
  EXPECT_EQ(j["dipole"], "earth");
  for (const char* key : {"a_km", "e", "i_deg", "h_deg", "g_deg"}) EXPECT_TRUE(j["orbit"][key].is_number()) << key;
  for (const char* key : {"q_h", "q_g", "q"}) EXPECT_TRUE(j["peak"][key].is_number()) << key;
  EXPECT_EQ(j["peak"]["q"], j["objective"]["value_C_kg"]);
  ASSERT_TRUE(j["constraints"].is_array());
  bool saw_q_max = false, saw_perigee = false;
  for (const json& c : j["constraints"]) {
    for (const char* key : {"name", "value", "limit", "active"}) EXPECT_TRUE(c.contains(key)) << c.dump();
    if (c["name"] == "q_max") {
      saw_q_max = true;
      EXPECT_EQ(c["limit"], 0.03);
      EXPECT_EQ(c["active"], false);
    }
    if (c["name"] == "perigee_altitude_min") {
      saw_perigee = true;
      EXPECT_EQ(c["limit"], 300.0);
      EXPECT_EQ(c["active"], true);  // the physics: e grows until the perigee limit binds
      EXPECT_NEAR(c["value"].get<double>(), 300.0, 1e-6);
    }
  }
  EXPECT_TRUE(saw_q_max && saw_perigee);
  EXPECT_EQ(j["solver"]["pipeline"], "auto");
  EXPECT_EQ(j["solver"]["seed"], 1);
  EXPECT_GT(j["solver"]["evaluations"].get<int>(), 0);
  EXPECT_GE(j["solver"]["wall_time_s"].get<double>(), 0.0);
  EXPECT_TRUE(j["solver"]["message"].is_string());
  EXPECT_EQ(j["verification"]["model"], "quadrature");
  EXPECT_LT(j["verification"]["relative_difference"].get<double>(), 1e-10);
  EXPECT_NEAR(j["verification"]["difference_C_kg"].get<double>(),
              j["verification"]["objective_C_kg"].get<double>() - j["objective"]["value_C_kg"].get<double>(), 1e-18);

  // qbal eval at the reported orbit gives the reported peaks.
  const auto& o = j["orbit"];
  const json ev = parsed(qbal({"eval", "--a-km", fmt::format("{:.17g}", o["a_km"].get<double>()), "--e",
                               fmt::format("{:.17g}", o["e"].get<double>()), "--i-deg",
                               fmt::format("{:.17g}", o["i_deg"].get<double>()), "--h-deg",
                               fmt::format("{:.17g}", o["h_deg"].get<double>()), "--g-deg",
                               fmt::format("{:.17g}", o["g_deg"].get<double>()), "--srp-accel", "9.2e-5",
                               "--theta-deg", "0:360", "--json"}));
  for (const char* key : {"q_h", "q_g", "q"})
    EXPECT_NEAR(ev["peak"][key].get<double>(), j["peak"][key].get<double>(), 1e-12 * j["peak"][key].get<double>())
        << key;
}

TEST(OptimizeCli, SameInputAndSeedGiveTheSameJson) {
  const auto strip = [](json j) {
    j["solver"].erase("wall_time_s");
    return j;
  };
  for (const std::string pipeline : {"auto", "GN_CRS2_LM"}) {
    const std::vector<std::string> args{"optimize", problems + "leo_least_peak.toml", "--json", "--seed", "7",
                                        "--pipeline", pipeline};
    const json first = strip(parsed(qbal(args))), second = strip(parsed(qbal(args)));
    EXPECT_EQ(first, second) << pipeline;
    EXPECT_EQ(first["solver"]["seed"], 7);
    EXPECT_EQ(first["solver"]["pipeline"], pipeline);
  }
}

TEST(OptimizeCli, InfeasibleProblemIsAResult) {
  const json j = parsed(qbal({"optimize", problems + "gso_infeasible.toml", "--json"}));
  EXPECT_EQ(j["usable"], true);
  EXPECT_EQ(j["feasible"], false);
  const double least = j["objective"]["value_C_kg"].get<double>();
  EXPECT_GT(least, 0.03);
  bool blocked = false;
  for (const json& c : j["constraints"])
    if (c["name"] == "q_max") blocked = c["active"] == true && c["satisfied"] == false && c["value"] == least;
  EXPECT_TRUE(blocked) << j["constraints"].dump();
  EXPECT_NE(j["message"].get<std::string>().find("q_max blocks"), std::string::npos);
}

// e fixed at 0: q_g is unbounded everywhere, which is a result to report, not a failure.
TEST(OptimizeCli, SingularFixedElementIsReportedByItsStatus) {
  workflow_cli::ScratchDir dir;
  workflow_cli::write(dir / "circular.toml", leo_with({{"e", "e = 0"}}));
  const auto run = qbal({"optimize", (dir / "circular.toml").string(), "--json"});
  const json j = parsed(run);
  EXPECT_EQ(j["usable"], false);
  EXPECT_EQ(j["feasible"], false);
  EXPECT_TRUE(j["objective"]["value_C_kg"].is_null());
  EXPECT_EQ(j["objective"]["charge_status"], "circular_orbit");
  EXPECT_TRUE(j["peak"]["q_h"].is_number());
  EXPECT_EQ(j["peak_status"]["q_g"], "circular_orbit");
}

TEST(OptimizeCli, BadInputExitsWithTwo) {
  workflow_cli::ScratchDir dir;
  workflow_cli::write(dir / "bad.toml", leo_with({{"e", "e = [0.2, 0.1]"}}));
  const auto reversed = qbal({"optimize", (dir / "bad.toml").string()});
  EXPECT_EQ(reversed.exit_code, 2) << reversed.err;
  EXPECT_NE(reversed.err.find("e"), std::string::npos);

  const auto missing = qbal({"optimize", (dir / "no_such_file.toml").string()});
  EXPECT_EQ(missing.exit_code, 2) << missing.err;

  const auto pipeline = qbal({"optimize", problems + "leo_least_peak.toml", "--pipeline", "GN_DIRECTL"});
  EXPECT_EQ(pipeline.exit_code, 2);
  EXPECT_NE(pipeline.err.find("GN_DIRECT_L"), std::string::npos) << "the accepted names are listed: " << pipeline.err;
  EXPECT_TRUE(pipeline.out.empty());

  const auto no_file = qbal({"optimize"});
  EXPECT_EQ(no_file.exit_code, 2);
}

TEST(OptimizeCli, TableNamesUnitsAndPolarity) {
  const auto run = qbal({"optimize", problems + "leo_paper.toml"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  for (const char* text : {"\nmodel: paper; dipole: paper (m = +z); shadow: none; objective: ", "sun longitude 0 deg",
                           "C/kg", " km", " deg", "perigee_altitude_min", "verification: quadrature"})
    EXPECT_NE(run.out.find(text), std::string::npos) << text << "\n" << run.out;
  EXPECT_TRUE(run.err.empty()) << "a short run prints no progress: " << run.err;
}

TEST(OptimizeCli, HelpShowsAnExample) {
  const auto run = qbal({"optimize", "--help"});
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_NE(run.out.find("qbal optimize problems/leo_least_peak.toml"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("--pipeline"), std::string::npos);
}

// The paper's GSO box at one date: the optimum is a zero of g's SRP drift. The status line and the
// verification say so, and the JSON gives the scale and noise floor it was judged against.
TEST(OptimizeCli, AZeroOfTheSrpDriftIsAStatusWithItsNoiseFloor) {
  const workflow_cli::CliRun table = qbal({"optimize", problems + "gso_paper.toml"});
  ASSERT_EQ(table.exit_code, 0) << table.err;
  for (const char* part : {"usable yes · SRP drift vanishes here", "at or below the noise floor",
                           "a window of dates (a range of sun longitude, not one)", "relative difference undefined (the SRP drift vanishes here"})
    EXPECT_NE(table.out.find(part), std::string::npos) << "missing \"" << part << "\" in\n" << table.out;
  const json j = parsed(qbal({"optimize", problems + "gso_paper.toml", "--json"}));
  const json& drift = j.at("srp_drift");
  EXPECT_TRUE(drift.at("vanishes").get<bool>());
  EXPECT_DOUBLE_EQ(drift.at("noise_floor_C_kg").get<double>(), 1e-6 * drift.at("scale_C_kg").get<double>());
  EXPECT_LE(j.at("objective").at("value_C_kg").get<double>(), drift.at("noise_floor_C_kg").get<double>());
  EXPECT_TRUE(j.at("verification").at("relative_difference").is_null());
  const json leo = parsed(qbal({"optimize", problems + "leo_least_peak.toml", "--json"}));
  EXPECT_FALSE(leo.at("srp_drift").at("vanishes").get<bool>());
}

// An infeasible optimum says what would make it feasible: q_max at the least peak, and the active
// e_max raised to where the least peak meets q_max (0.716..0.728 by qbal limits --sweep e), with the
// sweep that traces it; and how many runs agreed on the optimum.
TEST(OptimizeCli, AnInfeasibleOptimumSaysWhatWouldMakeItFeasible) {
  const workflow_cli::CliRun table = qbal({"optimize", problems + "gso_infeasible.toml"});
  ASSERT_EQ(table.exit_code, 0) << table.err;
  const json j = parsed(qbal({"optimize", problems + "gso_infeasible.toml", "--json"}));
  const std::string least = fmt::format("{:.10g}", j.at("objective").at("value_C_kg").get<double>());
  for (const std::string& part : {"what would make it feasible:\n  q_max >= " + least + " C/kg (the least peak)\n",
                                 std::string("  raising e_max from 0.5 to 0.72"), std::string("trace it: qbal limits "),
                                 std::string("--sweep e --range=0.5:0.999\n"),
                                 std::string(" polishes at the least peak (within 1e-06 relative)")})
    EXPECT_NE(table.out.find(part), std::string::npos) << "missing \"" << part << "\" in\n" << table.out;
  const json& remedies = j.at("remedies");
  EXPECT_EQ(remedies.at("q_max_needed_C_kg"), j.at("objective").at("value_C_kg"));
  ASSERT_EQ(remedies.at("limits").size(), 1u);
  const json& e_max = remedies.at("limits")[0];
  EXPECT_EQ(e_max.at("name"), "e_max");
  EXPECT_GT(e_max.at("feasible_at").get<double>(), 0.716);
  EXPECT_LT(e_max.at("feasible_at").get<double>(), 0.728);
  EXPECT_LE(e_max.at("least_peak_there_C_kg").get<double>(), 0.03);
  EXPECT_EQ(e_max.at("searched"), true);
  EXPECT_TRUE(remedies.at("not_searched").is_null());
  // --no-remedies lists the limit with its sweep, and runs no optimization for it.
  const json listed = parsed(qbal({"optimize", problems + "gso_infeasible.toml", "--json", "--no-remedies"}));
  EXPECT_EQ(listed.at("remedies").at("not_searched"), "--no-remedies");
  EXPECT_EQ(listed.at("remedies").at("limits")[0].at("searched"), false);
  EXPECT_EQ(listed.at("remedies").at("limits")[0].at("optimizations"), 0);
  EXPECT_EQ(listed.at("remedies").at("limits")[0].at("trace"), e_max.at("trace"));
  // runs_agreeing recounted from the runs the JSON lists: polishes, usable, meeting the perigee,
  // within 1e-6 of the least peak on either side.
  const double least_peak = j.at("objective").at("value_C_kg").get<double>();
  std::size_t recount = 0;
  for (const json& run : j.at("solver").at("runs"))
    if (run.at("stage").get<std::string>().starts_with("polish") && run.at("usable").get<bool>() &&
        run.at("meets_perigee").get<bool>() && run.at("objective_C_kg").is_number() &&
        std::abs(run.at("objective_C_kg").get<double>() - least_peak) <= 1e-6 * least_peak)
      ++recount;
  EXPECT_GE(recount, 1u);
  EXPECT_EQ(j.at("solver").at("runs_agreeing").get<std::size_t>(), recount);
  // A feasible optimum has no remedies.
  EXPECT_TRUE(parsed(qbal({"optimize", problems + "leo_least_peak.toml", "--json"})).at("remedies").is_null());
}

// Several files are optimized in turn: the tables in the order given, or a JSON array of the
// one-file objects; a bad file among them is refused before any runs, so nothing is printed.
TEST(OptimizeCli, SeveralFilesAreOptimizedInTurnAndABadOneStopsThemAllBeforeAnyRuns) {
  const std::string first = problems + "gso_paper.toml", second = problems + "gso_infeasible.toml";
  const workflow_cli::CliRun table = qbal({"optimize", first, second});
  ASSERT_EQ(table.exit_code, 0) << table.err;
  const std::size_t at_first = table.out.find("(" + first + ")"), at_second = table.out.find("(" + second + ")");
  ASSERT_NE(at_first, std::string::npos) << table.out;
  ASSERT_NE(at_second, std::string::npos) << table.out;
  EXPECT_LT(at_first, at_second);
  const json both = parsed(qbal({"optimize", first, second, "--json"}));
  ASSERT_TRUE(both.is_array());
  ASSERT_EQ(both.size(), 2u);
  const json alone = parsed(qbal({"optimize", second, "--json"}));
  for (const char* key : {"orbit", "objective", "remedies", "constraints"}) EXPECT_EQ(both[1].at(key), alone.at(key)) << key;
  EXPECT_EQ(both[0].at("srp_drift").at("vanishes"), true);
  workflow_cli::ScratchDir dir;
  const std::filesystem::path bad = dir / "bad.toml";
  workflow_cli::write(bad, workflow_cli::slurp(first) + "\nstray = 1\n");
  const workflow_cli::CliRun refused = qbal({"optimize", first, bad.string()});
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_EQ(refused.out, "");
  EXPECT_NE(refused.err.find("bad.toml"), std::string::npos) << refused.err;
}

}  // namespace

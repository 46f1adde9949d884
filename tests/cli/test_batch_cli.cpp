// qbal batch as a user runs it: exit statuses, the three output files, agreement with qbal eval,
// atomic outputs, determinism across thread counts, and a report that opens cleanly in Chromium.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cli/workflow_cli.hpp"

namespace {

namespace fs = std::filesystem;
using workflow_cli::CliRun;
using workflow_cli::qbal;
using workflow_cli::qbal_after;
using workflow_cli::slurp;
using workflow_cli::write;

class BatchCli : public ::testing::Test {
 protected:
  workflow_cli::ScratchDir dir_;
};

// Splits one results.csv line, honouring quoted fields.
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t k = 0; k < line.size(); ++k) {
    const char c = line[k];
    if (quoted) {
      if (c == '"' && k + 1 < line.size() && line[k + 1] == '"') fields.back() += line[++k];
      else if (c == '"') quoted = false;
      else fields.back() += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

// results.csv as a table: one map column -> text per data row, after the '#' lines.
std::vector<std::map<std::string, std::string>> read_results(const fs::path& path) {
  std::istringstream in(slurp(path));
  std::string line;
  while (std::getline(in, line) && line.starts_with('#')) continue;
  const std::vector<std::string> header = csv_fields(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = csv_fields(line);
    EXPECT_EQ(f.size(), header.size()) << line;
    std::map<std::string, std::string> row;
    for (std::size_t k = 0; k < std::min(f.size(), header.size()); ++k) row[header[k]] = f[k];
    rows.push_back(row);
  }
  return rows;
}

double number(const std::string& text) {
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  EXPECT_TRUE(ec == std::errc() && ptr == text.data() + text.size()) << "not a number: " << text;
  return value;
}

const std::string example = std::string(QBAL_SOURCE_DIR) + "/problems/cases_example.csv";

TEST_F(BatchCli, ExampleRunsExitsZeroWithBadRowsAndWritesTheThreeFiles) {
  const fs::path out = dir_ / "out";
  const CliRun r = qbal({"batch", example, "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("12 rows: 9 good, 3 bad"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("dipole: earth (m = -z)"), std::string::npos) << r.out;
  for (const char* name : {"results.csv", "results.json", "report.html"}) EXPECT_TRUE(fs::exists(out / name)) << name;
  const auto rows = read_results(out / "results.csv");
  ASSERT_EQ(rows.size(), 12u);
  // Line numbers are the input's: three comment lines and the header come first.
  EXPECT_EQ(rows.front().at("line"), "4");
  EXPECT_EQ(rows.front().at("name"), "paper-leo-th0");
  EXPECT_EQ(rows.back().at("line"), "15");
  EXPECT_EQ(rows.back().at("error"), "e = 1.2 is not allowed: a number in [0, 1): qbal treats closed orbits only");
  EXPECT_EQ(rows[9].at("error"), "e = 0.05x is not allowed: a number in [0, 1): qbal treats closed orbits only");
  EXPECT_EQ(rows[9].at("peak_q_C_kg"), "");
  // The circular orbit: q_g undefined, said in its status column, no number made up.
  EXPECT_EQ(rows[7].at("name"), "leo-circular");
  EXPECT_EQ(rows[7].at("q_g_status"), "circular_orbit");
  EXPECT_EQ(rows[7].at("peak_q_g_C_kg"), "");
  EXPECT_EQ(rows[7].at("feasible"), "false");

  const nlohmann::json j = nlohmann::json::parse(slurp(out / "results.json"));
  EXPECT_EQ(j["summary"]["rows"], 12);
  EXPECT_EQ(j["summary"]["bad_rows"], 3);
  EXPECT_EQ(j["summary"]["feasible"], 5);
  EXPECT_EQ(j["defaults"]["dipole"], "earth");
  ASSERT_EQ(j["rows"].size(), 12u);
  EXPECT_EQ(j["rows"][0]["peak"]["q"].get<double>(), number(rows[0].at("peak_q_C_kg")));
  EXPECT_EQ(j["rows"][11]["error"], rows[11].at("error"));
  EXPECT_EQ(j["worst_cases"][0]["name"], "leo-sso-summer");

  // The report's table and chart give the same share for the same count, each naming its base:
  // 5 feasible of 9 good rows and of 12 rows.
  const std::string report = slurp(out / "report.html");
  EXPECT_NE(report.find("5 (55.6% of good rows, 41.7% of all rows)"), std::string::npos);
  EXPECT_NE(report.find("5 (41.7%)"), std::string::npos) << "the chart's label";
  EXPECT_NE(report.find("shares of all rows"), std::string::npos) << "the chart's title";
  EXPECT_EQ(report.find("share of good rows)"), std::string::npos) << "the old label, a base without the other";

  // The rows with an undefined peak are named, with why, in the report and in results.json.
  const std::size_t table = report.find("<table id=\"undefined-rows\">");
  ASSERT_NE(table, std::string::npos);
  const std::string undefined_rows = report.substr(table, report.find("</table>", table) - table);
  EXPECT_NE(undefined_rows.find("leo-circular"), std::string::npos) << undefined_rows;
  EXPECT_NE(undefined_rows.find("leo-equatorial"), std::string::npos) << undefined_rows;
  EXPECT_NE(undefined_rows.find("q_g "), std::string::npos) << undefined_rows;
  const auto& first_undefined = j["undefined_peak_rows"]["first"];
  ASSERT_EQ(first_undefined.size(), j["undefined_peak_rows"]["count"].get<std::size_t>());
  EXPECT_EQ(first_undefined[0]["name"], "leo-circular");
  EXPECT_FALSE(first_undefined[0]["why_undefined"].get<std::string>().empty());
}

// A value typed as -0 is the 0 it means, in results.csv and results.json as in eval.
TEST_F(BatchCli, AValueTypedAsMinusZeroIsWrittenAsZero) {
  write(dir_ / "zero.csv", "a_km,e,i_deg,h_deg,g_deg\n7100,-0,45,-0,63\n");
  const CliRun r = qbal({"batch", (dir_ / "zero.csv").string(), "--out", (dir_ / "zero").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = read_results(dir_ / "zero" / "results.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].at("e"), "0");
  EXPECT_EQ(rows[0].at("h_deg"), "0");
  const nlohmann::json j = nlohmann::json::parse(slurp(dir_ / "zero" / "results.json"));
  EXPECT_FALSE(std::signbit(j["rows"][0]["orbit"]["e"].get<double>()));
  EXPECT_FALSE(std::signbit(j["rows"][0]["orbit"]["h_deg"].get<double>()));
}

// The file is read in one piece where it has a size; a pipe has none and is read to its end.
TEST_F(BatchCli, CasesFromAPipeGiveTheFilesResults) {
  const CliRun from_file = qbal({"batch", example, "--out", (dir_ / "file").string()});
  ASSERT_EQ(from_file.exit_code, 0) << from_file.err;
  const CliRun from_pipe =
      qbal_after("exec < <(cat '" + example + "')", {"batch", "/dev/stdin", "--out", (dir_ / "pipe").string()});
  ASSERT_EQ(from_pipe.exit_code, 0) << from_pipe.err;
  const std::string file_csv = slurp(dir_ / "file" / "results.csv");
  const std::string pipe_csv = slurp(dir_ / "pipe" / "results.csv");
  // The preamble names the input; the rows below it are the same bytes.
  const auto rows_of = [](const std::string& csv) { return csv.substr(csv.find("\nline,") + 1); };
  ASSERT_NE(file_csv.find("\nline,"), std::string::npos);
  EXPECT_GT(std::count(file_csv.begin(), file_csv.end(), '\n'), 5);
  EXPECT_EQ(rows_of(pipe_csv), rows_of(file_csv));
}

// A row at the README's eval example (GSO, e = 0.3, h = 90 deg, g = 0, paper laws and dipole, one
// date) is a zero of the SRP drift, as qbal eval says; over a month it is not; a shadowed row is
// judged by its shadowed peak and has no flag.
TEST_F(BatchCli, ARowAtAZeroOfTheSrpDriftIsFlaggedAsEvalFlagsIt) {
  write(dir_ / "zero.csv",
        "a_km,e,i_deg,h_deg,g_deg,model,dipole,srp_accel_m_s2,sun_longitude_deg,shadow\n"
        "42160,0.3,45,90,0,paper,paper,4.2e-5,0,none\n"
        "42160,0.3,45,90,0,paper,paper,4.2e-5,0:30,none\n"
        "7100,0.05,45,40,63,secular,earth,9.2e-5,0,cylindrical\n");
  const CliRun r = qbal({"batch", (dir_ / "zero.csv").string(), "--out", (dir_ / "zero").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(slurp(dir_ / "zero" / "results.json"));
  const nlohmann::json& rows = j.at("rows");
  ASSERT_EQ(rows.size(), 3u);
  const CliRun eval = qbal({"eval", "--preset", "gso", "--e", "0.3", "--h-deg", "90", "--g-deg", "0", "--model", "paper",
                            "--dipole", "paper", "--json"});
  ASSERT_EQ(eval.exit_code, 0) << eval.err;
  EXPECT_EQ(rows[0].at("srp_drift"), nlohmann::json::parse(eval.out).at("srp_drift"));
  EXPECT_EQ(rows[0].at("srp_drift").at("vanishes"), true);
  EXPECT_EQ(rows[1].at("srp_drift").at("vanishes"), false);
  EXPECT_TRUE(rows[2].at("srp_drift").is_null());
}

// With no good row there is no share of good rows to give: said so, and null in the JSON.
TEST_F(BatchCli, AFileOfBadRowsOnlyGivesNoShareOfGoodRows) {
  write(dir_ / "bad.csv", "a_km,e,i_deg,h_deg,g_deg\n7100,1.5,45,40,63\n7100,x,45,40,63\n");
  const CliRun r = qbal({"batch", (dir_ / "bad.csv").string(), "--out", (dir_ / "bad").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("0 of 0 good rows (no good rows)"), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(slurp(dir_ / "bad" / "results.json"));
  EXPECT_TRUE(j["summary"]["feasible_fraction_of_good_rows"].is_null()) << j["summary"].dump();
  EXPECT_NE(slurp(dir_ / "bad" / "report.html").find("0 (no good rows)"), std::string::npos);
}

// A few rows: gnuplot's own steps on a count axis under ten are halves; a row count is whole.
TEST_F(BatchCli, TheReportsCountAxesTickWholeNumbersOnly) {
  write(dir_ / "three.csv", "a_km,e,i_deg,h_deg,g_deg\n7100,0.05,45,40,63\n7100,0.02,45,40,63\n7100,0.01,98,40,63\n");
  const CliRun r = qbal({"batch", (dir_ / "three.csv").string(), "--out", (dir_ / "three").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string report = slurp(dir_ / "three" / "report.html");
  // Each SVG <text> element's words, tags inside dropped; a tick label is all digits and points.
  std::size_t numbers = 0;
  for (std::size_t at = report.find("<text"); at != std::string::npos; at = report.find("<text", at + 1)) {
    const std::size_t begin = report.find('>', at) + 1, end = report.find("</text>", begin);
    std::string text;
    bool in_tag = false;
    for (const char c : report.substr(begin, end - begin)) {
      if (c == '<') in_tag = true;
      else if (c == '>') in_tag = false;
      else if (!in_tag && c != ' ' && c != '\n') text += c;
    }
    if (text.empty() || text.find_first_not_of("0123456789.-") != std::string::npos) continue;  // "2 (66.7%)"
    ++numbers;
    EXPECT_EQ(text.find('.'), std::string::npos) << "a count tick of " << text;
  }
  EXPECT_GE(numbers, 4u) << "the count axes of both panels";
}

TEST_F(BatchCli, EveryGoodRowEqualsQbalEvalForTheSameOrbit) {
  const fs::path out = dir_ / "out";
  ASSERT_EQ(qbal({"batch", example, "--out", out.string()}).exit_code, 0);
  std::size_t compared = 0;
  for (const auto& row : read_results(out / "results.csv")) {
    if (!row.at("error").empty()) continue;
    const std::string window = row.at("theta_lo_deg") == row.at("theta_hi_deg")
                                   ? row.at("theta_lo_deg")
                                   : row.at("theta_lo_deg") + ":" + row.at("theta_hi_deg");
    const CliRun r = qbal({"eval", "--json", "--model", row.at("model"), "--dipole", row.at("dipole"), "--a-km",
                           row.at("a_km"), "--e", row.at("e"), "--i-deg", row.at("i_deg"), "--h-deg", row.at("h_deg"),
                           "--g-deg", row.at("g_deg"), "--srp-accel", row.at("srp_accel_m_s2"), "--theta-deg", window,
                           "--q-max", row.at("q_max_C_kg")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json ev = nlohmann::json::parse(r.out);
    const auto same = [&](const nlohmann::json& value, const std::string& column) {
      if (value.is_null()) EXPECT_EQ(row.at(column), "") << row.at("name") << " " << column;
      else EXPECT_EQ(value.get<double>(), number(row.at(column))) << row.at("name") << " " << column;
    };
    same(ev["srp_rates"]["hdot"], "srp_hdot_rad_s");
    same(ev["srp_rates"]["gdot"], "srp_gdot_rad_s");
    same(ev["lorentz_rates_per_q"]["hdot"], "lorentz_hdot_rad_s_per_C_kg");
    same(ev["lorentz_rates_per_q"]["gdot"], "lorentz_gdot_rad_s_per_C_kg");
    same(ev["q_h"], "q_h_C_kg");
    same(ev["q_g"], "q_g_C_kg");
    same(ev["peak"]["q_h"], "peak_q_h_C_kg");
    same(ev["peak"]["q_g"], "peak_q_g_C_kg");
    same(ev["peak"]["q"], "peak_q_C_kg");
    EXPECT_EQ(ev["feasible"].get<bool>() ? "true" : "false", row.at("feasible")) << row.at("name");
    ++compared;
  }
  EXPECT_EQ(compared, 9u);
}

// A shadow column: every row records its shadow, and a shadowed row has the shadow fraction and
// the peaks of `qbal eval --shadow` for the same orbit, by which it is judged.
TEST_F(BatchCli, ShadowedRowsEqualQbalEvalWithTheShadow) {
  write(dir_ / "cases.csv",
        "name,a_km,e,i_deg,h_deg,g_deg,sun_longitude_deg,shadow\n"
        "lit,7100,0.05,45,40,63,10:100,none\n"
        "umbra,7100,0.05,45,40,63,10:100,cylindrical\n"
        "penumbra,7100,0.05,45,40,63,10:100,conical\n"
        "circular,7100,0,45,40,63,10:100,conical\n"
        "typo,7100,0.05,45,40,63,10:100,cone\n");
  const fs::path out = dir_ / "out";
  const CliRun r = qbal({"batch", (dir_ / "cases.csv").string(), "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = read_results(out / "results.csv");
  ASSERT_EQ(rows.size(), 5u);
  const nlohmann::json j = nlohmann::json::parse(slurp(out / "results.json"));
  for (std::size_t k = 0; k < 4; ++k) {
    const auto& row = rows[k];
    EXPECT_EQ(j["rows"][k]["shadow"], row.at("shadow")) << row.at("name");
    if (row.at("shadow") == "none") {
      for (const char* column : {"shadow_fraction", "shadow_peak_q_h_C_kg", "shadow_peak_q_g_C_kg", "shadow_peak_q_C_kg"})
        EXPECT_EQ(row.at(column), "") << column;
      EXPECT_TRUE(j["rows"][k]["shadow_peak"].is_null());
      continue;
    }
    const CliRun ev = qbal({"eval", "--json", "--a-km", row.at("a_km"), "--e", row.at("e"), "--i-deg", row.at("i_deg"),
                            "--h-deg", row.at("h_deg"), "--g-deg", row.at("g_deg"), "--srp-accel",
                            row.at("srp_accel_m_s2"), "--theta-deg", "10:100", "--shadow", row.at("shadow")});
    ASSERT_EQ(ev.exit_code, 0) << ev.err;
    const nlohmann::json shadow = nlohmann::json::parse(ev.out).at("shadow");
    EXPECT_EQ(shadow.at("shadow_fraction").get<double>(), number(row.at("shadow_fraction"))) << row.at("name");
    EXPECT_GT(number(row.at("shadow_fraction")), 0.3) << row.at("name");
    double larger = 0.0;
    bool defined = true;
    for (const std::string q : {"q_h", "q_g"}) {
      const nlohmann::json& peak = shadow.at("peak").at(q);
      const std::string column = "shadow_peak_" + q + "_C_kg";
      if (peak.is_null()) {
        EXPECT_EQ(row.at(column), "") << row.at("name") << " " << column;
        defined = false;
      } else {
        EXPECT_EQ(peak.at("q").get<double>(), number(row.at(column))) << row.at("name") << " " << column;
        larger = std::max(larger, peak.at("q").get<double>());
      }
    }
    if (defined) {
      EXPECT_EQ(number(row.at("shadow_peak_q_C_kg")), larger) << row.at("name");
      EXPECT_LT(larger, number(row.at("peak_q_C_kg"))) << row.at("name") << ": SRP is off for a third of the orbit";
      EXPECT_EQ(number(row.at("margin_C_kg")), number(row.at("q_max_C_kg")) - larger) << row.at("name");
      EXPECT_EQ(row.at("feasible"), "true");
    } else {
      EXPECT_EQ(row.at("shadow_peak_q_C_kg"), "");
      EXPECT_EQ(row.at("feasible"), "false");
    }
  }
  EXPECT_EQ(rows[3].at("q_g_status"), "circular_orbit");
  EXPECT_EQ(rows[4].at("error"), "shadow = cone is not allowed: \"none\" (always lit), \"cylindrical\" (umbra only) or "
                                 "\"conical\" (umbra and penumbra)");
}

// The default window comes in radians; the rows that take it print its degrees as typed.
TEST_F(BatchCli, TheDefaultWindowPrintsAsTyped) {
  const fs::path out = dir_ / "out", cases = dir_ / "no_window.csv";
  write(cases, "name,a_km,e,i_deg,h_deg,g_deg\nleo,7100,0.05,45,40,63\n");
  const CliRun r = qbal({"batch", cases.string(), "--out", out.string(), "--theta-deg", "30:100.7"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = read_results(out / "results.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows.front().at("theta_lo_deg"), "30");
  EXPECT_EQ(rows.front().at("theta_hi_deg"), "100.7");
  const std::string json = slurp(out / "results.json");
  EXPECT_NE(json.find("\"sun_longitude_deg\": [\n        30.0,\n        100.7\n"), std::string::npos) << json.substr(0, 3000);
}

TEST_F(BatchCli, AnUnusableFileExitsTwoNamingTheProblemAndWritesNothing) {
  const fs::path out = dir_ / "out";
  const auto refused = [&](const std::string& cases, const std::string& expected,
                           const std::vector<std::string>& flags = {}) {
    std::vector<std::string> args{"batch", cases, "--out", out.string()};
    args.insert(args.end(), flags.begin(), flags.end());
    const CliRun r = qbal(args);
    EXPECT_EQ(r.exit_code, 2) << cases;
    EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << cases;
  };
  refused((dir_ / "missing.csv").string(), "is not allowed: a readable CSV file");
  write(dir_ / "empty.csv", "# nothing but a comment\n");
  refused((dir_ / "empty.csv").string(), "a file without a header line");
  write(dir_ / "no_g.csv", "a_km,e,i_deg,h_deg\n7100,0.05,45,40\n");
  refused((dir_ / "no_g.csv").string(), "missing: g_deg");
  write(dir_ / "unknown.csv", "a_km,e,i_deg,h_deg,g_deg,mass\n7100,0.05,45,40,63,12\n");
  refused((dir_ / "unknown.csv").string(), "\"mass\" is not one");
  refused(example, "--model = kepler is not allowed", {"--model", "kepler"});
  refused(example, "--theta-deg = 0:400 is not allowed", {"--theta-deg", "0:400"});
  refused(example, "--seed = given without --optimize is not allowed: only with --optimize", {"--seed", "3"});
}

TEST_F(BatchCli, AFailedWriteLeavesNoPartialResultsAndKeepsTheEarlierOnes) {
  // 3000 rows make about 1 MB of results.csv; a 256 kB file-size limit makes the write fail part
  // way (EFBIG: SIGXFSZ is ignored so that qbal sees the error instead of being killed).
  std::string text = "a_km,e,i_deg,h_deg,g_deg\n";
  for (int k = 0; k < 3000; ++k) text += fmt::format("{},0.01,{},10,20\n", 7000 + k, 1 + k % 170);
  write(dir_ / "big.csv", text);
  const fs::path out = dir_ / "out";
  fs::create_directories(out);
  write(out / "results.csv", "earlier complete results\n");
  const CliRun r =
      workflow_cli::qbal_after("ulimit -f 256; trap '' XFSZ", {"batch", (dir_ / "big.csv").string(), "--out", out.string()});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("results.csv failed"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(out / "results.csv"), "earlier complete results\n");
  EXPECT_EQ(workflow_cli::names_in(out), std::vector<std::string>{"results.csv"})
      << "no temporary or later file is left behind";
  // The same batch without the limit succeeds, so the limit was the cause.
  EXPECT_EQ(qbal({"batch", (dir_ / "big.csv").string(), "--out", out.string()}).exit_code, 0);
  EXPECT_EQ(read_results(out / "results.csv").size(), 3000u);
}

TEST_F(BatchCli, AFailureWhileWritingTheReportLeavesTheEarlierResultsAsTheyWere) {
  // results.csv, results.json and report.html are committed together or not at all: when
  // report.html cannot be replaced (a directory stands in its place), the new results.csv and
  // results.json, already written in full, must not replace the earlier ones either.
  write(dir_ / "first.csv", "a_km,e,i_deg,h_deg,g_deg\n7100,0.05,45,40,63\n");
  write(dir_ / "second.csv", "a_km,e,i_deg,h_deg,g_deg\n7200,0.1,30,10,20\n7300,0.1,30,10,20\n");
  const fs::path out = dir_ / "out";
  ASSERT_EQ(qbal({"batch", (dir_ / "first.csv").string(), "--out", out.string()}).exit_code, 0);
  const std::string csv = slurp(out / "results.csv"), json = slurp(out / "results.json");
  ASSERT_EQ(read_results(out / "results.csv").size(), 1u);
  fs::remove(out / "report.html");
  fs::create_directories(out / "report.html" / "in the way");
  const CliRun r = qbal({"batch", (dir_ / "second.csv").string(), "--out", out.string()});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("report.html"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(out / "results.csv"), csv);
  EXPECT_EQ(slurp(out / "results.json"), json);
  EXPECT_EQ(workflow_cli::names_in(out), (std::vector<std::string>{"report.html", "results.csv", "results.json"}))
      << "no temporary file is left behind";
  // Without the obstacle the same batch commits all three.
  fs::remove_all(out / "report.html");
  EXPECT_EQ(qbal({"batch", (dir_ / "second.csv").string(), "--out", out.string()}).exit_code, 0);
  EXPECT_EQ(read_results(out / "results.csv").size(), 2u);
  EXPECT_TRUE(fs::is_regular_file(out / "report.html"));
}

TEST_F(BatchCli, EveryFrontRefusesABadChargeLimitWithOneMessage) {
  // One check (qbal::validate_q_max) behind every front: the same bad value gives the same field and
  // message from a problem file, eval's flag, a cases-file column and batch's flag; each front only
  // says where the user typed it.
  const std::string refusal = " = -0.5 is not allowed: a finite charge > 0 (C/kg)";
  std::istringstream problem(slurp(fs::path(QBAL_SOURCE_DIR) / "problems" / "leo_least_peak.toml"));
  std::string toml, line;
  while (std::getline(problem, line)) toml += (line.rfind("q_max_C_kg", 0) == 0 ? "q_max_C_kg = -0.5" : line) + "\n";
  write(dir_ / "bad.toml", toml);
  const CliRun optimized = qbal({"optimize", (dir_ / "bad.toml").string()});
  EXPECT_EQ(optimized.exit_code, 2);
  EXPECT_NE(optimized.err.find("constraints.q_max_C_kg" + refusal), std::string::npos) << optimized.err;

  const CliRun evaluated = qbal({"eval", "--preset", "leo", "--e", "0.05", "--h-deg", "40", "--g-deg", "63", "--q-max=-0.5"});
  EXPECT_EQ(evaluated.exit_code, 2);
  EXPECT_NE(evaluated.err.find("--q-max" + refusal), std::string::npos) << evaluated.err;

  write(dir_ / "cases.csv", "a_km,e,i_deg,h_deg,g_deg,q_max_C_kg\n7100,0.05,45,40,63,-0.5\n");
  ASSERT_EQ(qbal({"batch", (dir_ / "cases.csv").string(), "--out", (dir_ / "out").string()}).exit_code, 0);
  EXPECT_EQ(read_results(dir_ / "out" / "results.csv").at(0).at("error"), "q_max_C_kg" + refusal);

  write(dir_ / "plain.csv", "a_km,e,i_deg,h_deg,g_deg\n7100,0.05,45,40,63\n");
  const CliRun flagged = qbal({"batch", (dir_ / "plain.csv").string(), "--q-max=-0.5", "--out", (dir_ / "o2").string()});
  EXPECT_EQ(flagged.exit_code, 2);
  EXPECT_NE(flagged.err.find("--q-max" + refusal), std::string::npos) << flagged.err;
}

TEST_F(BatchCli, AnUnknownOptionPointsToTheSubcommandsHelp) {
  write(dir_ / "plain.csv", "a_km,e,i_deg,h_deg,g_deg\n7100,0.05,45,40,63\n");
  const CliRun batch = qbal({"batch", (dir_ / "plain.csv").string(), "--no-such-flag"});
  EXPECT_EQ(batch.exit_code, 2);
  EXPECT_NE(batch.err.find("(see qbal batch --help)"), std::string::npos) << batch.err;
  const CliRun top = qbal({"--no-such-flag"});
  EXPECT_EQ(top.exit_code, 2);
  EXPECT_NE(top.err.find("(see qbal --help)"), std::string::npos) << top.err;
}

TEST_F(BatchCli, OutputsAreByteIdenticalAcrossThreadCounts) {
  std::string text = "name,a_km,e,i_deg,h_deg,g_deg,sun_longitude_deg,model\n";
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    if (k % 10 == 3) {
      text += fmt::format("bad-{},7000,{},45,1,2,0,secular\n", k, 1.0 + u(rng));
      continue;
    }
    const double a = 6900 + 30000 * u(rng);
    text += fmt::format("o{},{},{},{},{},{},{}:{},{}\n", k, a, 0.3 * u(rng), 180 * u(rng), 360 * u(rng),
                        360 * u(rng), 0, 360 * u(rng), k % 97 == 0 ? "quadrature" : "secular");
  }
  write(dir_ / "cases.csv", text);
  std::array<std::string, 3> csv, json, html;
  const std::array<int, 3> threads{1, 2, 3};
  for (std::size_t k = 0; k < threads.size(); ++k) {
    const fs::path out = dir_ / fmt::format("out{}", threads[k]);
    ASSERT_EQ(qbal({"batch", (dir_ / "cases.csv").string(), "--out", out.string(), "--threads", std::to_string(threads[k])})
                  .exit_code,
              0);
    csv[k] = slurp(out / "results.csv");
    json[k] = slurp(out / "results.json");
    html[k] = slurp(out / "report.html");
  }
  EXPECT_GT(csv[0].size(), 100000u);
  for (std::size_t k = 1; k < threads.size(); ++k) {
    EXPECT_EQ(csv[k], csv[0]) << threads[k] << " threads";
    EXPECT_EQ(json[k], json[0]) << threads[k] << " threads";
    EXPECT_EQ(html[k], html[0]) << threads[k] << " threads";
  }
}

TEST_F(BatchCli, JsonHoldsEveryRowOnlyUpToItsLimit) {
  const fs::path out = dir_ / "out";
  ASSERT_EQ(qbal({"batch", example, "--out", out.string(), "--json-max-rows", "5"}).exit_code, 0);
  const nlohmann::json j = nlohmann::json::parse(slurp(out / "results.json"));
  EXPECT_FALSE(j.contains("rows"));
  EXPECT_EQ(j["rows_omitted"], "12 rows exceed --json-max-rows 5; every row is in results.csv");
  EXPECT_EQ(j["bad_rows"]["count"], 3);
  EXPECT_EQ(j["bad_rows"]["first"].size(), 3u);
  EXPECT_EQ(j["bad_rows"]["first"][0]["line"], 13);

  const fs::path bare = dir_ / "bare";
  ASSERT_EQ(qbal({"batch", example, "--out", bare.string(), "--no-json"}).exit_code, 0);
  EXPECT_FALSE(fs::exists(bare / "results.json"));
  EXPECT_TRUE(fs::exists(bare / "results.csv"));
}

TEST_F(BatchCli, OptimizeSolvesEachRowsBoxAndReportsTheOptimum) {
  write(dir_ / "boxes.csv",
             "name,a_km,e,i_deg,h_deg,g_deg,sun_longitude_deg,perigee_altitude_min_km\n"
             "leo,6878:7378,0.001:0.1,45,0:360,0:360,0:360,300\n"
             "gso,42160,0.01:0.5,45,0:360,0:360,0:360,300\n"
             "reversed,7100,0.3:0.1,45,0,0,0,0\n");
  const fs::path out = dir_ / "out";
  // The balance laws' objective keeps the rows fast; the switched default has its own tests.
  const CliRun r = qbal({"batch", (dir_ / "boxes.csv").string(), "--optimize", "--objective",
                         "larger_single_element_charge", "--srp-accel", "9.2e-5", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("3 rows: 2 good, 1 bad"), std::string::npos) << r.out;
  const auto rows = read_results(out / "results.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].at("a_km"), "6878:7378");
  // The optimum lies in the box and meets the perigee limit.
  const double a = number(rows[0].at("opt_a_km")), e = number(rows[0].at("opt_e"));
  EXPECT_GE(a, 6878.0);
  EXPECT_LE(a, 7378.0);
  EXPECT_GE(a * (1 - e) - 6378.137, 300.0 - 1e-6);
  EXPECT_EQ(rows[0].at("feasible"), "true");
  EXPECT_EQ(rows[0].at("usable"), "true");
  EXPECT_EQ(number(rows[0].at("objective_C_kg")), number(rows[0].at("peak_q_C_kg")));  // the larger of q_h, q_g
  EXPECT_EQ(rows[2].at("error"), "e = 0.3:0.1 is not allowed: a range [lo, hi] with lo <= hi");
  // What holds the optimum: as qbal optimize marks it for the same box, written as a problem file.
  write(dir_ / "leo.toml",
        "name = \"leo\"\n[environment]\nsrp_accel_m_s2 = 9.2e-5\nsun_longitude_deg = [0, 360]\n"
        "[orbit]\na_km = [6878, 7378]\ne = [0.001, 0.1]\ni_deg = 45\nh_deg = [0, 360]\ng_deg = [0, 360]\n"
        "[objective]\nminimize = \"larger_single_element_charge\"\n[constraints]\nperigee_altitude_min_km = 300\n");
  const CliRun single = qbal({"optimize", (dir_ / "leo.toml").string(), "--json"});
  ASSERT_EQ(single.exit_code, 0) << single.err;
  std::vector<std::string> active;
  const nlohmann::json solved = nlohmann::json::parse(single.out);
  for (const auto& c : solved.at("constraints"))
    if (c.at("active").get<bool>()) active.push_back(c.at("name").get<std::string>());
  std::string expected = active.empty() ? "none" : active.front();
  for (std::size_t k = 1; k < active.size(); ++k) expected += ";" + active[k];
  EXPECT_EQ(rows[0].at("active_constraints"), expected);
  EXPECT_NE(expected, "none") << "this box's optimum sits on the perigee limit";
  // The GSO box is infeasible at 0.03 C/kg (problems/gso_infeasible.toml): q_max is violated there.
  EXPECT_NE(rows[1].at("active_constraints").find("q_max"), std::string::npos) << rows[1].at("active_constraints");
  const nlohmann::json j = nlohmann::json::parse(slurp(out / "results.json"));
  EXPECT_EQ(j["mode"], "optimize");
  EXPECT_EQ(j["rows"][0]["active_constraints"], nlohmann::json(active));
  EXPECT_EQ(j["rows"][0]["optimum"]["a_km"].get<double>(), a);
  EXPECT_EQ(j["rows"][0]["box"]["a_km"], nlohmann::json::array({6878.0, 7378.0}));
  EXPECT_EQ(j["rows"][0]["srp_drift"]["vanishes"], false);
  // The report's worst cases of an optimize batch: judged by the objective, without the constant
  // single-element peaks, 14 columns with the name (they overflowed a 1400 px window at 17;
  // docs/figures/batch_report_optimize_1400px.png).
  const std::string report = slurp(out / "report.html");
  const std::size_t table = report.find("<table id=\"worst-cases\">");
  ASSERT_NE(table, std::string::npos);
  const std::string header = report.substr(table, report.find("</tr>", table) - table);
  std::size_t columns = 0;
  for (std::size_t at = header.find("<th"); at != std::string::npos; at = header.find("<th", at + 1)) ++columns;
  EXPECT_EQ(columns, 14u) << header;
  EXPECT_EQ(header.find("peak q_h"), std::string::npos) << header;
  EXPECT_NE(header.find("objective<br>(C/kg)"), std::string::npos) << header;
  // Ranges without --optimize are bad rows, optimize-only columns an unusable file.
  const CliRun plain = qbal({"batch", (dir_ / "boxes.csv").string(), "--out", (dir_ / "plain").string()});
  EXPECT_EQ(plain.exit_code, 2);
  EXPECT_NE(plain.err.find("perigee_altitude_min_km only with --optimize"), std::string::npos) << plain.err;
}

// A switched charge is a charge profile, the same under every law set: no quadrature re-check is
// made, and the row says so where its relative difference is empty; a balance-law objective is
// re-checked. results.json has the verification block of `qbal optimize --json`.
TEST_F(BatchCli, OptimizeRowsSayWhetherTheQuadratureCheckRan) {
  write(dir_ / "cases.csv",
        "a_km,e,i_deg,h_deg,g_deg,sun_longitude_deg,objective\n"
        "7100,0.02:0.1,45,40,63,30,larger_single_element_charge\n"
        "7100,0.02:0.1,45,40,63,30,switched:h\n");
  const fs::path out = dir_ / "out";
  const CliRun r = qbal({"batch", (dir_ / "cases.csv").string(), "--optimize", "--workers", "1", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = read_results(out / "results.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].at("verification_status"), "ran");
  EXPECT_LT(number(rows[0].at("quadrature_relative_difference")), 1e-6);
  EXPECT_EQ(rows[1].at("verification_status"), "skipped");
  EXPECT_EQ(rows[1].at("quadrature_relative_difference"), "");
  const nlohmann::json j = nlohmann::json::parse(slurp(out / "results.json"));
  const nlohmann::json& ran = j.at("rows").at(0).at("verification");
  EXPECT_EQ(ran.at("status"), "ran") << ran;
  EXPECT_EQ(ran.at("model"), "quadrature") << ran;
  EXPECT_EQ(ran.at("relative_difference").get<double>(), number(rows[0].at("quadrature_relative_difference")));
  EXPECT_TRUE(ran.at("skipped").is_null()) << ran;
  const nlohmann::json& skipped = j.at("rows").at(1).at("verification");
  EXPECT_EQ(skipped.at("status"), "skipped") << skipped;
  EXPECT_TRUE(skipped.at("model").is_null()) << skipped;
  EXPECT_TRUE(skipped.at("relative_difference").is_null()) << skipped;
  EXPECT_NE(skipped.at("skipped").get<std::string>().find("a charge profile is computed alike under every law set"),
            std::string::npos)
      << skipped;
}

// Headless Chromium: the DOM it builds and what it logs. At --v=0 Chromium logs script errors
// (as CONSOLE lines) but not a file:// resource that failed to load; at --v=1 it also logs every
// file it starts loading ("FileURLLoader::Start: URL"), so a page that loads anything besides
// itself, found or not, shows up.
struct Rendered {
  int status = -1;
  std::string dom;
  std::string log;
};

class ChromiumReport : public BatchCli {
 protected:
  void SetUp() override {
    if (!workflow_cli::on_path("chromium"))
      GTEST_SKIP() << "chromium is not installed (apt-get install chromium), so the report cannot be opened";
  }

  Rendered render(const fs::path& html) {
    const fs::path profile = dir_ / fmt::format("profile-{}", profiles_++);
    fs::create_directories(profile);
    const CliRun r = workflow_cli::run({"timeout", "90", "chromium", "--headless", "--no-sandbox", "--disable-gpu",
                                        "--disable-quic", "--no-first-run", "--disable-background-networking",
                                        "--disable-component-update", "--disable-sync", "--user-data-dir=" + profile.string(),
                                        "--enable-logging=stderr", "--v=1", "--dump-dom", url(html)});
    return {r.exit_code, r.out, r.err};
  }

  static std::string url(const fs::path& html) { return "file://" + fs::absolute(html).string(); }

  // Log lines reporting a script error, a failed load, or a load of anything but the page.
  static std::vector<std::string> page_problems(const std::string& log, const fs::path& page) {
    std::vector<std::string> problems;
    std::istringstream in(log);
    const std::string loads = "FileURLLoader::Start: ";
    for (std::string line; std::getline(in, line);) {
      const auto load = line.find(loads);
      const bool foreign_load = load != std::string::npos && line.substr(load + loads.size()) != url(page);
      if (foreign_load || line.find(":CONSOLE") != std::string::npos || line.find("Uncaught") != std::string::npos ||
          line.find("Failed to load resource") != std::string::npos)
        problems.push_back(line);
    }
    return problems;
  }

  int profiles_ = 0;
};

TEST_F(ChromiumReport, TheCheckCatchesABrokenPage) {
  // The control: a page with a failing script and a missing image must be flagged, or the real
  // test below would pass for the wrong reason.
  write(dir_ / "broken.html",
             "<!DOCTYPE html><html><body><img src=\"missing.png\"><script>undefined_function();</script>"
             "</body></html>");
  const Rendered page = render(dir_ / "broken.html");
  ASSERT_EQ(page.status, 0) << page.log;
  const std::vector<std::string> problems = page_problems(page.log, dir_ / "broken.html");
  ASSERT_EQ(problems.size(), 2u) << page.log;
  EXPECT_NE(problems[0].find("missing.png"), std::string::npos) << problems[0];
  EXPECT_NE(problems[1].find("Uncaught ReferenceError: undefined_function is not defined"), std::string::npos)
      << problems[1];
}

TEST_F(ChromiumReport, TheReportOpensWithoutErrorsAndShowsTheSummaryTable) {
  const fs::path out = dir_ / "out";
  ASSERT_EQ(qbal({"batch", example, "--out", out.string(), "--theta-deg", "0:360"}).exit_code, 0);
  const Rendered page = render(out / "report.html");
  ASSERT_EQ(page.status, 0) << page.log;
  const std::vector<std::string> problems = page_problems(page.log, out / "report.html");
  EXPECT_TRUE(problems.empty()) << problems.front();
  EXPECT_NE(page.log.find("FileURLLoader::Start: " + url(out / "report.html")), std::string::npos)
      << "the log shows the page's own load, so the check above is looking at the right lines";
  EXPECT_NE(page.dom.find("<table id=\"summary\">"), std::string::npos) << page.dom.substr(0, 2000);
  EXPECT_NE(page.dom.find("<td>9</td>"), std::string::npos) << "the good-row count";
  EXPECT_NE(page.dom.find("<table id=\"worst-cases\">"), std::string::npos);
  EXPECT_NE(page.dom.find("<table id=\"bad-rows\">"), std::string::npos);
  EXPECT_NE(page.dom.find("<svg"), std::string::npos) << "the plots, inline";
  // Self-contained: nothing is fetched from anywhere.
  const std::string html = slurp(out / "report.html");
  for (const char* external : {"src=", "href=\"http", "<link", "@import", "url(http"})
    EXPECT_EQ(html.find(external), std::string::npos) << external;
}

}  // namespace

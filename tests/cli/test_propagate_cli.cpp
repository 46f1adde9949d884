// `qbal propagate` as a designer runs it: the Cartesian referee with SRP alone and with the
// re-planned switched charge, the drifts it prints and records, its CSVs and picture, and its
// refusals (nothing printed, nothing written).
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/workflow_cli.hpp"

namespace {

using namespace workflow_cli;
using json = nlohmann::json;

// The worked point of docs/charge_profiles.md, h = 0.7 rad and g = 1.1 rad in degrees.
std::vector<std::string> worked_point(const fs::path& out, std::vector<std::string> extra) {
  std::vector<std::string> args{"propagate", "--preset",      "leo",        "--e",     "0.05",
                                "--h-deg",   "40.10704565915762", "--g-deg", "63.02535746439056", "--dipole",
                                "paper",     "--out",         out.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

double si(const json& rates, const char* element) { return rates.at(element).at("si").get<double>(); }

// The referee, as a user sees it: over 20 LEO orbits the held h and g move by under 3% of
// SRP's own drift, and a, e and i drift as the plans predict, to 3%.
TEST(PropagateCli, TheChargeHoldsWhatItPromises) {
  const ScratchDir dir;
  const CliRun r = qbal(worked_point(dir / "run", {"--orbits", "20"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json record = json::parse(slurp(dir / "run" / "propagate.json"));
  const json& alone = record.at("measured").at("srp_alone");
  const json& with = record.at("measured").at("srp_and_charge");
  const json& predicted = record.at("predicted").at("srp_and_charge");
  for (const char* held : {"h", "g"}) {
    EXPECT_NE(si(alone, held), 0.0);
    EXPECT_LT(std::abs(si(with, held)), 0.03 * std::abs(si(alone, held))) << held;
  }
  for (const char* free : {"a", "e", "i"})
    EXPECT_NEAR(si(with, free), si(predicted, free), 0.03 * std::abs(si(predicted, free))) << free;
  // SRP alone drifts g as predicted (the referee's own check).
  EXPECT_NEAR(si(alone, "g"), si(record.at("predicted").at("srp_alone"), "g"),
              0.03 * std::abs(si(alone, "g")));
  EXPECT_EQ(record.at("dipole"), "paper");
  EXPECT_EQ(record.at("shadow"), "none");
  EXPECT_EQ(record.at("objective"), "switched:h+g");
  EXPECT_EQ(alone.at("h").at("user_unit"), "deg/yr");
  EXPECT_EQ(alone.at("a").at("user_unit"), "m/day");
  // The table says the same.
  EXPECT_NE(r.out.find("dipole: paper (m = +z)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("held: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("deg/yr"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("wrote "), std::string::npos) << r.out;
}

// The CSVs: S osculating samples an orbit for each run from the orbit as given, the charge applied
// at each (none with SRP alone, +-peak with it), and each orbit's average of its samples.
TEST(PropagateCli, CsvsHoldTheOsculatingAndAveragedElements) {
  const ScratchDir dir;
  const CliRun r = qbal(worked_point(dir / "run", {"--orbits", "4", "--samples-per-orbit", "12", "--sun", "fixed"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Csv osc = read_csv(dir / "run" / "osculating.csv");
  EXPECT_EQ(osc.columns, (std::vector<std::string>{"run", "time_s", "time_day", "a_km", "e", "i_deg", "h_deg", "g_deg",
                                                   "M_deg", "q_C_kg"}));
  ASSERT_EQ(osc.rows.size(), 2u * (4u * 12u + 1u));
  const json record = json::parse(slurp(dir / "run" / "propagate.json"));
  const double least = record.at("peak_C_kg").at("least").get<double>();
  const double largest = record.at("peak_C_kg").at("largest").get<double>();
  EXPECT_GT(least, 0.0);
  for (std::size_t k = 0; k < osc.rows.size(); ++k) {
    const auto& row = osc.rows[k];
    const bool alone = k < osc.rows.size() / 2;
    EXPECT_EQ(row[0], alone ? "srp_alone" : "srp_and_charge") << k;
    const double q = std::abs(std::stod(row[9]));
    if (alone) EXPECT_EQ(q, 0.0) << k;
    else EXPECT_TRUE(q >= least * (1 - 1e-12) && q <= largest * (1 + 1e-12)) << k << ": " << q;
  }
  for (const std::size_t first : {std::size_t{0}, osc.rows.size() / 2}) {
    EXPECT_EQ(std::stod(osc.rows[first][1]), 0.0);
    EXPECT_NEAR(std::stod(osc.rows[first][3]), 7100.0, 1e-9);
    EXPECT_NEAR(std::stod(osc.rows[first][7]), 63.02535746439056, 1e-9);
  }
  const Csv avg = read_csv(dir / "run" / "averaged.csv");
  EXPECT_EQ(avg.columns,
            (std::vector<std::string>{"run", "orbit", "time_s", "time_day", "a_km", "e", "i_deg", "h_deg", "g_deg"}));
  ASSERT_EQ(avg.rows.size(), 2u * 4u);
  // Orbit 2 of the charged run: the mean of its 12 samples, at the middle of its period.
  const std::size_t begin = osc.rows.size() / 2 + 2 * 12;
  double g_mean = 0;
  for (std::size_t k = begin; k < begin + 12; ++k) g_mean += std::stod(osc.rows[k][7]) / 12.0;
  const auto& row = avg.rows[4 + 2];
  EXPECT_EQ(row[0], "srp_and_charge");
  EXPECT_EQ(row[1], "2");
  EXPECT_NEAR(std::stod(row[8]), g_mean, 1e-12 * std::abs(g_mean));
  EXPECT_NEAR(std::stod(row[2]), 0.5 * (std::stod(osc.rows[begin][1]) + std::stod(osc.rows[begin + 12][1])), 1e-6);
  // Every output names its units and settings.
  const std::string preamble = slurp(dir / "run" / "averaged.csv");
  for (const char* named : {"dipole: paper (m = +z)", "shadow: none", "sun fixed at th = 0 deg", "C/kg", "m/s^2"})
    EXPECT_NE(preamble.find(named), std::string::npos) << named;
  EXPECT_EQ(record.at("sun").at("motion"), "fixed");
  EXPECT_EQ(png_size(dir / "run" / "drift.png"), std::pair(1000u, 1100u));
  expect_svg(dir / "run" / "drift.svg", 1000, 1100);
}

TEST(PropagateCli, NoPictureWritesTheDataAlone) {
  const ScratchDir dir;
  const CliRun r = qbal(worked_point(dir / "run", {"--orbits", "2", "--no-picture", "--json"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(names_in(dir / "run"), (std::vector<std::string>{"averaged.csv", "osculating.csv", "propagate.json"}));
  EXPECT_EQ(json::parse(r.out), json::parse(slurp(dir / "run" / "propagate.json")));
}

// Each bad setting names its flag, prints nothing and writes nothing; a failing gnuplot leaves
// no file either.
TEST(PropagateCli, RefusalsAndFailuresWriteNothing) {
  const ScratchDir dir;
  const fs::path out = dir / "run";
  for (const auto& [extra, flag] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--theta-deg", "0:360"}, "--theta-deg"},
           {{"--orbits", "31"}, "--orbits"},
           {{"--orbits", "1"}, "--orbits"},
           {{"--orbits-per-plan", "1"}, "--orbits-per-plan"},
           {{"--samples-per-orbit", "7"}, "--samples-per-orbit"},
           {{"--orbits", "100000", "--samples-per-orbit", "1000"}, "--samples-per-orbit"},  // 1e8 samples
           {{"--sun", "sideways"}, "--sun"},
           {{"--hold", "a,e,i,h,g"}, "--hold"},
           {{"--hold", "h,g", "--charge", "constant"}, "--hold"},
           {{"--shadow", "umbral"}, "--shadow"},
           {{"--i-deg", "0"}, "--i-deg"}}) {
    const CliRun r = qbal(worked_point(out, extra));
    EXPECT_EQ(r.exit_code, 2) << flag << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_NE(r.err.find(flag + " = "), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << flag;
  }
  make_failing_gnuplot(dir / "bin");
  const CliRun failing = qbal(worked_point(out, {"--orbits", "2"}), path_first(dir / "bin"));
  EXPECT_EQ(failing.exit_code, 3) << failing.err;
  EXPECT_TRUE(failing.out.empty()) << failing.out;
  EXPECT_TRUE(files_in(out).empty());
}

// A problem file instead of the flags: a fixed orbit is run as it stands, with the file's dipole,
// R_c, sun and objective; a box is run at the optimum qbal optimize finds in it (the designer's
// next question: does it hold?). The orbit flags are refused beside a file, and so is an objective
// that no one history applies.
TEST(PropagateCli, AProblemFileGivesTheOrbitOrItsOptimum) {
  const ScratchDir dir;
  // Every setting the file carries differs from the flags' defaults: R_c, the dipole, the sun.
  write(dir / "fixed.toml",
        "name = \"worked point\"\ndipole = \"paper\"\n[environment]\nsrp_accel_m_s2 = 5e-5\nsun_longitude_deg = [10, 40]\n"
        "[orbit]\na_km = 7100\ne = 0.05\ni_deg = 45\nh_deg = 40.10704565915762\ng_deg = 63.02535746439056\n"
        "[objective]\nhold = [\"h\", \"g\"]\ncharge = \"switched\"\n");
  const CliRun fixed = qbal({"propagate", (dir / "fixed.toml").string(), "--orbits", "20", "--no-picture", "--out",
                             (dir / "fixed").string()});
  ASSERT_EQ(fixed.exit_code, 0) << fixed.err;
  const json record = json::parse(slurp(dir / "fixed" / "propagate.json"));
  EXPECT_NE(record.at("orbit_from").get<std::string>().find("(its fixed orbit)"), std::string::npos);
  EXPECT_EQ(record.at("dipole"), "paper");
  EXPECT_NEAR(record.at("orbit").at("a_km").get<double>(), 7100.0, 1e-9);
  // The same run as the flags give it: the charge holds h and g.
  const json& alone = record.at("measured").at("srp_alone");
  const json& with = record.at("measured").at("srp_and_charge");
  for (const char* held : {"h", "g"}) EXPECT_LT(std::abs(si(with, held)), 0.03 * std::abs(si(alone, held))) << held;
  const CliRun flags =
      qbal(worked_point(dir / "flags", {"--orbits", "20", "--no-picture", "--srp-accel", "5e-5", "--theta-deg", "10"}));
  ASSERT_EQ(flags.exit_code, 0) << flags.err;
  EXPECT_EQ(json::parse(slurp(dir / "flags" / "propagate.json")).at("measured"), record.at("measured"));

  const std::string box = std::string(QBAL_SOURCE_DIR) + "/problems/leo_hold_node_perigee.toml";
  const CliRun optimum = qbal({"propagate", box, "--orbits", "2", "--no-picture", "--out", (dir / "box").string()});
  ASSERT_EQ(optimum.exit_code, 0) << optimum.err;
  EXPECT_NE(optimum.out.find("the optimum qbal optimize finds in its box"), std::string::npos) << optimum.out;
  const CliRun optimized = qbal({"optimize", box, "--json"});
  ASSERT_EQ(optimized.exit_code, 0) << optimized.err;
  const json propagated = json::parse(slurp(dir / "box" / "propagate.json")).at("orbit");
  for (const char* key : {"a_km", "e", "i_deg", "h_deg", "g_deg"})
    EXPECT_NEAR(propagated.at(key).get<double>(), json::parse(optimized.out).at("orbit").at(key).get<double>(),
                1e-12 * std::max(1.0, std::abs(propagated.at(key).get<double>())))
        << key;

  for (const std::string flag : {"--preset", "--dipole", "--a-km", "--e", "--i-deg", "--h-deg", "--g-deg",
                                 "--srp-accel", "--theta-deg", "--hold", "--charge", "--shadow"}) {
    const std::string value = flag == "--preset" ? "leo" : flag == "--dipole" ? "paper" : flag == "--hold" ? "h"
                              : flag == "--charge" ? "constant" : flag == "--shadow" ? "none" : "1";
    const std::vector<std::string> args{"propagate", box, flag, value, "--out", (dir / "refused").string()};
    const CliRun r = qbal(args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(flag + " = given with a problem file is not allowed"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "refused"));
  }
  write(dir / "larger.toml", "name = \"comparison\"\n[environment]\nsrp_accel_m_s2 = 9.2e-5\nsun_longitude_deg = 0\n[orbit]\na_km = 7100\ne = 0.05\ni_deg = 45\nh_deg = 40\ng_deg = 63\n"
                             "[objective]\nminimize = \"larger_single_element_charge\"\n");
  const CliRun larger = qbal({"propagate", (dir / "larger.toml").string(), "--out", (dir / "refused").string()});
  EXPECT_EQ(larger.exit_code, 2) << larger.err;
  EXPECT_NE(larger.err.find("larger_single_element_charge is not allowed"), std::string::npos) << larger.err;
  EXPECT_FALSE(fs::exists(dir / "refused"));
  // What the run refuses of a file's orbit or held set is named by the file's key, not by a flag.
  const std::string setting = "[environment]\nsrp_accel_m_s2 = 9.2e-5\nsun_longitude_deg = 0\n";
  write(dir / "circular.toml", "name = \"circular\"\n" + setting +
                                   "[orbit]\na_km = 7100\ne = 0\ni_deg = 45\nh_deg = 40\ng_deg = 63\n");
  // A constant charge has no authority over a: its Lorentz rate averages to zero.
  write(dir / "hold_a.toml", "name = \"hold a\"\n" + setting +
                                 "[orbit]\na_km = 7100\ne = 0.05\ni_deg = 45\nh_deg = 40\ng_deg = 63\n"
                                 "[objective]\nhold = [\"a\"]\ncharge = \"constant\"\n");
  for (const auto& [file, refusal] : std::vector<std::pair<std::string, std::string>>{
           {"circular.toml", "circular.toml: orbit.e = 0 is not allowed"},
           {"hold_a.toml", "hold_a.toml: objective.hold = a is not allowed"}}) {
    const CliRun r = qbal({"propagate", (dir / file).string(), "--out", (dir / "refused").string()});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(refusal), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "refused"));
  }
}

}  // namespace

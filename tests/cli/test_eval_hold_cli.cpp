// `qbal eval --hold ...` as a user runs it: the least-peak charge profile block, its refusals, and
// the profile written by --profile FILE (CSV and picture), or nothing when it cannot be.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "cli/workflow_cli.hpp"

namespace {

using namespace workflow_cli;

// The worked point of docs/charge_profiles.md: h = 0.7 rad and g = 1.1 rad in degrees.
std::vector<std::string> worked_point(std::vector<std::string> extra) {
  std::vector<std::string> args = {"eval",  "--dipole",      "paper",   "--a-km",     "7100",   "--e",
                                   "0.05",  "--i-deg",       "45",      "--h-deg",    "40.10704565915762", "--g-deg",
                                   "63.02535746439056", "--srp-accel", "9.2e-5", "--theta-deg", "0"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

TEST(EvalHoldCli, PrintsTheSwitchedProfile) {
  const auto r = qbal(worked_point({"--hold", "h,g"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("hold h,g with a switched charge"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("least peak |q|          0.0001221544 C/kg"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("switches at M           89.804"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("fraction of orbit at +t 0.5711"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("m/day"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("deg/yr)   held"), std::string::npos) << r.out;
}

TEST(EvalHoldCli, ConstantAndUnholdable) {
  const auto constant = qbal(worked_point({"--hold", "g", "--charge", "constant"}));
  ASSERT_EQ(constant.exit_code, 0) << constant.err;
  EXPECT_NE(constant.out.find("constant along the orbit"), std::string::npos) << constant.out;
  const auto all = qbal(worked_point({"--hold", "a,e,i,h,g"}));
  ASSERT_EQ(all.exit_code, 0) << all.err;
  EXPECT_NE(all.out.find("unholdable (energy_momentum)"), std::string::npos) << all.out;
}

TEST(EvalHoldCli, RefusalsNameTheFlagAndPrintNothing) {
  for (const auto& extra : std::vector<std::vector<std::string>>{{"--hold", "h,g", "--charge", "constant"},
                                                                  {"--hold", "h,x"},
                                                                  {"--hold", ""},  // was ignored
                                                                  {"--hold", "h,"},
                                                                  {"--hold", "h", "--charge", "steady"},
                                                                  {"--hold", "h", "--json"}}) {
    const auto r = qbal(worked_point(extra));
    EXPECT_NE(r.exit_code, 0) << extra[1];
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_NE(r.err.find(extra.size() > 2 && extra[2] == "--charge" && extra[1] == "h" ? "--charge" : "--hold"),
              std::string::npos)
        << r.err;
  }
  const auto empty = qbal(worked_point({"--hold", ""}));
  EXPECT_NE(empty.err.find("--hold = (empty) is not allowed: "), std::string::npos) << empty.err;
  const auto constant = qbal(worked_point({"--hold", "h,g", "--charge", "constant"}));
  EXPECT_NE(constant.err.find("--hold = h,g is not allowed: exactly one element with --charge constant (a constant "
                              "charge holds one element; --charge switched holds several)"),
            std::string::npos)
      << constant.err;
}

// SRP's rate of the node (column 0) or the perigee (1), rad/s, as the table prints it.
double srp_rate(const std::string& out, int column) {
  const std::string label = "SRP rate (rad/s, at lo)";
  const std::size_t at = out.find(label);
  if (at == std::string::npos) {
    ADD_FAILURE() << "no \"" << label << "\" row in\n" << out;
    return 0;
  }
  std::istringstream row(out.substr(at + label.size()));
  double node = 0, perigee = 0;
  row >> node >> perigee;
  return column == 0 ? node : perigee;
}

// The worked point's switched history, as the designer's file: the least peak and the switches of
// docs/charge_profiles.md, and a history that, averaged over the CSV's own rows, cancels SRP's drift
// of h and g as the table prints it. The picture beside it.
TEST(EvalHoldCli, ProfileWritesTheHistoryThatHoldsBoth) {
  const ScratchDir dir;
  const fs::path csv = dir / "designs" / "worked.csv";
  const auto r = qbal(worked_point({"--hold", "h,g", "--profile", csv.string()}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote " + csv.string()), std::string::npos) << r.out;
  const ProfileCsv p = read_profile_csv(csv);
  EXPECT_EQ(p.csv.columns,
            (std::vector<std::string>{"M_deg", "q_C_kg", "Gamma_h_rad_s_per_C_kg", "Gamma_g_rad_s_per_C_kg"}));
  EXPECT_NEAR(p.peak_C_kg, 1.221544e-4, 1e-6 * 1.221544e-4);
  ASSERT_EQ(p.switches_deg.size(), 2u);
  // The figures come from an LP on 4096 samples of M, 0.088 deg apart.
  EXPECT_NEAR(p.switches_deg[0], 89.79, 0.015);
  EXPECT_NEAR(p.switches_deg[1], 244.17, 0.015);
  // And the switches the table prints, to its 4 decimals.
  const std::size_t line = r.out.find("switches at M");
  ASSERT_NE(line, std::string::npos) << r.out;
  std::istringstream printed(r.out.substr(line + std::string("switches at M").size()));
  double first = 0, second = 0;
  char comma = 0;
  printed >> first >> comma >> second;
  EXPECT_NEAR(p.switches_deg[0], first, 5.1e-5);
  EXPECT_NEAR(p.switches_deg[1], second, 5.1e-5);
  EXPECT_GT(std::stod(p.csv.rows[0][1]), 0.0);  // +t* at perigee, as printed
  // Trapezoids on 0.5 deg of M: a relative error of about 1e-5 of the averaged |q Gamma|.
  for (const auto& [column, srp] : {std::pair{"Gamma_h_rad_s_per_C_kg", srp_rate(r.out, 0)},
                                    std::pair{"Gamma_g_rad_s_per_C_kg", srp_rate(r.out, 1)}}) {
    EXPECT_NE(srp, 0.0) << r.out;
    EXPECT_NEAR(time_average_of_q_times(p, column), -srp, 1e-4 * std::abs(srp)) << column;
  }
  const std::string preamble = slurp(csv).substr(0, slurp(csv).find("M_deg,"));
  for (const char* named : {"dipole: paper (m = +z)", "shadow: none", "objective: switched:h+g", "C/kg",
                            "rad/s per C/kg", "\"srp_accel_m_s2\":9.2e-05", "a = 7100 km"})
    EXPECT_NE(preamble.find(named), std::string::npos) << named << " not in\n" << preamble;
  EXPECT_EQ(png_size(dir / "designs" / "worked.png"), std::pair(1000u, 650u));
  expect_svg(dir / "designs" / "worked.svg", 1000, 650);
  EXPECT_EQ(names_in(dir / "designs"), (std::vector<std::string>{"worked.csv", "worked.png", "worked.svg"}));
}

// A constant charge holding g: one row per 0.5 deg, no switch, the balancing charge q_g of the table.
TEST(EvalHoldCli, ProfileOfAConstantCharge) {
  const ScratchDir dir;
  const auto r = qbal(worked_point({"--hold", "g", "--charge", "constant", "--profile", (dir / "g.csv").string()}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ProfileCsv p = read_profile_csv(dir / "g.csv");
  EXPECT_TRUE(p.switches_deg.empty());
  EXPECT_EQ(p.csv.rows.size(), 721u);
  EXPECT_EQ(p.csv.columns, (std::vector<std::string>{"M_deg", "q_C_kg", "Gamma_g_rad_s_per_C_kg"}));
  EXPECT_NEAR(std::stod(p.csv.rows[0][1]), 4.707687e-4, 1e-6 * 4.707687e-4);
  EXPECT_NEAR(time_average_of_q_times(p, "Gamma_g_rad_s_per_C_kg"), -srp_rate(r.out, 1), 1e-4 * std::abs(srp_rate(r.out, 1)));
}

// Holding a with h and g: a's column in m/s per C/kg, and the history drives a at SRP's sunlit
// secular rate of a reversed, which is zero.
TEST(EvalHoldCli, ProfileHoldingTheSemiMajorAxis) {
  const ScratchDir dir;
  const auto r = qbal(worked_point({"--hold", "a,h,g", "--profile", (dir / "ahg.csv").string()}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ProfileCsv p = read_profile_csv(dir / "ahg.csv");
  EXPECT_EQ(p.csv.columns, (std::vector<std::string>{"M_deg", "q_C_kg", "Gamma_a_m_s_per_C_kg", "Gamma_h_rad_s_per_C_kg",
                                                     "Gamma_g_rad_s_per_C_kg"}));
  EXPECT_NEAR(p.peak_C_kg, 1.333806e-4, 1e-6 * 1.333806e-4);  // the figure for a, h, g
  double driven = 0;  // the average of |q Gamma_a|, the scale the cancellation is judged on
  const std::size_t a = p.csv.column("Gamma_a_m_s_per_C_kg");
  for (const auto& row : p.csv.rows) driven += std::abs(std::stod(row[1]) * std::stod(row[a])) / static_cast<double>(p.csv.rows.size());
  EXPECT_GT(driven, 0.0);
  EXPECT_LT(std::abs(time_average_of_q_times(p, "Gamma_a_m_s_per_C_kg")), 1e-4 * driven);
}

// Each way --profile can be wrong names the flag at fault, prints nothing and writes nothing; a
// failing gnuplot leaves the files of an earlier run as they were.
TEST(EvalHoldCli, ProfileRefusalsAndFailuresWriteNothing) {
  const ScratchDir dir;
  fs::create_directories(dir / "taken.csv");
  fs::create_directories(dir / "picture_taken.png");
  write(dir / "a_file", "keep");
  const std::string file = (dir / "out" / "q.csv").string();
  for (const auto& [extra, flag, why] : std::vector<std::tuple<std::vector<std::string>, std::string, std::string>>{
           {{"--profile", file}, "--profile", "with --hold"},
           {{"--hold", "h,g", "--profile", (dir / "out" / "q.txt").string()}, "--profile", "NAME.csv"},
           {{"--hold", "h,g", "--profile", (dir / "out" / ".csv").string()}, "--profile", "NAME.csv"},
           {{"--hold", "h,g", "--profile", (dir / "taken.csv").string()}, "--profile", "taken.csv is a directory"},
           {{"--hold", "h,g", "--profile", (dir / "picture_taken.csv").string()}, "--profile",
            "picture_taken.png is a directory"},
           {{"--hold", "h,g", "--profile", (dir / "a_file" / "q.csv").string()}, "--profile", "a file in a directory"},
           {{"--hold", "a,e,i,h,g", "--profile", file}, "--hold", "(here it is energy_momentum"}}) {
    const auto r = qbal(worked_point(extra));
    EXPECT_EQ(r.exit_code, 2) << why << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_NE(r.err.find(flag + " = "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(why), std::string::npos) << r.err;
    EXPECT_EQ(names_in(dir.path()), (std::vector<std::string>{"a_file", "picture_taken.png", "taken.csv"})) << why;
  }
  const auto first = qbal(worked_point({"--hold", "h,g", "--profile", file}));
  ASSERT_EQ(first.exit_code, 0) << first.err;
  std::vector<std::string> before;
  for (const char* name : {"q.csv", "q.png", "q.svg"}) before.push_back(slurp(dir / "out" / name));
  make_failing_gnuplot(dir / "bin");
  const auto failing = qbal(worked_point({"--hold", "h", "--charge", "constant", "--profile", file}), path_first(dir / "bin"));
  EXPECT_EQ(failing.exit_code, 3) << failing.err;
  EXPECT_TRUE(failing.out.empty()) << failing.out;
  EXPECT_EQ(names_in(dir / "out"), (std::vector<std::string>{"q.csv", "q.png", "q.svg"}));
  for (std::size_t k = 0; k < before.size(); ++k)
    EXPECT_EQ(slurp(dir / "out" / std::vector<std::string>{"q.csv", "q.png", "q.svg"}[k]), before[k]) << k;
}

}  // namespace

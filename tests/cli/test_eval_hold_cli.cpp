// `qbal eval --hold ...` as a user runs it: the least-peak charge profile block, its refusals.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cli/workflow_cli.hpp"

namespace {

using workflow_cli::qbal;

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

}  // namespace

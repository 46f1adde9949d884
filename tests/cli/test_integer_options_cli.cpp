// Integer options and columns as typed: a sign, a fraction or an overflow is refused (exit 2) with
// a message naming the flag or column, the text as typed and the range, never wrapped to 2^64 - 1
// or saturated; every count has a ceiling, so that a huge one is refused before it allocates.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cli/workflow_cli.hpp"

namespace {

using namespace workflow_cli;

const std::string problems = std::string(QBAL_SOURCE_DIR) + "/problems/";
const std::string leo = problems + "leo_paper.toml";

struct Refusal {
  std::vector<std::string> args;
  std::string message;  // the whole of stderr's error line, after "qbal: error: "
};

void expect_refused(const Refusal& r) {
  const CliRun run = qbal(r.args);
  std::string command;
  for (const auto& a : r.args) command += a + " ";
  EXPECT_EQ(run.exit_code, 2) << command << "\n" << run.err;
  EXPECT_EQ(run.err, "qbal: error: " + r.message + "\n") << command;
  EXPECT_EQ(run.out, "") << command;
}

TEST(IntegerOptionsCli, NegativeOverflowingAndOversizedValuesAreRefused) {
  ScratchDir dir;
  write(dir / "cases.csv", "a_km,e,i_deg,h_deg,g_deg\n7100,0.05,45,40,63\n");
  const std::string cases = (dir / "cases.csv").string(), out = (dir / "out").string();
  const std::string seed_range = "a whole number from 0 to 9223372036854775807";
  for (const Refusal& r : std::vector<Refusal>{
           // Negative values of unsigned options: refused, not wrapped to 2^64 - 1.
           {{"optimize", problems + "leo_least_peak.toml", "--seed", "-1"}, "--seed = -1 is not allowed: " + seed_range},
           {{"limits", leo, "--q-max", "1e-5:0.1", "--seed=-1"}, "--seed = -1 is not allowed: " + seed_range},
           {{"batch", cases, "--optimize", "--seed", "-1", "--out", out}, "--seed = -1 is not allowed: " + seed_range},
           {{"batch", cases, "--worst", "-1", "--out", out}, "--worst = -1 is not allowed: a whole number from 0 to 100000"},
           {{"batch", cases, "--json-max-rows=-1", "--out", out},
            "--json-max-rows = -1 is not allowed: a whole number from 0 to 100000000"},
           {{"batch", cases, "--threads", "-2", "--out", out},
            "--threads = -2 is not allowed: a whole number from 0 to 1024 (0: one per hardware thread)"},
           {{"map", leo, "--x", "e", "--y", "g_deg", "--nx", "-5", "--out", out},
            "--nx = -5 is not allowed: a whole number from 2 to 2000000"},
           {{"map", leo, "--x", "e", "--y", "g_deg", "--ny=-0", "--out", out},
            "--ny = -0 is not allowed: a whole number from 2 to 2000000"},
           // Overflowing values: refused, not saturated.
           {{"optimize", problems + "leo_least_peak.toml", "--seed", "99999999999999999999999"},
            "--seed = 99999999999999999999999 is not allowed: a whole number from 0 to 9223372036854775807"},
           // 2^63: one past a TOML integer, which is what problem files hold seeds in.
           {{"optimize", problems + "leo_least_peak.toml", "--seed", "9223372036854775808"},
            "--seed = 9223372036854775808 is not allowed: a whole number from 0 to 9223372036854775807"},
           {{"batch", cases, "--threads", "99999999999999999999", "--out", out},
            "--threads = 99999999999999999999 is not allowed: a whole number from 0 to 1024 (0: one per hardware thread)"},
           {{"map", leo, "--x", "e", "--y", "g_deg", "--threads", "18446744073709551616", "--out", out},
            "--threads = 18446744073709551616 is not allowed: a whole number from 0 to 1024 (0: one per core)"},
           {{"limits", leo, "--q-max", "1e-5:0.1", "--steps", "4294967298", "--out", out},
            "--steps = 4294967298 is not allowed: a whole number from 2 to 100000"},
           {{"limits", leo, "--q-max", "1e-5:0.1", "--steps", "1.5", "--out", out},
            "--steps = 1.5 is not allowed: a whole number from 2 to 100000"},
           // Counts that would allocate without end (std::bad_alloc, exit 3, before): refused by their ceiling.
           {{"region", leo, "--vary", "e", "--scan", "2000000000"},
            "--scan = 2000000000 is not allowed: a whole number from 2 to 10000000"},
           {{"batch", cases, "--threads", "4294967295", "--out", out},
            "--threads = 4294967295 is not allowed: a whole number from 0 to 1024 (0: one per hardware thread)"},
           {{"map", leo, "--x", "e", "--y", "g_deg", "--nx", "2000001", "--out", out},
            "--nx = 2000001 is not allowed: a whole number from 2 to 2000000"},
           {{"limits", leo, "--q-max", "1e-5:0.1", "--samples", "5000001", "--out", out},
            "--samples = 5000001 is not allowed: a whole number from 1 to 5000000"},
           {{"batch", cases, "--worst", "100001", "--out", out},
            "--worst = 100001 is not allowed: a whole number from 0 to 100000"},
       })
    expect_refused(r);
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// The bounds themselves are taken (a '+' too): the options still parse what they did.
TEST(IntegerOptionsCli, ValuesInRangeAreTaken) {
  const CliRun run = qbal({"region", leo, "--vary", "e", "--scan", "+2", "--json"});
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("\"scan_points\": 2"), std::string::npos) << run.out;
}

// A seed column of a cases file: the row is refused naming the column and the text; the batch goes on.
TEST(IntegerOptionsCli, SeedColumnOutsideItsRangeIsTheRowsError) {
  ScratchDir dir;
  write(dir / "cases.csv",
        "name,a_km,e,i_deg,h_deg,g_deg,seed\n"
        "negative,7100,0.05,45,40,63,-3\n"
        "two_to_63,7100,0.05,45,40,63,9223372036854775808\n");
  const CliRun run = qbal({"batch", (dir / "cases.csv").string(), "--optimize", "--out", (dir / "out").string()});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  // The error is the last column, quoted for its comma.
  const std::string results = slurp(dir / "out" / "results.csv");
  const std::string allowed = " is not allowed: an integer in [0, 2^63)\"\n";
  EXPECT_EQ(count_of(results, ",\"seed = -3" + allowed), 1u) << results;
  EXPECT_EQ(count_of(results, ",\"seed = 9223372036854775808" + allowed), 1u) << results;
}

}  // namespace

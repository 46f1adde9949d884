// What the user wrote, as every front's error shows it: a binary cases header and a huge flag
// value (100 kB: an argument holds at most 128 kB) come back escaped and cut to one readable line,
// and a NUL no longer ends the message.
#include <gtest/gtest.h>

#include <string>

#include "cli/workflow_cli.hpp"

namespace {

using namespace workflow_cli;

TEST(ErrorTextCli, ABinaryCasesHeaderIsEscaped) {
  ScratchDir dir;
  write(dir / "cases.csv", std::string("\x89PNG\x1A\0\0\0\rIHDR\x1B[2J,e\n7100,0.05\n", 29));
  const CliRun run = qbal({"batch", (dir / "cases.csv").string(), "--out", (dir / "out").string()});
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("header = \\x89PNG\\x1A\\x00\\x00\\x00\\x0DIHDR\\x1B[2J,e is not allowed"), std::string::npos) << run.err;
  EXPECT_EQ(run.err.find('\x1B'), std::string::npos) << run.err;
  EXPECT_EQ(count_of(run.err, "\n"), 1u) << run.err;
}

TEST(ErrorTextCli, AHugeValueIsCutToOneLine) {
  const std::string huge(100000, '9');
  const CliRun run = qbal({"eval", "--preset", "leo", "--e", "0.05", "--h-deg", "40", "--g-deg", "63", "--theta-deg",
                           huge + ":x"});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_LT(run.err.size(), 600u) << run.err.substr(0, 600);
  EXPECT_NE(run.err.find("--theta-deg = 9999"), std::string::npos) << run.err.substr(0, 600);
  EXPECT_NE(run.err.find("... (100002 bytes in all)"), std::string::npos) << run.err.substr(0, 600);
}

// CLI11's own messages quote the arguments too (main.cpp shows them the same way).
TEST(ErrorTextCli, AnArgumentTheParserCannotPlaceIsEscaped) {
  const CliRun run = qbal({"eval", "\x1B[2Jjunk"});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(run.err.find('\x1B'), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("\\x1B[2Jjunk"), std::string::npos) << run.err;
}

}  // namespace

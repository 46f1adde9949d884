// What `--help` shows a newcomer: the top level lists the verbs one line each and fits a screen;
// every verb's option lines keep each name apart from its description; h is named as the RAAN.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include "cli/workflow_cli.hpp"

namespace {

using namespace workflow_cli;

const std::vector<std::string> verbs = {"eval", "batch", "map", "region", "figures", "limits", "optimize", "propagate"};

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(HelpCli, TheTopLevelListsEachVerbOnOneLineAndFitsAScreen) {
  const CliRun run = qbal({"--help"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::vector<std::string> lines = lines_of(run.out);
  EXPECT_LE(lines.size(), 30u) << run.out;
  for (const std::string& line : lines) EXPECT_LE(line.size(), 80u) << "wraps on an 80-column terminal: " << line;
  for (const std::string& verb : verbs) {
    std::size_t found = 0;
    for (const std::string& line : lines)
      if (line.rfind("  " + verb + " ", 0) == 0) ++found;
    EXPECT_EQ(found, 1u) << verb << "\n" << run.out;
  }
  EXPECT_NE(one_line(run.out).find("qbal map --help"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("RAAN"), std::string::npos) << run.out;
}

TEST(HelpCli, NoOptionNameRunsIntoItsDescription) {
  // CLI11's name column is 30 characters wide. A name of 29 left one space, and the description
  // ran on from column 30 as if part of it: limits --help printed "--range TEXT Needs: --sweep
  // LO:HI for --sweep". Its mark: a name character at column 28, a space, a character at 30.
  const auto run_together = [](const std::string& line) {
    return line.rfind("  -", 0) == 0 && line.size() > 30 && line[28] != ' ' && line[29] == ' ' && line[30] != ' ';
  };
  for (const std::string& verb : verbs) {
    const CliRun run = qbal({verb, "--help"});
    ASSERT_EQ(run.exit_code, 0) << verb << ": " << run.err;
    for (const std::string& line : lines_of(run.out)) EXPECT_FALSE(run_together(line)) << verb << ": " << line;
  }
}

TEST(HelpCli, EveryVerbsHelpFitsAHundredColumnsAndUsesThem) {
  for (const std::string& verb : verbs) {
    const CliRun run = qbal({verb, "--help"});
    ASSERT_EQ(run.exit_code, 0) << verb << ": " << run.err;
    const std::vector<std::string> lines = lines_of(run.out);
    EXPECT_GT(lines.size(), 10u) << verb;
    std::size_t widest = 0;
    for (const std::string& line : lines) {
      EXPECT_LE(line.size(), 100u) << verb << " --help wraps on a 100-column terminal: " << line;
      widest = std::max(widest, line.size());
    }
    // Reflowed to 100, not to the top level's 80.
    EXPECT_GT(widest, 90u) << verb << "\n" << run.out;
  }
}

TEST(HelpCli, AVerbsHelpDoesNotEndPointingToItself) {
  const CliRun run = qbal({"eval", "--help"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out.find("Each verb's --help"), std::string::npos) << run.out;
  EXPECT_NE(one_line(qbal({"--help"}).out).find("Each verb's --help"), std::string::npos);
}

TEST(HelpCli, EveryVerbThatReadsAProblemFileNamesItAlike) {
  for (const std::string verb : {"map", "region", "limits", "optimize"}) {
    const CliRun run = qbal({verb, "--help"});
    ASSERT_EQ(run.exit_code, 0) << verb << ": " << run.err;
    // optimize takes several, one after the other.
    const std::string files = verb == "optimize" ? "FILE..." : "FILE";
    EXPECT_NE(run.out.find("Usage: qbal " + verb + " [OPTIONS] " + files + "\n"), std::string::npos) << run.out;
  }
  const CliRun batch = qbal({"batch", "--help"});
  EXPECT_NE(batch.out.find("Usage: qbal batch [OPTIONS] CASES\n"), std::string::npos) << batch.out;
  const CliRun missing = qbal({"map"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("FILE is required"), std::string::npos) << missing.err;
}

TEST(HelpCli, EvalNamesTheNodeAsTheRaan) {
  const CliRun run = qbal({"eval", "--help"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("RAAN"), std::string::npos) << run.out;
}

}  // namespace

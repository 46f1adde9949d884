// commands.hpp: where a verb writes without --out, and the --out option every such verb shares.
#include "commands.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {

using qbal::cli::output_dir;

TEST(OutputDir, IsTheGivenDirectoryOrTheInputsStemAndTheVerbInTheWorkingDirectory) {
  EXPECT_EQ(output_dir("maps/", "problems/leo_paper.toml", "map"), "maps/");
  EXPECT_EQ(output_dir("", "problems/leo_paper.toml", "map"), "leo_paper-map");
  EXPECT_EQ(output_dir("", "/abs/path/cases_example.csv", "batch"), "cases_example-batch");
  EXPECT_EQ(output_dir("", "leo.v2.toml", "limits"), "leo.v2-limits");
  EXPECT_EQ(output_dir("", "", "figures"), "figures");
}

TEST(OutOption, SaysItsDefaultAndRefusesAnEmptyDirectory) {
  CLI::App app{"qbal"};
  CLI::App* map = app.add_subcommand("map", "map");
  std::string out;
  qbal::cli::add_out_option(*map, out, "FILE");
  const std::string help = map->help();
  EXPECT_NE(help.find("--out DIR"), std::string::npos) << help;
  EXPECT_NE(help.find("(default: <FILE stem>-map in the working directory)"), std::string::npos) << help;
  EXPECT_NO_THROW(app.parse(std::vector<std::string>{"x", "--out", "map"}));  // CLI11 parses argv reversed
  EXPECT_EQ(out, "x");
  try {
    app.parse(std::vector<std::string>{"", "--out", "map"});
    FAIL() << "an empty --out was accepted";
  } catch (const CLI::ValidationError& e) {
    EXPECT_NE(std::string(e.what()).find("an empty DIR names no directory"), std::string::npos) << e.what();
  }
}

}  // namespace

#include "help_format.hpp"

#include <gtest/gtest.h>

namespace {

using qbal::cli::reflow;
using qbal::cli::verb_summary;

TEST(Reflow, JoinsSoftBreaksAndFillsToTheWidth) {
  EXPECT_EQ(reflow("one two three\nfour five", 9), "one two\nthree\nfour five");
  EXPECT_EQ(reflow("one two three four", 100), "one two three four");
  EXPECT_EQ(reflow("", 10), "");
  // Exactly the width fits; one more breaks at the last space within it.
  EXPECT_EQ(reflow("abcd efgh", 9), "abcd efgh");
  EXPECT_EQ(reflow("abcd efghi", 9), "abcd\nefghi");
}

TEST(Reflow, KeepsTheBreaksAroundIndentedAndEmptyLines) {
  EXPECT_EQ(reflow("Evaluate one orbit, for example:\n  qbal eval --e 0.05\nPresets fill the\ncases.", 100),
            "Evaluate one orbit, for example:\n  qbal eval --e 0.05\nPresets fill the cases.");
  EXPECT_EQ(reflow("first\n\nsecond", 100), "first\n\nsecond");
  EXPECT_EQ(reflow("ends with a break\n", 100), "ends with a break\n");
}

TEST(Reflow, AnIndentedLineIsNeverBrokenOrJoined) {
  EXPECT_EQ(reflow("  qbal map problems/leo_paper.toml --x e --y g_deg", 20),
            "  qbal map problems/leo_paper.toml --x e --y g_deg");
  EXPECT_EQ(reflow("  verylongword", 5), "  verylongword");
  EXPECT_EQ(reflow("lead\n  one\n  two\nafter", 100), "lead\n  one\n  two\nafter");
}

TEST(Reflow, KeepsTheBreakAfterASentenceOrALeadAndBeforeAnOption) {
  EXPECT_EQ(reflow("A sentence.\nThe next one\nwraps.", 100), "A sentence.\nThe next one wraps.");
  EXPECT_EQ(reflow("Pipelines:\nauto, ipopt", 100), "Pipelines:\nauto, ipopt");
  EXPECT_EQ(reflow("what the table shows,\n--json prints one object", 100),
            "what the table shows,\n--json prints one object");
}

TEST(Reflow, ARunOfSpacesAtABreakGoesWithIt) {
  EXPECT_EQ(reflow("aaaa  bbbb", 4), "aaaa\nbbbb");
  EXPECT_EQ(reflow("aaaa  bbbb", 5), "aaaa\nbbbb");
  EXPECT_EQ(reflow("ends in a space \nand goes on", 12), "ends in a\nspace and\ngoes on");
}

TEST(Reflow, AWordLongerThanTheWidthStaysWhole) {
  EXPECT_EQ(reflow("a verylongword b", 5), "a\nverylongword\nb");
  EXPECT_EQ(reflow("verylongword", 5), "verylongword");
}

TEST(VerbSummary, EndsAtTheFirstColonOrSentence) {
  EXPECT_EQ(verb_summary("Evaluate one orbit: SRP and Lorentz rates of h and g. Example: qbal eval"), "Evaluate one orbit");
  EXPECT_EQ(verb_summary("Map the peak charge over a grid. Example:\n  qbal map"), "Map the peak charge over a grid");
  EXPECT_EQ(verb_summary("Constraint-limit studies of a problem file. Examples:\n  qbal limits"),
            "Constraint-limit studies of a problem file");
}

TEST(VerbSummary, JoinsASentenceWrappedOverLines) {
  EXPECT_EQ(verb_summary("Find the orbit of a box that needs the least\npeak charge.\nExample"),
            "Find the orbit of a box that needs the least peak charge");
}

TEST(VerbSummary, APeriodInsideASentenceDoesNotEndIt) {
  EXPECT_EQ(verb_summary("Redraw Figures 1-16 (Mostafa et al. 2020, section 7): the charge q_h"),
            "Redraw Figures 1-16 (Mostafa et al. 2020, section 7)");
  EXPECT_EQ(verb_summary("R_c 9.2e-5 m/s^2, a 7100 km. Then more"), "R_c 9.2e-5 m/s^2, a 7100 km");
  EXPECT_EQ(verb_summary("in 0.5 s or so"), "in 0.5 s or so");
  EXPECT_EQ(verb_summary(""), "");
}

TEST(QbalHelpFormatter, AnOptionsNameNeverRunsIntoItsDescription) {
  CLI::App app{"test"};
  app.formatter(std::make_shared<qbal::cli::QbalHelpFormatter>(qbal::cli::verb_help_width));
  std::string sweep, range;
  auto* s = app.add_option("--sweep", sweep, "the element");
  // "  --range TEXT Needs: --sweep" is 29 characters: one short of CLI11's 30-column name field.
  app.add_option("--range", range, "LO:HI of the sweep")->needs(s);
  std::string bare;
  app.add_option("--bare", bare);  // no description: the name alone, unpadded
  const std::string help = app.help();
  EXPECT_EQ(help.find("--sweep LO:HI"), std::string::npos) << help;
  EXPECT_NE(help.find("LO:HI of the sweep"), std::string::npos) << help;
  // The name alone on its line, without a trailing space, and the description under the column.
  EXPECT_NE(help.find("  --range TEXT Needs: --sweep\n                              LO:HI of the sweep\n"),
            std::string::npos)
      << help;
  // A short name keeps its description on its line.
  EXPECT_NE(help.find("  --sweep TEXT                the element\n"), std::string::npos) << help;
  EXPECT_NE(help.find("  --bare TEXT\n"), std::string::npos) << help;
  for (std::size_t at = help.find(" \n"); at != std::string::npos; at = help.find(" \n", at + 1))
    ADD_FAILURE() << "a line ends in a space at " << at << ":\n" << help;
}

}  // namespace

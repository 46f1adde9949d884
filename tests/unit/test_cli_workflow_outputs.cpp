// The staged output set of every workflow (src/cli/workflow_outputs.hpp), and the names every
// output gives the model, the window and the elements.
#include "workflow_outputs.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/workflow_cli.hpp"
#include "qbal/errors.hpp"
#include "qbal/units.hpp"

namespace {

namespace fs = std::filesystem;
using qbal::cli::StagedOutputs;
using workflow_cli::names_in;
using workflow_cli::slurp;

TEST(StagedOutputs, NothingReachesItsNameBeforeCommitThenEveryFileDoes) {
  const workflow_cli::ScratchDir dir;
  const fs::path out = dir / "out";
  {
    StagedOutputs outputs(out, "--out");
    outputs.add("a.csv", "a\n");
    outputs.add("b.json", "{}");
    outputs.stream("c.txt", [](std::ostream& s) { s << "c"; });
    EXPECT_FALSE(fs::exists(out / "a.csv"));
    const std::vector<fs::path> written = outputs.commit();
    EXPECT_EQ(written.size(), 3u);
  }
  EXPECT_EQ(names_in(out), (std::vector<std::string>{"a.csv", "b.json", "c.txt"}));
  EXPECT_EQ(slurp(out / "a.csv"), "a\n");
  EXPECT_EQ(slurp(out / "b.json"), "{}");
  EXPECT_EQ(slurp(out / "c.txt"), "c");
}

TEST(StagedOutputs, AFailureBeforeCommitLeavesTheEarlierSetAsItWas) {
  const workflow_cli::ScratchDir dir;
  const fs::path out = dir / "out";
  {
    StagedOutputs first(out, "--out");
    first.add("results.csv", "old csv\n");
    first.add("report.html", "old report\n");
    first.commit();
  }
  try {
    StagedOutputs second(out, "--out");
    second.add("results.csv", "new csv\n");
    second.stream("report.html", [](std::ostream& s) {
      s << "half a report";
      throw std::runtime_error("the report failed");
    });
    second.commit();
    ADD_FAILURE() << "the failing report was committed";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "the report failed");
  }
  EXPECT_EQ(names_in(out), (std::vector<std::string>{"report.html", "results.csv"}));
  EXPECT_EQ(slurp(out / "results.csv"), "old csv\n");
  EXPECT_EQ(slurp(out / "report.html"), "old report\n");
}

TEST(StagedOutputs, ADirectoryThatIsAFileIsRefusedUnderItsFlag) {
  const workflow_cli::ScratchDir dir;
  workflow_cli::write(dir / "taken", "x");
  try {
    StagedOutputs outputs(dir / "taken", "--out");
    ADD_FAILURE() << "a file was taken for a directory";
  } catch (const qbal::InputError& e) {
    EXPECT_EQ(e.field(), "--out");
    EXPECT_EQ(e.value(), (dir / "taken").string());
  }
}

TEST(WorkflowNames, ModelWindowAndElementsAreNamedAlikeEverywhere) {
  EXPECT_EQ(qbal::cli::describe_model(qbal::LawSet::secular, qbal::DipolePolarity::earth, qbal::ShadowModel::none,
                                      "switched:h+g"),
            "model: secular; dipole: earth (m = -z); shadow: none; objective: switched:h+g");
  EXPECT_EQ(qbal::cli::describe_polarity(qbal::DipolePolarity::paper), "paper (m = +z)");
  EXPECT_EQ(qbal::cli::describe_window(qbal::SunWindow::at(0.0)), "sun longitude 0 deg");
  EXPECT_EQ(qbal::cli::describe_window(qbal::SunWindow::full_year()), "sun longitude 0..360 deg");
  const std::vector<std::string> labels{"a (km)", "e", "i (deg)", "h (deg)", "g (deg)"};
  for (std::size_t k = 0; k < labels.size(); ++k)
    EXPECT_EQ(qbal::cli::element_label(qbal::all_elements[k]), labels[k]);
}

TEST(WorkflowNames, AnEdgeRangeIsReadInTheElementsEdgeUnits) {
  const qbal::ElementRange a = qbal::cli::parse_edge_range("7000:7200", qbal::Element::a, "--range");
  EXPECT_DOUBLE_EQ(a.lo, 7000e3);
  EXPECT_DOUBLE_EQ(a.hi, 7200e3);
  const qbal::ElementRange g = qbal::cli::parse_edge_range("0:90", qbal::Element::g, "--range");
  EXPECT_DOUBLE_EQ(g.hi, qbal::units::two_pi / 4);
  try {
    qbal::cli::parse_edge_range("7000", qbal::Element::a, "--range");
    ADD_FAILURE() << "one number was read as a range";
  } catch (const qbal::InputError& e) {
    EXPECT_EQ(e.field(), "--range");
    EXPECT_EQ(e.value(), "7000");
    EXPECT_EQ(e.allowed(), "a range LO:HI of a_km in km, e.g. 6878:7378");
  }
}

}  // namespace

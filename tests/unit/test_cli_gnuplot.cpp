// The picture skeleton of the CLI library (src/cli/gnuplot.hpp): quoting, the PNG and SVG passes,
// and a run of gnuplot that must write every file it promised.
#include "gnuplot.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "cli/workflow_cli.hpp"

namespace {

namespace fs = std::filesystem;
using qbal::cli::gnuplot_quote;
using qbal::cli::png_and_svg;

TEST(Gnuplot, QuoteEscapesQuotesAndBackslashesAndBreaksLines) {
  EXPECT_EQ(gnuplot_quote(""), "\"\"");
  EXPECT_EQ(gnuplot_quote("a \"b\" c:\\d\ne"), "\"a \\\"b\\\" c:\\\\d\\ne\"");
}

TEST(Gnuplot, PngAndSvgDrawTheSameSettingsAndBodyFromAReset) {
  const qbal::cli::PictureFiles files{"out dir/m.png", "out dir/m.svg", 800, 600, 11};
  EXPECT_EQ(png_and_svg(files, "set xlabel 'x'\n", "plot x\n"),
            "reset\nset xlabel 'x'\nset terminal pngcairo size 800,600 font 'DejaVu Sans,11' noenhanced\n"
            "set output \"out dir/m.png\"\nplot x\n"
            "reset\nset xlabel 'x'\nset terminal svg size 800,600 font 'DejaVu Sans,11' noenhanced\n"
            "set output \"out dir/m.svg\"\nplot x\n"
            "unset output\n");
}

class GnuplotRun : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!qbal::cli::gnuplot_available()) GTEST_SKIP() << "gnuplot is not installed (apt-get install gnuplot-nox)";
  }
  workflow_cli::ScratchDir dir;
};

TEST_F(GnuplotRun, WritesBothPictures) {
  const qbal::cli::PictureFiles files{dir / "p.png", dir / "p.svg", 320, 240, 10};
  qbal::cli::run_gnuplot(png_and_svg(files, "", "plot sin(x)\n"), {files.png, files.svg});
  EXPECT_GT(fs::file_size(files.png), 0u);
  EXPECT_NE(workflow_cli::slurp(files.svg).find("<svg"), std::string::npos);
}

TEST_F(GnuplotRun, AScriptErrorCarriesGnuplotsMessage) {
  try {
    qbal::cli::run_gnuplot("plot no_such_function_qbal(x)\n", {});
    ADD_FAILURE() << "a broken script ran";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_function_qbal"), std::string::npos) << e.what();
  }
}

TEST_F(GnuplotRun, APromisedPictureThatWasNotWrittenIsAFailure) {
  EXPECT_THROW(qbal::cli::run_gnuplot("print 1\n", {dir / "never.png"}), std::runtime_error);
}

}  // namespace

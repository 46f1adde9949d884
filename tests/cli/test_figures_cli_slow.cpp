// `qbal figures`' hold_profile is drawn at the optimum of problems/leo_hold_node_perigee.toml, its
// digits written into the figure (the optimizer takes some 14 s, too long for every redraw). This
// runs the optimizer on the bundled problem and checks that the figure's orbit and peak are still
// what it finds, so that a change of the solver or of the problem cannot leave the figure stale.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli/workflow_cli.hpp"

namespace {

using nlohmann::json;
using namespace workflow_cli;

TEST(FiguresCliSlow, HoldProfileIsTheBundledProblemsOptimum) {
  const ScratchDir dir;
  const CliRun figures = qbal({"figures", "--out", (dir / "figs").string()});
  ASSERT_EQ(figures.exit_code, 0) << figures.err;
  const json record = json::parse(slurp(dir / "figs" / "figures.json"));
  json hold;
  for (const json& figure : record.at("qbal_figures"))
    if (figure.at("name") == "hold_profile") hold = figure;
  ASSERT_TRUE(hold.is_object()) << record.dump(2);

  const CliRun optimize = qbal({"optimize", "--json", QBAL_SOURCE_DIR "/" + hold.at("problem").get<std::string>()});
  ASSERT_EQ(optimize.exit_code, 0) << optimize.err;
  const json optimum = json::parse(optimize.out);
  EXPECT_EQ(optimum.at("objective").at("name"), hold.at("objective"));
  EXPECT_EQ(optimum.at("dipole"), hold.at("dipole"));
  EXPECT_EQ(optimum.at("model"), hold.at("law_set"));
  EXPECT_EQ(optimum.at("shadow"), hold.at("shadow"));
  EXPECT_EQ(optimum.at("sun_longitude_deg"), hold.at("window_deg"));
  EXPECT_EQ(optimum.at("environment"), hold.at("environment"));
  // The figure keeps the digits `qbal optimize` prints (10 significant).
  const json& drawn = hold.at("orbit");
  for (const char* key : {"a_km", "e", "i_deg"})
    EXPECT_NEAR(optimum.at("orbit").at(key).get<double>(), drawn.at(key).get<double>(), 1e-8 * drawn.at(key).get<double>())
        << key;
  // The minimum is flat: its place moves ~1e-6 deg with changes of the peak in its last digits (the
  // peak itself is held to 1e-9 below).
  for (const char* key : {"h_deg", "g_deg"})
    EXPECT_NEAR(optimum.at("orbit").at(key).get<double>(), drawn.at(key).get<double>(), 1e-5) << key;
  const double peak = hold.at("peak_C_kg").get<double>();
  EXPECT_NEAR(optimum.at("objective").at("value_C_kg").get<double>(), peak, 1e-9 * peak);
}

}  // namespace

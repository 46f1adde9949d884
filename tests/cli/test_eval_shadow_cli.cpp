// `qbal eval --shadow ...` as a user runs it: the shadow block (text and JSON) at the worked point
// of docs/shadow.md, the hold block with the shadow, refusals and singular orbits.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/workflow_cli.hpp"
#include "qbal/environment.hpp"
#include "qbal/forces.hpp"
#include "qbal/kepler.hpp"
#include "qbal/orbit.hpp"

namespace {

using nlohmann::json;
using workflow_cli::qbal;

// a = 7100 km, e = 0.05, i = 45 deg, h = 0.7 rad, g = 1.1 rad (in degrees), R_c = 9.2e-5, m = +z.
std::vector<std::string> worked_point(std::vector<std::string> extra, std::string theta = "0") {
  std::vector<std::string> args = {"eval",  "--dipole",      "paper",   "--a-km",     "7100",   "--e",
                                   "0.05",  "--i-deg",       "45",      "--h-deg",    "40.10704565915762", "--g-deg",
                                   "63.02535746439056", "--srp-accel", "9.2e-5", "--theta-deg", theta};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

void expect_relative(const json& value, double expected, double tolerance) {
  ASSERT_TRUE(value.is_number()) << value;
  EXPECT_NEAR(value.get<double>(), expected, tolerance * std::abs(expected)) << value;
}

// docs/shadow.md's table (figures from the library's own unit tests, checked there against quadrature).
TEST(EvalShadowCli, WorkedPointText) {
  const auto r = qbal(worked_point({"--shadow", "cylindrical"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "(m = +z); shadow: cylindrical; ")) << r.out;
  EXPECT_TRUE(contains(r.out, "\nshadow: cylindrical (")) << r.out;
  EXPECT_TRUE(contains(r.out, "shadow fraction         0.338637 of the period")) << r.out;
  EXPECT_TRUE(contains(r.out, "umbra entry             E ")) << r.out;
  EXPECT_TRUE(contains(r.out, "umbra exit              E ")) << r.out;
  EXPECT_TRUE(contains(r.out, "    a -5.686371e-03 m/s   (-491.")) << r.out;
  EXPECT_TRUE(contains(r.out, "    h 1.738620e-09 rad/s (")) << r.out;
  EXPECT_TRUE(contains(r.out, "    g -1.731530e-08 rad/s (")) << r.out;
  EXPECT_TRUE(contains(r.out, "    e 1.151136e-08 1/s")) << r.out;
  EXPECT_TRUE(contains(r.out, "    i -1.086703e-09 rad/s")) << r.out;
  EXPECT_TRUE(contains(r.out, "balancing q (C/kg)      q_h 8.145288e-05, q_g 3.689129e-04")) << r.out;
  EXPECT_TRUE(contains(r.out, "peak |q_h| over window  8.145288e-05 C/kg at th = 0.0000 deg (shadow fraction 0.338637)"))
      << r.out;
}

TEST(EvalShadowCli, WorkedPointJsonKeepsTheSunlitKeys) {
  const auto sunlit = qbal(worked_point({"--json"}));
  const auto shadowed = qbal(worked_point({"--json", "--shadow", "cylindrical"}));
  ASSERT_EQ(sunlit.exit_code, 0) << sunlit.err;
  ASSERT_EQ(shadowed.exit_code, 0) << shadowed.err;
  json j = json::parse(shadowed.out);
  const json s = j.at("shadow");
  j.erase("shadow");
  json lit = json::parse(sunlit.out);
  EXPECT_EQ(lit.at("shadow"), (json{{"model", "none"}}));
  lit.erase("shadow");
  EXPECT_EQ(j, lit);
  EXPECT_EQ(s.at("model"), "cylindrical");
  EXPECT_NEAR(s.at("shadow_fraction").get<double>(), 0.338637, 5e-7);  // the figure has 6 decimals
  expect_relative(s.at("srp_rates").at("adot"), -5.686371e-3, 1e-6);
  expect_relative(s.at("srp_rates").at("hdot"), 1.738620e-9, 1e-6);
  expect_relative(s.at("srp_rates").at("gdot"), -1.731530e-8, 1e-6);
  expect_relative(s.at("q_h"), 8.145288e-5, 1e-6);
  expect_relative(s.at("q_g"), 3.689129e-4, 1e-6);
  EXPECT_EQ(s.at("always_lit"), false);

  // Each printed boundary is on the shadow cylinder, and its three anomalies name one point: the
  // position from the mean anomaly (Kepler's equation solved, kepler.hpp) lies at the printed true
  // anomaly from perigee and at distance R_E from the shadow's axis, behind the Earth.
  qbal::Environment env;
  const qbal::Orbit orbit = qbal::orbit_from_km_deg(7100, 0.05, 45, 40.10704565915762, 63.02535746439056);
  const qbal::PerifocalFrame<double> frame = qbal::perifocal_frame(orbit);
  const Eigen::Vector3d sun = qbal::sun_direction(0.0, env.obliquity_rad);
  ASSERT_EQ(s.at("arcs").size(), 1u) << s;
  EXPECT_EQ(s.at("arcs")[0].at("light"), "umbra");
  for (const char* end : {"entry", "exit"}) {
    const json& b = s.at("arcs")[0].at(end);
    const double M = qbal::units::deg_to_rad(b.at("mean_anomaly_deg").get<double>());
    const Eigen::Vector3d r = qbal::to_cartesian(orbit, M, env.mu_m3_s2).position_m;
    EXPECT_LT(r.dot(sun), 0.0) << end;
    EXPECT_NEAR(r.cross(sun).norm(), env.earth_radius_m, 1e-6 * env.earth_radius_m) << end;
    const double f = std::atan2(r.dot(frame.q), r.dot(frame.p));
    EXPECT_NEAR(std::remainder(f - qbal::units::deg_to_rad(b.at("true_anomaly_deg").get<double>()), qbal::units::two_pi),
                0.0, 1e-9)
        << end;
    EXPECT_NEAR(std::remainder(qbal::eccentric_anomaly_from_mean(M, orbit.e) -
                                   qbal::units::deg_to_rad(b.at("eccentric_anomaly_deg").get<double>()),
                               qbal::units::two_pi),
                0.0, 1e-9)
        << end;
  }
}

TEST(EvalShadowCli, FullYearPeaks) {
  const auto r = qbal(worked_point({"--json", "--shadow", "cylindrical"}, "0:360"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json peak = json::parse(r.out).at("shadow").at("peak");
  expect_relative(peak.at("q_h").at("q"), 1.264793e-4, 1e-6);
  EXPECT_NEAR(peak.at("q_h").at("sun_longitude_deg").get<double>(), 323.77, 0.005);
  EXPECT_NEAR(peak.at("q_h").at("shadow_fraction").get<double>(), 0.3277, 5e-5);
  expect_relative(peak.at("q_g").at("q"), 5.300126e-3, 1e-6);
  EXPECT_NEAR(peak.at("q_g").at("sun_longitude_deg").get<double>(), 275.50, 0.005);
  EXPECT_NEAR(peak.at("q_g").at("shadow_fraction").get<double>(), 0.3376, 5e-5);
}

TEST(EvalShadowCli, ConicalHasPenumbraAroundTheUmbra) {
  const auto r = qbal(worked_point({"--json", "--shadow", "conical"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json s = json::parse(r.out).at("shadow");
  EXPECT_EQ(s.at("model"), "conical");
  EXPECT_NEAR(s.at("shadow_fraction").get<double>(), 0.338636, 5e-7);
  ASSERT_EQ(s.at("arcs").size(), 3u) << s;
  EXPECT_EQ(s.at("arcs")[0].at("light"), "penumbra");
  EXPECT_EQ(s.at("arcs")[1].at("light"), "umbra");
  EXPECT_EQ(s.at("arcs")[2].at("light"), "penumbra");
}

TEST(EvalShadowCli, HoldIsSolvedWithTheShadow) {
  const auto r = qbal(worked_point({"--hold", "h,g", "--shadow", "cylindrical"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "hold h,g with a switched charge (sun longitude 0 deg, cylindrical shadow):")) << r.out;
  EXPECT_TRUE(contains(r.out, "least peak |q|          0.0001253")) << r.out;
  const auto sunlit = qbal(worked_point({"--hold", "h,g"}));
  ASSERT_EQ(sunlit.exit_code, 0) << sunlit.err;
  EXPECT_TRUE(contains(sunlit.out, "hold h,g with a switched charge (sun longitude 0 deg):")) << sunlit.out;
}

TEST(EvalShadowCli, UnknownModelIsRefusedByName) {
  const auto r = qbal(worked_point({"--shadow", "bogus"}));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(r.out.empty()) << r.out;
  for (const char* part : {"--shadow", "bogus", "none", "cylindrical", "conical"})
    EXPECT_TRUE(contains(r.err, part)) << part << ": " << r.err;
}

// The shadow block is the secular laws': beside another law set's table it would judge the orbit by
// two models, so that is refused as batch rows and qbal.evaluate refuse it.
TEST(EvalShadowCli, AShadowWithAnotherLawSetThanTheSecularIsRefusedNamingTheModel) {
  for (const char* model : {"quadrature", "paper"}) {
    const auto r = qbal(worked_point({"--model", model, "--shadow", "cylindrical"}));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_TRUE(contains(r.err, fmt::format("--model = {} is not allowed: secular with --shadow cylindrical: the "
                                            "charges with a shadow are the secular SRP laws over the lit arcs",
                                            model)))
        << r.err;
  }
  EXPECT_EQ(qbal(worked_point({"--model", "quadrature", "--shadow", "none"})).exit_code, 0);
}

TEST(EvalShadowCli, SingularOrbitsPrintTheirStatus) {
  struct Case {
    std::string e, i_deg, status;
  };
  for (const Case& c : {Case{"0.05", "0", "equatorial_orbit"}, Case{"0", "45", "circular_orbit"}}) {
    for (const bool as_json : {false, true}) {
      std::vector<std::string> args = {"eval",  "--a-km",  "7100", "--e",         c.e,   "--i-deg",  c.i_deg,
                                       "--h-deg", "40",    "--g-deg", "63", "--srp-accel", "9.2e-5", "--shadow",
                                       "cylindrical", "--theta-deg", "0:360"};
      if (as_json) args.push_back("--json");
      const auto r = qbal(args);
      ASSERT_EQ(r.exit_code, 0) << r.err;
      EXPECT_FALSE(contains(r.out, "nan")) << r.out;
      EXPECT_FALSE(contains(r.out, "inf")) << r.out;
      if (as_json) {
        const json s = json::parse(r.out).at("shadow");
        EXPECT_EQ(s.at("status").at("q_g"), c.status) << s;
        EXPECT_TRUE(s.at("q_g").is_null()) << s;
        EXPECT_TRUE(s.at("peak").at("q_g").is_null()) << s;
        EXPECT_TRUE(s.at("srp_rates").at("gdot").is_null()) << s;
        EXPECT_TRUE(s.at("srp_rates").at("adot").is_number()) << s;
      } else {
        EXPECT_TRUE(contains(r.out, "    g " + c.status + "\n")) << r.out;
        EXPECT_TRUE(contains(r.out, "peak |q_g| over window  " + c.status + "\n")) << r.out;
      }
    }
  }
}

TEST(EvalShadowCli, DawnDuskOrbitIsAlwaysLit) {
  // i = 90 deg, node at 90 deg: the orbit's normal points at the sun at th = 0, and 7100 km > R_E.
  const auto r = qbal({"eval", "--a-km", "7100", "--e", "0.01", "--i-deg", "90", "--h-deg", "90", "--g-deg", "0",
                       "--srp-accel", "9.2e-5", "--shadow", "cylindrical"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "shadow fraction         0.000000 of the period")) << r.out;
  EXPECT_TRUE(contains(r.out, "entry and exit          always lit")) << r.out;
}

TEST(EvalShadowCli, WithoutAShadowTheOutputSaysSoAndHasNoShadowBlock) {
  for (const std::vector<std::string>& extra : {std::vector<std::string>{}, std::vector<std::string>{"--shadow", "none"}}) {
    const auto text = qbal(worked_point(extra));
    ASSERT_EQ(text.exit_code, 0) << text.err;
    EXPECT_TRUE(contains(text.out, "; shadow: none; ")) << text.out;
    EXPECT_FALSE(contains(text.out, "shadow fraction")) << text.out;
    std::vector<std::string> with_json = extra;
    with_json.push_back("--json");
    const auto j = qbal(worked_point(with_json));
    ASSERT_EQ(j.exit_code, 0) << j.err;
    EXPECT_EQ(json::parse(j.out).at("shadow"), (json{{"model", "none"}})) << j.out;
  }
}

}  // namespace

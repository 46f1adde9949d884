// Every numeric flag of `qbal eval` across the edges of its domain and of the doubles: zero of
// both signs, the subnormal 5e-324, 1e-300, 1e300, the largest finite double, and each bound of
// the documented domain plus and minus one ulp, under every law set, the conical shadow and the
// paper's dipole. Each run ends in exit 0 with finite numbers or named statuses (no inf, no nan in
// the output), or in exit 2 with a message naming the flag; never exit 3 ("please report") or a crash.
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <string>
#include <vector>

#include "cli/edge_values.hpp"
#include "cli/workflow_cli.hpp"

namespace {

using namespace workflow_cli;
using edge_values::edge_values;
using edge_values::names_a_non_finite;

struct Field {
  std::string flag;
  std::vector<double> bounds;  // of the documented domain, each also swept one ulp either side
};

// The LEO preset (a 7100 km, i 45 deg, R_c 9.2e-5 m/s^2) at e 0.05, h 40, g 63 deg.
const std::vector<std::pair<std::string, std::string>> base{{"--e", "0.05"}, {"--h-deg", "40"}, {"--g-deg", "63"}};

std::vector<std::string> eval_args(const std::string& flag, const std::string& value, const std::vector<std::string>& setting) {
  std::vector<std::string> args{"eval", "--preset", "leo"};
  for (const auto& [f, v] : base)
    if (f != flag) args.insert(args.end(), {f, v});
  args.push_back(flag + "=" + value);  // '=' so that a negative value is not read as a flag
  args.insert(args.end(), setting.begin(), setting.end());
  return args;
}

TEST(EdgeSweepCli, EveryEvalFlagAtEveryEdgeEndsInAResultOrANamedRefusal) {
  constexpr double earth_radius_km = 6378.137;
  const std::vector<Field> fields{
      // a: > 0, at most 1e9 km, perigee at the surface for e = 0.05.
      {"--a-km", {0.0, 1e9, earth_radius_km / (1.0 - 0.05)}},
      // e: [0, 1), circular below 1e-12, perigee at the surface for a = 7100 km.
      {"--e", {0.0, 1.0, 1e-12, 1.0 - earth_radius_km / 7100.0}},
      {"--i-deg", {0.0, 90.0, 180.0}},
      {"--h-deg", {360.0}},
      {"--g-deg", {360.0}},
      {"--srp-accel", {0.0, 1.0}},
      {"--theta-deg", {360.0}},
      {"--q-max", {0.0}},
  };
  const std::vector<std::vector<std::string>> settings{
      {"--model", "secular"}, {"--model", "paper"}, {"--model", "quadrature"},
      {"--shadow", "conical"}, {"--dipole", "paper"}};
  std::size_t results = 0, refusals = 0;
  for (const Field& field : fields)
    for (const std::string& value : edge_values(field.bounds))
      for (const auto& setting : settings) {
        const std::vector<std::string> args = eval_args(field.flag, value, setting);
        const CliRun run = qbal(args);
        const std::string what = fmt::format("{}={} {}", field.flag, value, setting[0] + " " + setting[1]);
        if (run.exit_code == 0) {
          ++results;
          EXPECT_FALSE(names_a_non_finite(run.out)) << what << "\n" << run.out;
        } else {
          ++refusals;
          ASSERT_EQ(run.exit_code, 2) << what << "\n" << run.err;
          // The flag swept, or (e against a) the perigee limit, which names --a-km.
          const bool named = run.err.starts_with("qbal: error: " + field.flag + " = ") ||
                             run.err.starts_with("qbal: error: --a-km = 7100 is not allowed: a perigee radius");
          EXPECT_TRUE(named) << what << "\n" << run.err;
          EXPECT_FALSE(names_a_non_finite(run.err)) << what << "\n" << run.err;
        }
      }
  // Both ends of the contract are exercised.
  EXPECT_GT(results, 100u);
  EXPECT_GT(refusals, 100u);
}

// e below the stated threshold is named circular, down to the subnormals (q_g was nan: exit 3).
TEST(EdgeSweepCli, EccentricityBelowTheThresholdIsCircular) {
  for (const std::string e : {"5e-324", "1e-315", "1e-300", "9.999999999999998e-13"}) {
    const CliRun run = qbal({"eval", "--preset", "leo", "--e", e, "--h-deg", "40", "--g-deg", "63", "--json"});
    ASSERT_EQ(run.exit_code, 0) << e << "\n" << run.err;
    EXPECT_NE(run.out.find("\"q_g\": \"circular_orbit\""), std::string::npos) << e << "\n" << run.out;
  }
  const CliRun at = qbal({"eval", "--preset", "leo", "--e", "1e-12", "--h-deg", "40", "--g-deg", "63", "--json"});
  ASSERT_EQ(at.exit_code, 0) << at.err;
  EXPECT_NE(at.out.find("\"q_g\": \"ok\""), std::string::npos) << at.out;
}

}  // namespace

// Every NLopt global algorithm qbal offers (each followed by the local polish), Ipopt from the
// multi-start, and the `auto` pipeline solve the LEO least-peak problem to the same charge, and
// the optimum has the structure the physics predicts: q_g (~1/e) dominates, so e grows until the
// perigee limit binds, and a (q_g ~ a^3.5 / e along that limit) sits at its upper bound.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "qbal/optimizer.hpp"
#include "qbal/problem.hpp"

namespace {

constexpr double agreement = 1e-5;

const qbal::Problem& leo() {
  static const qbal::Problem problem =
      qbal::load_problem(std::filesystem::path(QBAL_SOURCE_DIR) / "problems" / "leo_least_peak.toml");
  return problem;
}

const qbal::Summary& reference() {
  static const qbal::Summary summary = qbal::optimize(leo());
  return summary;
}

const qbal::ConstraintReport& constraint(const qbal::Summary& s, const std::string& name) {
  const auto it = std::find_if(s.constraints.begin(), s.constraints.end(),
                               [&](const qbal::ConstraintReport& c) { return c.name == name; });
  if (it == s.constraints.end()) throw std::runtime_error("no constraint " + name);
  return *it;
}

TEST(AlgorithmsAgree, AutoFindsThePhysicalOptimum) {
  const qbal::Summary& s = reference();
  ASSERT_TRUE(s.usable) << s.message;
  EXPECT_TRUE(s.feasible);
  EXPECT_TRUE(constraint(s, "perigee_altitude_min").active);
  EXPECT_TRUE(constraint(s, "a_km_max").active);
  EXPECT_FALSE(constraint(s, "q_max").active);
  ASSERT_TRUE(s.peaks.q_g.q_C_kg && s.peaks.q_h.q_C_kg);
  EXPECT_GT(*s.peaks.q_g.q_C_kg, 10.0 * *s.peaks.q_h.q_C_kg);
  // On the limit a (1 - e) = R_E + 300 km with a = 7378 km.
  EXPECT_NEAR(s.orbit.e, 1.0 - (leo().env.earth_radius_m + 300e3) / 7378e3, 1e-9);
}

class EachPipeline : public testing::TestWithParam<std::string> {};

TEST_P(EachPipeline, AgreesWithAuto) {
  qbal::OptimizeOptions options;
  options.pipeline = qbal::parse_pipeline(GetParam());
  const qbal::Summary s = qbal::optimize(leo(), options);
  ASSERT_TRUE(s.usable) << s.message;
  ASSERT_TRUE(s.objective_value.q_C_kg);
  const double q = *s.objective_value.q_C_kg, q_auto = *reference().objective_value.q_C_kg;
  EXPECT_LE(std::abs(q - q_auto) / q_auto, agreement)
      << GetParam() << ": " << q << " C/kg against auto's " << q_auto << " C/kg; " << s.message;
  EXPECT_TRUE(constraint(s, "perigee_altitude_min").active) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(GlobalThenPolish, EachPipeline,
                         testing::Values("GN_DIRECT_L", "GN_CRS2_LM", "GN_ISRES", "GN_MLSL_LDS", "GN_AGS",
                                         "GN_DIRECT_L+ipopt", "ipopt", "LN_COBYLA"),
                         [](const testing::TestParamInfo<std::string>& param) {
                           std::string name = param.param;
                           std::replace(name.begin(), name.end(), '+', '_');
                           return name;
                         });

// Stochastic algorithms are seeded: the same seed gives the same orbit, bit for bit, and another
// seed another search (the seed is not ignored), echoed in the Summary.
TEST(AlgorithmsAgree, SameSeedSameOrbit) {
  for (const std::string pipeline : {"auto", "GN_CRS2_LM", "GN_ISRES"}) {
    qbal::OptimizeOptions options;
    options.pipeline = qbal::parse_pipeline(pipeline);
    options.seed = 42;
    const qbal::Summary first = qbal::optimize(leo(), options);
    const qbal::Summary second = qbal::optimize(leo(), options);
    EXPECT_EQ(first.seed, 42u) << pipeline;
    EXPECT_EQ(first.orbit_edge_units, second.orbit_edge_units) << pipeline;
    EXPECT_EQ(first.evaluations, second.evaluations) << pipeline;
    options.seed = 43;
    const qbal::Summary other = qbal::optimize(leo(), options);
    EXPECT_EQ(other.seed, 43u) << pipeline;
    ASSERT_FALSE(other.runs.empty() || first.runs.empty());
    EXPECT_NE(other.runs.front().objective_C_kg, first.runs.front().objective_C_kg)
        << pipeline << ": seeds 42 and 43 gave the same first run";
  }
}

// On problems whose optimum is a zero charge, a local polish can end worse than the global point
// it started from: the pipeline then keeps the global point. And a usable result never reads
// "infeasible" (the solver's epigraph view) next to "feasible" (the re-check at the orbit).
TEST(AlgorithmsAgree, GlobalThenPolishNeverLosesTheGlobalPoint) {
  for (const std::string file : {"inclination_free.toml", "gso_paper.toml"}) {
    const qbal::Problem problem = qbal::load_problem(std::filesystem::path(QBAL_SOURCE_DIR) / "problems" / file);
    for (const std::string pipeline : {"GN_DIRECT_L+ipopt", "GN_DIRECT_L+LN_COBYLA"}) {
      qbal::OptimizeOptions options;
      options.pipeline = qbal::parse_pipeline(pipeline);
      const qbal::Summary s = qbal::optimize(problem, options);
      const std::string label = file + " " + pipeline;
      ASSERT_TRUE(s.usable) << label << ": " << s.message;
      ASSERT_TRUE(s.objective_value.q_C_kg && s.runs.front().objective_C_kg) << label;
      EXPECT_EQ(s.runs.front().stage, "global") << label;
      // The re-check may move the point onto the perigee limit: a relative change of 1e-7 at most.
      EXPECT_LE(*s.objective_value.q_C_kg, *s.runs.front().objective_C_kg * (1.0 + 1e-6))
          << label << ": the result is worse than the global search's own point; " << s.message;
      EXPECT_NE(s.status, qbal::Termination::infeasible) << label << ": " << s.message;
    }
  }
}

TEST(AlgorithmsAgree, UnknownPipelineIsRefusedWithTheAcceptedNames) {
  try {
    qbal::parse_pipeline("GN_DIRECTL");
    FAIL() << "an unknown pipeline was accepted";
  } catch (const qbal::InputError& e) {
    EXPECT_EQ(e.field(), "pipeline");
    const std::string allowed = e.allowed();
    for (const char* name : {"auto", "ipopt", "GN_DIRECT_L", "LD_SLSQP", "GLOBAL+LOCAL"})
      EXPECT_NE(allowed.find(name), std::string::npos) << name;
  }
  for (const char* bad : {"LD_SLSQP+GN_DIRECT_L", "GN_DIRECT_L+GN_CRS2_LM", "ipopt+LD_SLSQP", ""})
    EXPECT_THROW(qbal::parse_pipeline(bad), qbal::InputError) << bad;
}

}  // namespace

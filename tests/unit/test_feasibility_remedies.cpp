// What would make an infeasible optimum feasible (feasibility_remedies.hpp). The bundled GSO
// problem is infeasible at 0.03 C/kg with e held at e_max = 0.5; the sweep of `qbal limits --sweep
// e` puts the crossing of q_max between e = 0.716 (0.03135 C/kg) and 0.728 (0.02849 C/kg). The
// remedy is checked here by optimizing the widened box on either side of it.
#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <vector>

#include "qbal/feasibility_remedies.hpp"
#include "qbal/units.hpp"

namespace {

qbal::Problem bundled(const char* file) {
  return qbal::load_problem(std::filesystem::path(QBAL_SOURCE_DIR) / "problems" / file);
}

double least_peak_with_e_max(qbal::Problem problem, double e_max) {
  problem.range(qbal::Element::e).hi = e_max;
  const qbal::Summary s = qbal::optimize(problem);
  EXPECT_TRUE(s.usable) << s.message;
  return *qbal::least_peak_C_kg(s);
}

TEST(FeasibilityRemedies, RaisingTheActiveEMaxToWhereTheLeastPeakMeetsQMax) {
  const qbal::Problem problem = bundled("gso_infeasible.toml");
  const qbal::Summary optimum = qbal::optimize(problem);
  ASSERT_TRUE(optimum.usable && !optimum.feasible) << optimum.message;
  const auto remedies = qbal::feasibility_remedies(problem, optimum);
  ASSERT_TRUE(remedies.has_value());
  EXPECT_EQ(remedies->q_max_needed_C_kg, *optimum.objective_value.q_C_kg);
  ASSERT_EQ(remedies->limits.size(), 1u);
  const qbal::LimitRemedy& e_max = remedies->limits.front();
  EXPECT_EQ(e_max.constraint.name, "e_max");
  EXPECT_EQ(e_max.searched_to, 0.999);
  ASSERT_TRUE(e_max.feasible_at && e_max.least_peak_there_C_kg);
  EXPECT_GT(*e_max.feasible_at, 0.716);
  EXPECT_LT(*e_max.feasible_at, 0.728);
  EXPECT_LE(*e_max.least_peak_there_C_kg, problem.constraints.q_max_C_kg);
  // The scan's 8th value (0.7495) is the first feasible one, then the 20 bisections.
  EXPECT_EQ(e_max.optimizations, 8 + qbal::remedy_bisections);
  EXPECT_TRUE(e_max.stopped.empty()) << e_max.stopped;
  // Feasible at the remedy, and infeasible 1e-5 short of it (the bisection's bracket is 3e-8 wide).
  EXPECT_LE(least_peak_with_e_max(problem, *e_max.feasible_at), problem.constraints.q_max_C_kg);
  EXPECT_GT(least_peak_with_e_max(problem, *e_max.feasible_at - 1e-5), problem.constraints.q_max_C_kg);
}

TEST(FeasibilityRemedies, NoneForAFeasibleOptimum) {
  const qbal::Problem problem = bundled("leo_least_peak.toml");
  const qbal::Summary optimum = qbal::optimize(problem);
  ASSERT_TRUE(optimum.feasible) << optimum.message;
  EXPECT_FALSE(qbal::feasibility_remedies(problem, optimum).has_value());
}

TEST(FeasibilityRemedies, AQMaxNoWiderBoxReachesIsSaidSo) {
  qbal::Problem problem = bundled("gso_infeasible.toml");
  problem.constraints.q_max_C_kg = 1e-4;  // the whole e range up to 0.999 needs more
  const qbal::Summary optimum = qbal::optimize(problem);
  const auto remedies = qbal::feasibility_remedies(problem, optimum);
  ASSERT_TRUE(remedies && remedies->limits.size() == 1u);
  EXPECT_FALSE(remedies->limits.front().feasible_at.has_value());
  EXPECT_EQ(remedies->limits.front().optimizations, qbal::remedy_scan_steps);
}

// Listed, not searched: the search end of every kind of limit, and no room where a limit is at it.
qbal::Summary infeasible_at(const std::vector<qbal::ConstraintReport>& active) {
  qbal::Summary s;
  s.usable = true;
  s.objective_value.q_C_kg = 1.0;
  s.constraints = active;
  for (qbal::ConstraintReport& c : s.constraints) c.active = true;
  return s;
}

qbal::ConstraintReport bound(qbal::ConstraintKind kind, std::optional<qbal::Element> element, double limit) {
  qbal::ConstraintReport c;
  c.kind = kind;
  c.element = element;
  c.limit = limit;
  return c;
}

TEST(FeasibilityRemedies, EachLimitIsListedWithTheEndOfItsSearch) {
  using K = qbal::ConstraintKind;
  using E = qbal::Element;
  qbal::Problem problem = bundled("leo_least_peak.toml");
  problem.range(E::h) = {qbal::units::deg_to_rad(359.0), qbal::units::deg_to_rad(359.5)};
  problem.range(E::g) = {qbal::units::deg_to_rad(0.3), qbal::units::deg_to_rad(10.0)};
  problem.range(E::i) = {qbal::units::deg_to_rad(30.0), qbal::units::deg_to_rad(180.0)};
  const std::vector<qbal::ConstraintReport> limits = {
      bound(K::element_max, E::e, 0.1),     bound(K::element_min, E::e, 0.001), bound(K::element_min, E::a, 6878),
      bound(K::element_max, E::a, 7378),    bound(K::element_max, E::i, 180),   bound(K::element_max, E::h, 359.5),
      bound(K::element_min, E::g, 0.3),     bound(K::perigee_altitude_min, std::nullopt, 300)};
  qbal::RemedyOptions list_only;
  list_only.search = false;
  const auto remedies = qbal::feasibility_remedies(problem, infeasible_at(limits), list_only);
  ASSERT_TRUE(remedies && remedies->limits.size() == limits.size());
  const auto& r = remedies->limits;
  EXPECT_EQ(r[0].searched_to, 0.999);
  EXPECT_EQ(r[1].searched_to, 0.0);
  // The smallest a that can meet the perigee limit with e at its lowest.
  EXPECT_DOUBLE_EQ(r[2].searched_to, qbal::units::m_to_km(qbal::perigee_radius_min_m(problem)) / (1.0 - 0.001));
  EXPECT_EQ(r[3].searched_to, 1e9);
  EXPECT_TRUE(r[4].no_room) << "i_max is at 180 deg already";
  // A full turn from the other end, never above 360 deg as the range check measures it.
  EXPECT_NEAR(r[5].searched_to, 359.0 + 360.0, 1e-9);
  EXPECT_LE(r[5].searched_to - 359.0, 360.0);
  EXPECT_NEAR(r[6].searched_to, 10.0 - 360.0, 1e-9);
  EXPECT_GE(10.0 - r[6].searched_to, -360.0);
  EXPECT_LE(10.0 - r[6].searched_to, 360.0);
  EXPECT_EQ(r[7].searched_to, 0.0);
  for (const qbal::LimitRemedy& l : r) {
    EXPECT_FALSE(l.searched);
    EXPECT_EQ(l.optimizations, 0u);
    EXPECT_FALSE(l.feasible_at.has_value());
  }
}

// A widened box at the far end of a full turn is one validate() accepts: the search of h_max
// from 359.5 deg reaches its last value without being stopped.
TEST(FeasibilityRemedies, TheSearchOfAPartialTurnReachesAFullOneUnrefused) {
  qbal::Problem problem = bundled("gso_infeasible.toml");
  problem.range(qbal::Element::h) = {qbal::units::deg_to_rad(359.0), qbal::units::deg_to_rad(359.5)};
  problem.constraints.q_max_C_kg = 1e-6;  // unreachable: every scan value runs
  const auto remedies = qbal::feasibility_remedies(
      problem, infeasible_at({bound(qbal::ConstraintKind::element_max, qbal::Element::h, 359.5)}));
  ASSERT_TRUE(remedies && remedies->limits.size() == 1u);
  EXPECT_EQ(remedies->limits.front().stopped, "");
  EXPECT_EQ(remedies->limits.front().optimizations, qbal::remedy_scan_steps);
}

}  // namespace

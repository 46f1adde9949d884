#include "qbal/feasible_region.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

namespace qbal {
namespace {

using units::deg_to_rad;
using units::km_to_m;

// The paper's LEO case at h = 0.7 rad, g = 1.1 rad (the physics notes' worked point), e free.
Problem leo_problem(const Objective& objective, double q_max) {
  Problem p;
  p.law_set = LawSet::secular;
  p.env.dipole = DipolePolarity::paper;
  p.env.srp_accel_m_s2 = 9.2e-5;
  p.window = SunWindow::full_year();
  p.range(Element::a) = {km_to_m(7100.0), km_to_m(7100.0)};
  p.range(Element::e) = {0.0, 0.1};
  p.range(Element::i) = {deg_to_rad(45.0), deg_to_rad(45.0)};
  p.range(Element::h) = {0.7, 0.7};
  p.range(Element::g) = {1.1, 1.1};
  p.objective = objective;
  p.constraints.q_max_C_kg = q_max;
  return p;
}

PointFeasibility at(const Problem& p, const FeasibleRegion& region, double value) {
  auto x = region.reference;
  x[static_cast<std::size_t>(region.element)] = value;
  return point_feasibility(p, orbit_at(x));
}

double objective_at(const Problem& p, const FeasibleRegion& region, double value) {
  return *at(p, region, value).objective_peak_C_kg;
}

// Every root-found boundary sits between the last feasible and the first infeasible point of a
// grid scan ten times finer than the region's own scan, and is itself feasible.
void expect_matches_fine_scan(const Problem& p, const FeasibleRegion& region) {
  const MapAxis grid{region.element, region.range, 20001};
  const double step = (region.range.hi - region.range.lo) / 20000.0;
  std::vector<double> grid_edges;  // values where feasibility changes between neighbours
  for (std::size_t k = 0; k + 1 < grid.count; ++k)
    if (at(p, region, grid.value(k)).feasible != at(p, region, grid.value(k + 1)).feasible)
      grid_edges.push_back(std::midpoint(grid.value(k), grid.value(k + 1)));
  std::vector<RegionBoundary> inner;
  for (const auto& interval : region.intervals)
    for (const auto& b : {interval.lo, interval.hi})
      if (b.kind != BoundaryKind::range_end) inner.push_back(b);
  ASSERT_EQ(inner.size(), grid_edges.size());
  for (std::size_t k = 0; k < inner.size(); ++k) {
    EXPECT_LE(std::abs(inner[k].value - grid_edges[k]), step / 2.0) << "boundary " << k;
    EXPECT_TRUE(at(p, region, inner[k].value).feasible) << "boundary " << k;
  }
}

TEST(FeasibleRegion, ChargeLimitedBoundariesSolvePeakEqualsQMax) {
  // Holding g needs |q_g| ~ 1/e, so small e is infeasible; at 0.03 C/kg the region starts near e = 0.0126.
  const auto p = leo_problem(Objective::larger_single_element(), 0.03);
  const FeasibleRegion region = feasible_region(p, Element::e);
  ASSERT_EQ(region.intervals.size(), 1u);
  const auto& interval = region.intervals[0];
  EXPECT_EQ(interval.lo.kind, BoundaryKind::charge_limit);
  EXPECT_NEAR(interval.lo.value, 0.0126, 0.0002);
  EXPECT_NEAR(objective_at(p, region, interval.lo.value) / 0.03, 1.0, 1e-9);
  EXPECT_EQ(interval.hi.kind, BoundaryKind::range_end);
  EXPECT_EQ(interval.hi.value, 0.1);
  expect_matches_fine_scan(p, region);
}

TEST(FeasibleRegion, UpperBoundaryOfTheNodeCharge) {
  // |q_h| grows with e and vanishes at e = 0, where holding the node alone is well defined.
  const auto p = leo_problem(Objective::constant(Element::h), 4e-5);
  const FeasibleRegion region = feasible_region(p, Element::e);
  ASSERT_EQ(region.intervals.size(), 1u);
  EXPECT_EQ(region.intervals[0].lo.kind, BoundaryKind::range_end);
  EXPECT_EQ(region.intervals[0].lo.value, 0.0);
  EXPECT_EQ(region.intervals[0].hi.kind, BoundaryKind::charge_limit);
  EXPECT_NEAR(objective_at(p, region, region.intervals[0].hi.value) / 4e-5, 1.0, 1e-9);
  expect_matches_fine_scan(p, region);
}

TEST(FeasibleRegion, BoundaryCloserToAnUndefinedEndThanTheScanSpacing) {
  // With a huge q_max the root lies between e = 0 (undefined) and the first scan point.
  const auto p = leo_problem(Objective::larger_single_element(), 10.0);
  const FeasibleRegion region = feasible_region(p, Element::e);
  ASSERT_EQ(region.intervals.size(), 1u);
  const auto& lo = region.intervals[0].lo;
  EXPECT_EQ(lo.kind, BoundaryKind::charge_limit);
  EXPECT_GT(lo.value, 0.0);
  EXPECT_LT(lo.value, 0.1 / 2000.0);
  EXPECT_NEAR(objective_at(p, region, lo.value) / 10.0, 1.0, 1e-9);
}

TEST(FeasibleRegion, IntervalReachingAnUndefinedPlace) {
  // So large a q_max that the charge stays under it down to e ~ 1e-17: the region reaches the
  // circular place, e < circular_eccentricity, where q_g is undefined.
  const auto p = leo_problem(Objective::larger_single_element(), 1e15);
  const FeasibleRegion region = feasible_region(p, Element::e);
  ASSERT_EQ(region.intervals.size(), 1u);
  EXPECT_EQ(region.intervals[0].lo.kind, BoundaryKind::undefined);
  EXPECT_LE(region.intervals[0].lo.value, 1.1 * qbal::circular_eccentricity);
  EXPECT_TRUE(at(p, region, region.intervals[0].lo.value).feasible);
}

TEST(FeasibleRegion, PerigeeLimitedBoundary) {
  auto p = leo_problem(Objective::larger_single_element(), 0.03);
  p.constraints.perigee_altitude_min_m = km_to_m(300.0);
  const FeasibleRegion region = feasible_region(p, Element::e);
  ASSERT_EQ(region.intervals.size(), 1u);
  const auto& hi = region.intervals[0].hi;
  EXPECT_EQ(hi.kind, BoundaryKind::perigee_limit);
  EXPECT_NEAR(hi.value, 1.0 - (6378.137 + 300.0) / 7100.0, 1e-12 * hi.value);
  expect_matches_fine_scan(p, region);
}

TEST(FeasibleRegion, SeveralIntervalsAlongThePerigee) {
  // Along g the node charge ~ |sin g| (S.W^ fixed): feasible around g = 0 and 180 deg only.
  auto p = leo_problem(Objective::constant(Element::h), 2e-5);
  p.range(Element::g) = {0.0, deg_to_rad(360.0)};
  const FeasibleRegion region = feasible_region(p, Element::g);
  ASSERT_GE(region.intervals.size(), 2u);
  for (const auto& interval : region.intervals) {
    EXPECT_LE(interval.lo.value, interval.hi.value);
    for (const auto& b : {interval.lo, interval.hi})
      if (b.kind == BoundaryKind::charge_limit) {
        EXPECT_NEAR(objective_at(p, region, b.value) / 2e-5, 1.0, 1e-9);
      }
  }
  expect_matches_fine_scan(p, region);
}

TEST(FeasibleRegion, EquatorialInclinationIsInfeasible) {
  auto p = leo_problem(Objective::larger_single_element(), 0.03);
  p.range(Element::e) = {0.05, 0.05};
  const ElementRange inclinations{0.0, deg_to_rad(90.0)};
  const FeasibleRegion region = feasible_region(p, Element::i, inclinations);
  ASSERT_FALSE(region.intervals.empty());
  EXPECT_GT(region.intervals.front().lo.value, 0.0);
  EXPECT_FALSE(at(p, region, 0.0).feasible);
  expect_matches_fine_scan(p, region);
}

TEST(FeasibleRegion, NowhereFeasible) {
  const auto p = leo_problem(Objective::larger_single_element(), 1e-9);
  EXPECT_TRUE(feasible_region(p, Element::e).intervals.empty());
}

TEST(FeasibleRegion, RefusesAFixedElementWithoutARangeAndBadOptions) {
  const auto p = leo_problem(Objective::larger_single_element(), 0.03);
  EXPECT_THROW(feasible_region(p, Element::a), InputError);
  EXPECT_NO_THROW(feasible_region(p, Element::a, ElementRange{km_to_m(7000.0), km_to_m(8000.0)}));
  EXPECT_THROW(feasible_region(p, Element::e, RegionOptions{1, 1e-12}), InputError);
  EXPECT_THROW(feasible_region(p, Element::e, RegionOptions{100, 0.0}), InputError);
}

}  // namespace
}  // namespace qbal

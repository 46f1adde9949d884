#include "qbal/feasible_map.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "qbal/batch_peak.hpp"
#include "qbal/evaluation.hpp"

namespace qbal {
namespace {

using units::deg_to_rad;
using units::km_to_m;

// The paper's LEO case with all of e, h and g free.
Problem leo_problem(LawSet law_set, DipolePolarity dipole) {
  Problem p;
  p.name = "test LEO";
  p.law_set = law_set;
  p.objective = qbal::Objective::larger_single_element();  // the balance laws' peaks, which these tests check
  p.env.dipole = dipole;
  p.env.srp_accel_m_s2 = 9.2e-5;
  p.window = SunWindow::full_year();
  p.range(Element::a) = {km_to_m(7100.0), km_to_m(7100.0)};
  p.range(Element::e) = {0.0, 0.1};
  p.range(Element::i) = {deg_to_rad(45.0), deg_to_rad(45.0)};
  p.range(Element::h) = {0.0, deg_to_rad(360.0)};
  p.range(Element::g) = {0.0, deg_to_rad(360.0)};
  return p;
}

Orbit worked_orbit() { return {km_to_m(7100.0), 0.05, deg_to_rad(45.0), 0.7, 1.1}; }

TEST(PointFeasibility, ReproducesTheWorkedPointOfThePhysicsNotes) {
  // /work/shared/physics.md: secular laws, m = +z, peaks over a whole year of sun longitudes.
  const auto p = leo_problem(LawSet::secular, DipolePolarity::paper);
  const PointFeasibility point = point_feasibility(p, worked_orbit());
  ASSERT_TRUE(point.peak_q_h_C_kg && point.peak_q_g_C_kg && point.peak_q_C_kg);
  EXPECT_NEAR(*point.peak_q_h_C_kg / 2.742281e-05, 1.0, 1e-6);
  EXPECT_NEAR(*point.peak_q_g_C_kg / 7.550911e-03, 1.0, 1e-6);
  EXPECT_EQ(*point.peak_q_C_kg, *point.peak_q_g_C_kg);
  EXPECT_EQ(point.status, PointStatus::ok);
  EXPECT_TRUE(point.feasible);  // 7.55e-3 <= 0.03
  // The margin is the tighter of the two limits: here the perigee, 7100 * 0.95 km against the Earth's radius.
  EXPECT_NEAR(point.margin, (6378.137 - 7100.0 * 0.95) / 6378.137, 1e-12);
  auto loose_perigee = p;
  loose_perigee.env.earth_radius_m = 1.0;
  EXPECT_NEAR(point_feasibility(loose_perigee, worked_orbit()).margin, 7.550911e-03 / 0.03 - 1.0, 1e-6);
}

TEST(PointFeasibility, AgreesWithEvaluateForEveryLawSetAndObjective) {
  for (const LawSet law : {LawSet::secular, LawSet::paper, LawSet::quadrature}) {
    auto p = leo_problem(law, DipolePolarity::earth);
    p.window = {deg_to_rad(10.0), deg_to_rad(80.0)};
    p.constraints.q_max_C_kg = 5e-3;
    EvaluationRequest rq;
    rq.law_set = law;
    rq.orbit = worked_orbit();
    rq.env = p.env;
    rq.window = p.window;
    rq.q_max_C_kg = p.constraints.q_max_C_kg;
    const Evaluation ev = evaluate(rq);
    for (const Objective& objective : {Objective::larger_single_element(), Objective::constant(Element::h), Objective::constant(Element::g)}) {
      p.objective = objective;
      const PointFeasibility point = point_feasibility(p, rq.orbit);
      EXPECT_EQ(point.peak_q_h_C_kg, ev.peak.q_h.q_C_kg);
      EXPECT_EQ(point.peak_q_g_C_kg, ev.peak.q_g.q_C_kg);
      EXPECT_EQ(point.peak_q_C_kg, ev.peak.q.q_C_kg);
      const std::optional<double> peak = point.objective_peak_C_kg;
      ASSERT_TRUE(peak);
      EXPECT_EQ(point.feasible, *peak <= 5e-3) << to_string(law) << " " << objective_key(objective);
    }
    p.objective = Objective::larger_single_element();
    EXPECT_EQ(point_feasibility(p, rq.orbit).feasible, ev.feasible);
  }
}

TEST(PointFeasibility, NamesSingularPlacesAndLowPerigees) {
  auto p = leo_problem(LawSet::secular, DipolePolarity::earth);
  Orbit circular = worked_orbit();
  circular.e = 0.0;
  const PointFeasibility c = point_feasibility(p, circular);
  EXPECT_EQ(c.status, PointStatus::circular_orbit);
  EXPECT_FALSE(c.feasible);
  EXPECT_TRUE(c.peak_q_h_C_kg);  // the node is still defined
  EXPECT_FALSE(c.peak_q_g_C_kg);
  EXPECT_FALSE(c.peak_q_C_kg);
  EXPECT_EQ(c.margin, std::numeric_limits<double>::infinity());
  // Holding only the node, e = 0 is feasible: SRP's node rate vanishes with e.
  p.objective = Objective::constant(Element::h);
  EXPECT_TRUE(point_feasibility(p, circular).feasible);

  Orbit equatorial = worked_orbit();
  equatorial.i_rad = 0.0;
  EXPECT_EQ(point_feasibility(p, equatorial).status, PointStatus::equatorial_orbit);

  // a (1 - e) = 6390 km: above the surface, below a 300 km floor; charges are still reported.
  p.constraints.perigee_altitude_min_m = km_to_m(300.0);
  Orbit low = worked_orbit();
  low.e = 1.0 - 6390.0 / 7100.0;
  const PointFeasibility l = point_feasibility(p, low);
  EXPECT_EQ(l.status, PointStatus::perigee_too_low);
  EXPECT_FALSE(l.feasible);
  EXPECT_TRUE(l.peak_q_h_C_kg);
  EXPECT_NEAR(l.margin, (6378.137 + 300.0 - 6390.0) / (6378.137 + 300.0), 1e-12);
  EXPECT_NEAR(perigee_shortfall(p, low), l.margin, 1e-15);

  // Through the Earth: no charges at all, and no exception.
  Orbit through = worked_orbit();
  through.e = 0.2;
  const PointFeasibility t = point_feasibility(p, through);
  EXPECT_EQ(t.status, PointStatus::perigee_too_low);
  EXPECT_FALSE(t.peak_q_h_C_kg || t.peak_q_g_C_kg || t.peak_q_C_kg);
  EXPECT_GT(t.margin, 0.0);
}

TEST(ReferencePoint, FixedValuesAndMidpointsOfFreeRanges) {
  const auto p = leo_problem(LawSet::secular, DipolePolarity::earth);
  const auto x = reference_point(p);
  EXPECT_EQ(x[0], km_to_m(7100.0));
  EXPECT_EQ(x[1], 0.05);
  EXPECT_EQ(x[2], deg_to_rad(45.0));
  EXPECT_DOUBLE_EQ(x[3], deg_to_rad(180.0));
  EXPECT_DOUBLE_EQ(x[4], deg_to_rad(180.0));
}

TEST(MapAxis, SpansTheRangeExactly) {
  const MapAxis axis{Element::g, {0.1, 2.9}, 7};
  EXPECT_EQ(axis.value(0), 0.1);
  EXPECT_EQ(axis.value(6), 2.9);
  EXPECT_DOUBLE_EQ(axis.value(3), 1.5);
}

TEST(FeasibleMap, EachCellIsThePointEvaluationAtItsCoordinates) {
  const auto p = leo_problem(LawSet::paper, DipolePolarity::paper);
  const MapAxis x{Element::e, {0.0, 0.1}, 11};
  const MapAxis y{Element::g, {0.0, deg_to_rad(360.0)}, 9};
  const FeasibleMap map = feasible_map(p, x, y);
  ASSERT_EQ(map.cells.size(), 99u);
  for (std::size_t iy = 0; iy < y.count; ++iy)
    for (std::size_t ix = 0; ix < x.count; ++ix) {
      Orbit o{km_to_m(7100.0), x.value(ix), deg_to_rad(45.0), deg_to_rad(180.0), y.value(iy)};
      const PointFeasibility expected = point_feasibility(p, o);
      const PointFeasibility& got = map.at(ix, iy);
      EXPECT_EQ(got.peak_q_C_kg, expected.peak_q_C_kg) << ix << "," << iy;
      EXPECT_EQ(got.status, expected.status);
    }
  EXPECT_EQ(map.at(0, 4).status, PointStatus::circular_orbit);  // e = 0 column
  EXPECT_EQ(map.at(5, 4).status, PointStatus::ok);
}

// The secular laws with a balance law's charge go through the vectorized kernel (batch_peak.hpp),
// whose trigonometry is a few ulp off std::sin and std::cos: each cell is the kernel's own peak of
// its orbit, bit for bit (so the kernel ran), and the point evaluation to that rounding, its status
// exactly so, over the singular rows and columns of an e x i grid. h and g are held apart, at
// generic values, so that a swap of the two would show.
TEST(FeasibleMap, OnTheBatchKernelEachCellIsTheKernelsPeakAndThePointEvaluationToRounding) {
  auto p = leo_problem(LawSet::secular, DipolePolarity::earth);
  p.constraints.q_max_C_kg = 5e-3;
  p.range(Element::i) = {0.0, deg_to_rad(180.0)};
  p.range(Element::h) = {deg_to_rad(30.0), deg_to_rad(30.0)};
  p.range(Element::g) = {deg_to_rad(70.0), deg_to_rad(70.0)};
  const MapAxis x{Element::e, {0.0, 0.12}, 31};  // e = 0, and past e = 0.1017 through the Earth
  const MapAxis y{Element::i, {0.0, deg_to_rad(180.0)}, 19};  // both equatorial rows
  const auto close = [](const std::optional<double>& got, const std::optional<double>& expected) {
    if (got.has_value() != expected.has_value()) return false;
    return !got || std::abs(*got - *expected) <= 1e-12 * std::abs(*expected);
  };
  std::size_t by_status[7] = {};
  for (const SunWindow window : {SunWindow::full_year(), SunWindow{deg_to_rad(10.0), deg_to_rad(80.0)}})
    for (const Objective& objective :
         {Objective::larger_single_element(), Objective::constant(Element::h), Objective::constant(Element::g)}) {
      p.window = window;
      p.objective = objective;
      const FeasibleMap map = feasible_map(p, x, y);
      for (std::size_t iy = 0; iy < y.count; ++iy) {
        std::vector<Orbit> row(x.count);
        for (std::size_t ix = 0; ix < x.count; ++ix)
          row[ix] = {km_to_m(7100.0), x.value(ix), y.value(iy), deg_to_rad(30.0), deg_to_rad(70.0)};
        // The row's cells above the surface, as the kernel sees them (those through it get no law).
        std::vector<Orbit> above;
        for (const Orbit& o : row)
          if (o.a_m * (1.0 - o.e) >= p.env.earth_radius_m) above.push_back(o);
        std::vector<PeakBalancingCharges> kernel(above.size());
        secular_peak_balancing_charges(above, p.env, p.window, kernel);
        for (std::size_t ix = 0; ix < x.count; ++ix) {
          SCOPED_TRACE(testing::Message() << "cell " << ix << "," << iy << ", " << objective_key(objective));
          const PointFeasibility expected = point_feasibility(p, row[ix]);
          const PointFeasibility& got = map.at(ix, iy);
          ASSERT_EQ(got.status, expected.status);
          EXPECT_EQ(got.feasible, expected.feasible);
          if (ix < above.size()) {  // e grows along the row: the cells above the surface come first
            EXPECT_EQ(got.peak_q_h_C_kg, kernel[ix].q_h.q_C_kg);
            EXPECT_EQ(got.peak_q_g_C_kg, kernel[ix].q_g.q_C_kg);
            EXPECT_EQ(got.peak_q_C_kg, kernel[ix].q.q_C_kg);
          }
          EXPECT_TRUE(close(got.peak_q_h_C_kg, expected.peak_q_h_C_kg));
          EXPECT_TRUE(close(got.peak_q_g_C_kg, expected.peak_q_g_C_kg));
          EXPECT_TRUE(close(got.peak_q_C_kg, expected.peak_q_C_kg));
          EXPECT_TRUE(close(got.objective_peak_C_kg, expected.objective_peak_C_kg));
          if (std::isfinite(expected.margin)) {
            EXPECT_NEAR(got.margin, expected.margin, 1e-12 * (1.0 + std::abs(expected.margin)));
          } else {
            EXPECT_EQ(got.margin, expected.margin);
          }
          ++by_status[static_cast<int>(got.status)];
        }
      }
    }
  for (const PointStatus s : {PointStatus::ok, PointStatus::circular_orbit, PointStatus::equatorial_orbit,
                              PointStatus::perigee_too_low})
    EXPECT_GT(by_status[static_cast<int>(s)], 0u) << to_string(s);
}

// Along an a axis from inside the Earth the cells through it come first: the kernel gets only the
// others, and each of them is still the point evaluation at its own coordinates.
TEST(FeasibleMap, OnTheBatchKernelCellsThroughTheEarthFirstInARowKeepTheOthersInPlace) {
  auto p = leo_problem(LawSet::secular, DipolePolarity::earth);
  p.range(Element::a) = {km_to_m(6500.0), km_to_m(12000.0)};  // the problem's box must hold a valid orbit
  p.range(Element::e) = {0.2, 0.2};
  p.range(Element::h) = {deg_to_rad(30.0), deg_to_rad(30.0)};
  const MapAxis x{Element::a, {km_to_m(6500.0), km_to_m(12000.0)}, 23};  // perigee below 6378 km up to a = 7973 km
  const MapAxis y{Element::g, {0.0, deg_to_rad(360.0)}, 5};
  const FeasibleMap map = feasible_map(p, x, y);
  std::size_t through = 0, evaluated = 0;
  for (std::size_t iy = 0; iy < y.count; ++iy)
    for (std::size_t ix = 0; ix < x.count; ++ix) {
      const Orbit o{x.value(ix), 0.2, deg_to_rad(45.0), deg_to_rad(30.0), y.value(iy)};
      const PointFeasibility expected = point_feasibility(p, o);
      const PointFeasibility& got = map.at(ix, iy);
      ASSERT_EQ(got.status, expected.status) << ix << "," << iy;
      ASSERT_EQ(got.peak_q_C_kg.has_value(), expected.peak_q_C_kg.has_value()) << ix << "," << iy;
      if (expected.peak_q_C_kg) {
        EXPECT_NEAR(*got.peak_q_C_kg, *expected.peak_q_C_kg, 1e-12 * *expected.peak_q_C_kg) << ix << "," << iy;
        ++evaluated;
      } else {
        EXPECT_EQ(got.margin, expected.margin);
        ++through;
      }
    }
  EXPECT_GT(through, 0u);
  EXPECT_GT(evaluated, through);
}

TEST(FeasibleMap, IdenticalWhateverTheThreadCount) {
  auto p = leo_problem(LawSet::secular, DipolePolarity::earth);
  p.constraints.q_max_C_kg = 5e-3;
  const MapAxis x{Element::e, {0.0, 0.12}, 37};  // past e = 0.1017 the perigee is under the surface
  const MapAxis y{Element::h, {0.0, deg_to_rad(360.0)}, 23};
  MapOptions one;
  one.threads = 1;
  const FeasibleMap reference = feasible_map(p, x, y, one);
  for (const unsigned threads : {2u, 3u, 8u, 0u}) {
    MapOptions options;
    options.threads = threads;
    const FeasibleMap other = feasible_map(p, x, y, options);
    ASSERT_EQ(other.cells.size(), reference.cells.size());
    for (std::size_t k = 0; k < reference.cells.size(); ++k) {
      const auto& a = reference.cells[k];
      const auto& b = other.cells[k];
      ASSERT_TRUE(a.peak_q_h_C_kg == b.peak_q_h_C_kg && a.peak_q_g_C_kg == b.peak_q_g_C_kg &&
                  a.peak_q_C_kg == b.peak_q_C_kg && a.status == b.status && a.feasible == b.feasible &&
                  a.margin == b.margin)
          << "cell " << k << " with " << threads << " threads";
    }
  }
  // The grid holds all kinds of cells, so the comparison covered each.
  std::size_t feasible = 0, infeasible_ok = 0, circular = 0, through = 0;
  for (const auto& c : reference.cells) {
    feasible += c.feasible;
    infeasible_ok += !c.feasible && c.status == PointStatus::ok;
    circular += c.status == PointStatus::circular_orbit;
    through += c.status == PointStatus::perigee_too_low;
  }
  EXPECT_GT(feasible, 0u);
  EXPECT_GT(infeasible_ok, 0u);
  EXPECT_EQ(circular, y.count);
  EXPECT_GT(through, 0u);
}

TEST(FeasibleMap, ReportsProgressForEveryCell) {
  const auto p = leo_problem(LawSet::secular, DipolePolarity::earth);
  std::atomic<std::size_t> done{0};
  MapOptions options;
  options.threads = 3;
  options.on_cells_done = [&](std::size_t n) { done += n; };
  feasible_map(p, {Element::e, {0.01, 0.1}, 5}, {Element::g, {0.0, 1.0}, 7}, options);
  EXPECT_EQ(done.load(), 35u);
}

TEST(FeasibleMap, UsesACustomCellEvaluatorAndRethrowsItsErrors) {
  const auto p = leo_problem(LawSet::secular, DipolePolarity::earth);
  MapOptions options;
  options.threads = 2;
  options.evaluate_cell = [](std::size_t cell, const std::array<double, element_count>& x) {
    PointFeasibility point;
    point.peak_q_h_C_kg = static_cast<double>(cell);
    point.peak_q_C_kg = x[1] + x[4];
    return point;
  };
  const FeasibleMap map = feasible_map(p, {Element::e, {0.01, 0.1}, 4}, {Element::g, {0.0, 1.0}, 3}, options);
  EXPECT_DOUBLE_EQ(*map.at(3, 2).peak_q_C_kg, 1.1);
  for (std::size_t k = 0; k < map.cells.size(); ++k) EXPECT_EQ(*map.cells[k].peak_q_h_C_kg, static_cast<double>(k));
  options.evaluate_cell = [](std::size_t, const std::array<double, element_count>& x) -> PointFeasibility {
    if (x[4] > 0.5) throw std::runtime_error("cell failed");
    return {};
  };
  EXPECT_THROW(feasible_map(p, {Element::e, {0.01, 0.1}, 4}, {Element::g, {0.0, 1.0}, 30}, options),
               std::runtime_error);
}

TEST(FeasibleMap, RefusesBadAxes) {
  const auto p = leo_problem(LawSet::secular, DipolePolarity::earth);
  const MapAxis e{Element::e, {0.0, 0.1}, 10};
  EXPECT_THROW(feasible_map(p, e, e), InputError);                                        // same element
  EXPECT_THROW(feasible_map(p, e, {Element::g, {0.0, 1.0}, 1}), InputError);              // one point
  EXPECT_THROW(feasible_map(p, e, {Element::a, p.range(Element::a), 10}), InputError);    // fixed range
  EXPECT_THROW(feasible_map(p, {Element::e, {0.0, 1.0}, 10}, {Element::g, {0.0, 1.0}, 10}), InputError);
  EXPECT_THROW(feasible_map(p, e, {Element::i, {0.0, deg_to_rad(190.0)}, 10}), InputError);
  EXPECT_THROW(feasible_map(p, e, {Element::a, {-1.0, 7e6}, 10}), InputError);
  auto bad = p;
  bad.constraints.q_max_C_kg = 0.0;
  EXPECT_THROW(feasible_map(bad, e, {Element::g, {0.0, 1.0}, 10}), InputError);
  try {
    feasible_map(p, e, {Element::a, p.range(Element::a), 10});
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.field(), "y");
    EXPECT_NE(error.allowed().find("explicit range"), std::string::npos);
  }
}

}  // namespace
}  // namespace qbal

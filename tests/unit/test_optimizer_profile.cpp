// The optimizer on small charge-profile problems (the switched history holding h and g, two free
// elements): with a cylindrical shadow, with a window of one date, and with a window wider than
// 180 deg. At each optimum the formulation's peak, the max over its window parts, is the
// objective's exact peak over the whole window (qbal::objective_peak), which is what the
// candidates over parts of the window (formulation.hpp) promise.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fmt/format.h>
#include <string>
#include <vector>

#include "qbal/formulation.hpp"
#include "qbal/objective.hpp"
#include "qbal/optimizer.hpp"
#include "qbal/problem.hpp"

namespace {

using qbal::Element;
using qbal::units::deg_to_rad;

// a = 7100 km and i = 45 deg, h = 40 deg fixed; e in [0.02, 0.08] and g in [10, 70] deg free, with
// a 200 km perigee limit (e <= 0.0735).
qbal::Problem small_profile(const qbal::SunWindow& window, qbal::ShadowModel shadow) {
  qbal::Problem p;
  p.name = "small switched profile";
  p.range(Element::a) = {7100e3, 7100e3};
  p.range(Element::e) = {0.02, 0.08};
  p.range(Element::i) = {deg_to_rad(45.0), deg_to_rad(45.0)};
  p.range(Element::h) = {deg_to_rad(40.0), deg_to_rad(40.0)};
  p.range(Element::g) = {deg_to_rad(10.0), deg_to_rad(70.0)};
  p.constraints.perigee_altitude_min_m = 200e3;
  p.window = window;
  p.shadow = shadow;
  return p;
}

// The optimum's point in the formulation's unit box.
std::vector<double> unit_point(const qbal::Problem& p, const qbal::Summary& s) {
  const std::array<double, qbal::element_count> x{s.orbit.a_m, s.orbit.e, s.orbit.i_rad, s.orbit.h_rad, s.orbit.g_rad};
  std::vector<double> u;
  for (std::size_t k = 0; k < qbal::element_count; ++k) {
    const qbal::ElementRange& r = p.orbit[k];
    if (!r.fixed()) u.push_back((x[k] - r.lo) / (r.hi - r.lo));
  }
  return u;
}

// The max over the formulation's window parts at the optimum is the exact peak over the window,
// and is what the Summary reports.
void expect_parts_reach_the_peak(const qbal::Problem& p, const qbal::Summary& s, const std::string& label) {
  ASSERT_TRUE(s.usable) << label << ": " << s.message;
  ASSERT_EQ(s.objective_value.status, qbal::ChargeStatus::ok) << label << ": " << s.message;
  const qbal::ObjectivePeak exact = qbal::objective_peak(p.objective, p.law_set, p.shadow, s.orbit, p.env, p.window);
  ASSERT_TRUE(exact.charge.q_C_kg) << label;
  const qbal::Formulation f(p);
  ASSERT_TRUE(f.on_charge_profile()) << label;
  const double over_parts = f.peak_charge(unit_point(p, s));
  EXPECT_NEAR(over_parts / *exact.charge.q_C_kg, 1.0, 1e-9)
      << label << fmt::format(": max over {} parts {:.12e} C/kg, peak over the window {:.12e} C/kg",
                              f.candidates().size(), over_parts, *exact.charge.q_C_kg);
  EXPECT_EQ(*s.objective_value.q_C_kg, *exact.charge.q_C_kg) << label;
}

TEST(ProfileOptimizer, CylindricalShadowOptimumIsCertified) {
  const qbal::Problem p = small_profile({0.0, deg_to_rad(90.0)}, qbal::ShadowModel::cylindrical);
  const qbal::Summary s = qbal::optimize(p);
  EXPECT_EQ(s.gradients, qbal::GradientSource::envelope_theorem);
  expect_parts_reach_the_peak(p, s, "cylindrical shadow, window 0:90 deg");
}

// One date: one candidate, and the optimum's peak is the charge at that date.
TEST(ProfileOptimizer, SingleDateWindow) {
  const qbal::Problem p = small_profile(qbal::SunWindow::at(deg_to_rad(30.0)), qbal::ShadowModel::none);
  EXPECT_EQ(qbal::Formulation(p).candidates().size(), 1u);
  const qbal::Summary s = qbal::optimize(p);
  expect_parts_reach_the_peak(p, s, "single date 30 deg");
}

// Without a shadow the parts cover one half-turn only (t* has period pi); with one, the whole window.
TEST(ProfileOptimizer, WindowWiderThanAHalfTurn) {
  const qbal::SunWindow wide{deg_to_rad(20.0), deg_to_rad(250.0)};
  for (const qbal::ShadowModel shadow : {qbal::ShadowModel::none, qbal::ShadowModel::cylindrical}) {
    const qbal::Problem p = small_profile(wide, shadow);
    const qbal::Summary s = qbal::optimize(p);
    expect_parts_reach_the_peak(p, s, fmt::format("window 20:250 deg, shadow {}", qbal::to_string(shadow)));
  }
}

}  // namespace

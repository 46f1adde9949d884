// The formulation (formulation.hpp): its candidates rebuild the exact peak, its gradients match
// finite differences (in the spirit of Ceres' GradientChecker: relative error per component, random
// points in random boxes, for every law set that offers gradients), and it never yields NaN, even
// where a Lorentz rate vanishes inside the box or the box touches e = 0 or i = 0.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <random>
#include <vector>

#include "qbal/formulation.hpp"
#include "qbal/balance.hpp"
#include "qbal/law_set.hpp"

namespace {

using qbal::Element;
using qbal::units::deg_to_rad;

qbal::ElementRange range_deg(double lo, double hi) { return {deg_to_rad(lo), deg_to_rad(hi)}; }

qbal::Problem leo_box() {
  qbal::Problem p;
  p.range(Element::a) = {6878e3, 7378e3};
  p.range(Element::e) = {0.001, 0.1};
  p.range(Element::i) = range_deg(45, 45);
  p.range(Element::h) = range_deg(0, 360);
  p.range(Element::g) = range_deg(0, 360);
  p.constraints.perigee_altitude_min_m = 300e3;
  return p;
}

// A random box: some elements fixed, windows of every kind, every objective.
qbal::Problem random_box(std::mt19937_64& rng, qbal::LawSet law_set) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  qbal::Problem p;
  p.law_set = law_set;
  p.env.dipole = unit(rng) < 0.5 ? qbal::DipolePolarity::earth : qbal::DipolePolarity::paper;
  const double a_lo = 6900e3 + 30000e3 * unit(rng) * unit(rng);
  p.range(Element::a) = {a_lo, a_lo + (unit(rng) < 0.3 ? 0.0 : 3000e3 * unit(rng))};
  const double e_lo = 0.005 + 0.1 * unit(rng);
  p.range(Element::e) = {e_lo, e_lo + (unit(rng) < 0.3 ? 0.0 : 0.05 * unit(rng))};
  const double i_lo = 10.0 + 140.0 * unit(rng);
  p.range(Element::i) = range_deg(i_lo, i_lo + (unit(rng) < 0.3 ? 0.0 : 20.0 * unit(rng)));
  for (const Element el : {Element::h, Element::g}) {
    const double lo = 360.0 * unit(rng);
    p.range(el) = range_deg(lo, lo + (unit(rng) < 0.2 ? 0.0 : 360.0 * unit(rng)));
  }
  const double theta = 2.0 * qbal::units::pi * unit(rng);
  const double w = unit(rng);
  p.window = w < 0.3 ? qbal::SunWindow::full_year()
             : w < 0.8 ? qbal::SunWindow{theta, theta + deg_to_rad(170.0 * unit(rng))}
                       : qbal::SunWindow::at(theta);
  const double o = unit(rng);
  p.objective = o < 0.4 ? qbal::Objective::larger_single_element() : o < 0.7 ? qbal::Objective::constant(qbal::Element::h) : qbal::Objective::constant(qbal::Element::g);
  return p;
}

std::vector<double> random_point(std::mt19937_64& rng, std::size_t n) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> u(n);
  for (double& v : u) v = unit(rng);
  return u;
}

// Compares grad (the problem's) with central differences of value(x), component by component,
// relative to the larger of the two.
// A component where the forward and backward differences disagree sits on a kink (where the
// crest leaves the window, or where the largest candidate changes in a max) and is not compared;
// how many were skipped is returned so that a caller can bound it.
struct GradientCheck {
  std::size_t compared = 0;
  std::size_t skipped_at_kinks = 0;
  double worst_relative_error = 0.0;
};

template <class Value>
void check_gradient(GradientCheck& check, std::span<const double> x, std::span<const double> grad, Value&& value,
                    const std::string& what, double tolerance = 1e-6) {
  constexpr double h = 1e-6;
  const double f0 = value(std::vector<double>(x.begin(), x.end()));
  double scale = 0.0;
  for (const double g : grad) scale = std::max(scale, std::abs(g));
  for (std::size_t k = 0; k < x.size(); ++k) {
    std::vector<double> plus(x.begin(), x.end()), minus(x.begin(), x.end());
    // Stay inside the unit box (the formulation clamps there, which would bend the difference).
    const double step = std::min({h, 1.0 - x[k], x[k]});
    if (step < h) continue;
    plus[k] += step;
    minus[k] -= step;
    const double fp = value(plus), fm = value(minus);
    const double forward = (fp - f0) / step, backward = (f0 - fm) / step;
    const double central = (fp - fm) / (2.0 * step);
    // A difference of values near |f| carries rounding of about eps |f| / step: that much (times
    // 100) of the disagreement is forgiven; components below 1e-7 of the largest are compared
    // against that size.
    const double rounding =
        100.0 * std::numeric_limits<double>::epsilon() * std::max({std::abs(f0), std::abs(fp), std::abs(fm)}) / step;
    const double floor = 1e-7 * std::max(scale, std::abs(central)) + 1e-300;
    if (std::abs(forward - backward) > 1e-3 * std::max({std::abs(forward), std::abs(backward), floor}) + rounding) {
      ++check.skipped_at_kinks;
      continue;
    }
    const double error = std::max(0.0, std::abs(grad[k] - central) - rounding) /
                         std::max({std::abs(grad[k]), std::abs(central), floor});
    ++check.compared;
    check.worst_relative_error = std::max(check.worst_relative_error, error);
    EXPECT_LE(error, tolerance) << what << ", component " << k << ": analytic " << grad[k] << ", central difference "
                                << central;
  }
}

// Every gradient a solver sees: the epigraph's objective and inequalities and the penalized peak.
void check_smooth_problem(GradientCheck& check, const qbal::SmoothProblem& problem, std::span<const double> x,
                          const std::string& label) {
  std::vector<double> grad(problem.dimension());
  problem.objective(x, grad);
  check_gradient(check, x, grad, [&](const std::vector<double>& y) { return problem.objective(y, {}); },
                 label + " objective");
  for (std::size_t j = 0; j < problem.inequality_count(); ++j) {
    problem.inequality(j, x, grad);
    check_gradient(check, x, grad, [&](const std::vector<double>& y) { return problem.inequality(j, y, {}); },
                   label + " " + problem.inequality_name(j));
  }
}

void check_law_set(qbal::LawSet law_set, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  GradientCheck check;
  for (int box = 0; box < 40; ++box) {
    const qbal::Problem p = random_box(rng, law_set);
    const qbal::Formulation f(p);
    if (f.dimension() == 0) continue;
    ASSERT_EQ(f.gradient_source(), qbal::GradientSource::automatic_differentiation);
    for (int point = 0; point < 5; ++point) {
      const std::vector<double> u = random_point(rng, f.dimension());
      const qbal::EpigraphProblem epigraph(f, qbal::EpigraphProblem::charge_scale_at(f, u));
      std::vector<double> x = epigraph.start_at(u);
      x.back() *= 0.7;  // off the start's s, so that s's own derivative is exercised off the boundary
      const std::string label = fmt::format("{} box {} point {}", to_string(law_set), box, point);
      check_smooth_problem(check, epigraph, x, label + " epigraph");
      check_smooth_problem(check, qbal::PenalizedPeakProblem(f), u, label + " penalized");
    }
  }
  EXPECT_GT(check.compared, 2000u);
  EXPECT_LT(static_cast<double>(check.skipped_at_kinks), 0.02 * static_cast<double>(check.compared))
      << "too many components on kinks: " << check.skipped_at_kinks << " of " << check.compared;
  std::cout << fmt::format("{}: {} components compared, {} skipped at kinks, worst relative error {:.2e}\n",
                           to_string(law_set), check.compared, check.skipped_at_kinks, check.worst_relative_error);
}

TEST(FormulationGradients, SecularMatchesFiniteDifferences) { check_law_set(qbal::LawSet::secular, 11); }

// The switched profile's peak over the window, differentiated by the envelope theorem at the dual
// optimum and at the peak's sun longitude (least_peak_gradient), against central differences of
// the peak itself (each a new window search and convex solve).
TEST(FormulationGradients, SwitchedProfileEnvelopeMatchesFiniteDifferences) {
  std::mt19937_64 rng(17);
  GradientCheck check;
  for (int box = 0; box < 12; ++box) {
    qbal::Problem p = random_box(rng, qbal::LawSet::secular);
    p.objective = qbal::Objective::switched(qbal::HeldSet{Element::h, Element::g});
    const qbal::Formulation f(p);
    if (f.dimension() == 0) continue;
    ASSERT_EQ(f.gradient_source(), qbal::GradientSource::envelope_theorem);
    for (int point = 0; point < 3; ++point) {
      const std::vector<double> u = random_point(rng, f.dimension());
      std::vector<double> grad(f.dimension());
      for (std::size_t j = 0; j < f.candidates().size(); ++j) {
        f.squared_charge(j, u, grad);
        check_gradient(check, u, grad, [&](const std::vector<double>& y) { return f.squared_charge(j, y, {}); },
                       fmt::format("switched h,g box {} point {} part {}", box, point, j));
      }
    }
  }
  EXPECT_GT(check.compared, 300u);
  // A kink of the peak (two parts' maxima meeting) is skipped, not compared: few are expected.
  EXPECT_LE(static_cast<double>(check.skipped_at_kinks), 0.02 * static_cast<double>(check.compared));
  std::cout << fmt::format("switched h,g: {} components compared, {} skipped at kinks, worst relative error {:.2e}\n",
                           check.compared, check.skipped_at_kinks, check.worst_relative_error);
}
TEST(FormulationGradients, PaperMatchesFiniteDifferences) { check_law_set(qbal::LawSet::paper, 12); }

// The quadrature law set has no closed form: its gradients are central differences. Its mean-
// anomaly average is the secular law set's (to ~1e-12), so its gradients must match the secular
// set's exact ones.
TEST(FormulationGradients, QuadratureDifferencesMatchSecularDerivatives) {
  std::mt19937_64 rng(13);
  double worst = 0.0;
  for (int box = 0; box < 6; ++box) {
    qbal::Problem p = random_box(rng, qbal::LawSet::quadrature);
    p.window = qbal::SunWindow::full_year();
    const qbal::Formulation quadrature(p);
    p.law_set = qbal::LawSet::secular;
    const qbal::Formulation secular(p);
    if (quadrature.dimension() == 0) continue;
    ASSERT_EQ(quadrature.gradient_source(), qbal::GradientSource::central_differences);
    const std::size_t m = quadrature.candidates().size(), n = quadrature.dimension();
    for (int point = 0; point < 3; ++point) {
      // Interior points and points on a face of the box (one-sided differences there).
      std::vector<double> u = random_point(rng, n);
      if (point == 2) u[0] = 1.0;
      std::vector<double> vq(m), vs(m), jq(m * n), js(m * n);
      quadrature.squared_charges(u, vq, jq);
      secular.squared_charges(u, vs, js);
      for (std::size_t j = 0; j < m; ++j) {
        EXPECT_NEAR(vq[j], vs[j], 1e-10 * *std::max_element(vs.begin(), vs.end()));
        double scale = 0.0;
        for (std::size_t k = 0; k < n; ++k) scale = std::max(scale, std::abs(js[j * n + k]));
        for (std::size_t k = 0; k < n; ++k) {
          const double error = std::abs(jq[j * n + k] - js[j * n + k]) / std::max(std::abs(js[j * n + k]), 1e-6 * scale);
          worst = std::max(worst, error);
          EXPECT_LE(error, 1e-5) << "box " << box << " point " << point << " candidate " << j << " component " << k;
        }
      }
    }
  }
  std::cout << fmt::format("quadrature: worst relative error against the secular derivatives {:.2e}\n", worst);
}

// max over the candidates is the exact peak of peak_charges (peak.hpp), for every kind of window.
TEST(FormulationCandidates, LargestIsTheExactPeak) {
  std::mt19937_64 rng(21);
  for (int box = 0; box < 200; ++box) {
    const qbal::Problem p = random_box(rng, box % 2 == 0 ? qbal::LawSet::secular : qbal::LawSet::paper);
    const qbal::Formulation f(p);
    const std::vector<double> u = random_point(rng, f.dimension());
    const qbal::Orbit o = qbal::orbit_at(f.elements_at(u));
    const qbal::PeakCharges exact = qbal::peak_charges(qbal::averaged_rates(p.law_set, o, p.env), p.window);
    const double expected = p.objective == qbal::Objective::constant(qbal::Element::h)   ? exact.q_h
                            : p.objective == qbal::Objective::constant(qbal::Element::g) ? exact.q_g
                                                                           : std::max(exact.q_h, exact.q_g);
    EXPECT_NEAR(f.peak_charge(u), expected, 1e-12 * expected) << "box " << box;
  }
}

TEST(FormulationCandidates, OnePerWindowKind) {
  using qbal::Objective;
  EXPECT_EQ(qbal::peak_candidates(Objective::larger_single_element(), qbal::ShadowModel::none, qbal::SunWindow::full_year()).size(), 2u);
  EXPECT_EQ(qbal::peak_candidates(Objective::constant(Element::h), qbal::ShadowModel::none, {0.0, deg_to_rad(180.0)}).size(), 1u);
  EXPECT_EQ(qbal::peak_candidates(Objective::constant(Element::g), qbal::ShadowModel::none, {0.0, deg_to_rad(90.0)}).size(), 3u);
  EXPECT_EQ(qbal::peak_candidates(Objective::larger_single_element(), qbal::ShadowModel::none, qbal::SunWindow::at(1.0)).size(), 2u);
}

// A charge profile's candidates say which sun longitudes they are the peak over: a single date is
// one part, and is named as the date it is, not as "part 1 of 4".
TEST(FormulationCandidates, ProfileCandidatesNameTheirPartOfTheWindow) {
  using qbal::Objective;
  const auto single = qbal::peak_candidates(Objective{}, qbal::ShadowModel::none, qbal::SunWindow::at(deg_to_rad(30.0)));
  ASSERT_EQ(single.size(), 1u);
  EXPECT_EQ(qbal::describe(single[0]), "the charge profile at the window's single date (sun longitude 30 deg)");
  const auto quarter = qbal::peak_candidates(Objective{}, qbal::ShadowModel::none, {0.0, deg_to_rad(90.0)});
  ASSERT_EQ(quarter.size(), qbal::profile_window_part_count);
  EXPECT_EQ(qbal::describe(quarter[0]),
            "the charge profile's peak over sun longitudes 0 to 22.5 deg (part 1 of 4 of the window)");
  EXPECT_EQ(qbal::describe(quarter[3]),
            "the charge profile's peak over sun longitudes 67.5 to 90 deg (part 4 of 4 of the window)");
}

// A window of a whole period (half a year without a shadow, a year with one) starts its parts a
// golden-section fraction of a part late, so that no part ends at 0, 45, 90 or 135 deg, where a
// symmetric orbit's peak lies; a half-year typed in degrees, a hair short of pi, is one too.
TEST(FormulationCandidates, WholePeriodPartsEndOffTheSymmetricAngles) {
  const double golden = 0.3819660112501051;
  const struct {
    qbal::SunWindow window;
    qbal::ShadowModel shadow;
    double period_rad;
  } cases[] = {{qbal::SunWindow::full_year(), qbal::ShadowModel::none, qbal::units::pi},
               {{deg_to_rad(51.0), deg_to_rad(231.0)}, qbal::ShadowModel::none, qbal::units::pi},
               {qbal::SunWindow::full_year(), qbal::ShadowModel::cylindrical, qbal::units::two_pi}};
  for (const auto& c : cases) {
    const std::vector<qbal::SunWindow> parts = qbal::profile_window_parts(c.window, c.shadow);
    ASSERT_EQ(parts.size(), qbal::profile_window_part_count);
    const double part = c.period_rad / static_cast<double>(qbal::profile_window_part_count);
    EXPECT_NEAR(parts.front().lo_rad, c.window.lo_rad + golden * part, 1e-12);
    EXPECT_NEAR(parts.back().hi_rad, parts.front().lo_rad + c.period_rad, 1e-12);
    for (std::size_t j = 1; j < parts.size(); ++j) EXPECT_EQ(parts[j].lo_rad, parts[j - 1].hi_rad);
  }
  // Short of a period the parts tile the window itself.
  const std::vector<qbal::SunWindow> partial =
      qbal::profile_window_parts({deg_to_rad(10.0), deg_to_rad(100.0)}, qbal::ShadowModel::none);
  EXPECT_EQ(partial.front().lo_rad, deg_to_rad(10.0));
  EXPECT_EQ(partial.back().hi_rad, deg_to_rad(100.0));
}

// At i = 90 deg, g = 45 deg the Lorentz rate of g per unit charge vanishes for every a and e, and
// the box also reaches e = 0 and i = 0: values and gradients stay finite, and the charge where the
// authority vanishes is very large rather than infinite.
TEST(FormulationSingularities, NoNaNWhereChargesAreUnbounded) {
  qbal::Problem p = leo_box();
  p.range(Element::e) = {0.0, 0.1};
  p.range(Element::i) = range_deg(0, 90);
  p.range(Element::g) = range_deg(0, 45);
  p.objective = qbal::Objective::constant(qbal::Element::g);
  const qbal::Formulation f(p);
  ASSERT_EQ(f.dimension(), 5u);
  const qbal::EpigraphProblem epigraph(f, 1e-3);
  const qbal::PenalizedPeakProblem penalized(f);
  std::mt19937_64 rng(31);
  std::vector<std::vector<double>> points{{0.5, 0.5, 1.0, 0.5, 1.0},  // i = 90, g = 45: no authority over g
                                          {0.5, 0.0, 0.5, 0.5, 0.5},  // e = 0
                                          {0.5, 0.5, 0.0, 0.5, 0.5},  // i = 0
                                          {0.0, 0.0, 0.0, 0.0, 0.0}};
  for (int k = 0; k < 50; ++k) points.push_back(random_point(rng, 5));
  for (const auto& u : points) {
    std::vector<double> values(f.candidates().size()), jacobian(values.size() * 5), grad(5);
    f.squared_charges(u, values, jacobian);
    for (const double v : values) EXPECT_TRUE(std::isfinite(v));
    for (const double d : jacobian) EXPECT_TRUE(std::isfinite(d));
    EXPECT_TRUE(std::isfinite(penalized.objective(u, grad)));
    for (const double d : grad) EXPECT_TRUE(std::isfinite(d));
    std::vector<double> x = epigraph.start_at(u), xgrad(6);
    for (std::size_t j = 0; j < epigraph.inequality_count(); ++j) {
      EXPECT_TRUE(std::isfinite(epigraph.inequality(j, x, xgrad)));
      for (const double d : xgrad) EXPECT_TRUE(std::isfinite(d));
    }
  }
  // Where the authority vanishes the charge is huge (compare the LEO peaks of ~1e-3 C/kg).
  EXPECT_GT(f.peak_charge(points[0]), 1e3);
}

// The epigraph start meets every peak constraint, with the largest one active.
TEST(FormulationEpigraph, StartMeetsThePeakConstraints) {
  const qbal::Formulation f(leo_box());
  const std::vector<double> u{0.2, 0.7, 0.4, 0.9};
  const qbal::EpigraphProblem epigraph(f, qbal::EpigraphProblem::charge_scale_at(f, u));
  const std::vector<double> x = epigraph.start_at(u);
  EXPECT_DOUBLE_EQ(x.back(), 1.0);
  double largest = -1.0;
  for (std::size_t j = 0; j + 1 < epigraph.inequality_count(); ++j) largest = std::max(largest, epigraph.inequality(j, x, {}));
  EXPECT_NEAR(largest, 0.0, 1e-15);
}

TEST(FormulationPerigee, MarginIsTheRelativePerigeeShortfall) {
  const qbal::Formulation f(leo_box());
  // a = 6878 km, e = 0.1: perigee radius 6190.2 km against 6678.137 km.
  const std::vector<double> u{0.0, 1.0, 0.5, 0.5};
  EXPECT_NEAR(f.perigee_margin(u, {}), 1.0 - 6878.0 * 0.9 / 6678.137, 1e-14);
}

TEST(FormulationInput, RefusesBoxesThatCannotBeSolved) {
  qbal::Problem reversed = leo_box();
  reversed.range(Element::e) = {0.1, 0.01};
  EXPECT_THROW(qbal::Formulation{reversed}, qbal::InputError);
  qbal::Problem unreachable = leo_box();
  unreachable.constraints.perigee_altitude_min_m = 2000e3;  // a(1 - e) - R_E is at most 998 km here
  EXPECT_THROW(qbal::Formulation{unreachable}, qbal::InputError);
  qbal::Problem hyperbolic = leo_box();
  hyperbolic.range(Element::e) = {0.5, 1.0};
  EXPECT_THROW(qbal::Formulation{hyperbolic}, qbal::InputError);
}

}  // namespace

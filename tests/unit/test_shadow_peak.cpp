// The windowed peak search (shadow_peak.hpp) on functions whose maxima are known, and the shadow
// peak of the charges without a shadow against peak.hpp's closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <utility>

#include "qbal/balance.hpp"
#include "qbal/errors.hpp"
#include "qbal/law_set.hpp"
#include "qbal/shadow_peak.hpp"
#include "qbal/units.hpp"
#include "support/random_orbits.hpp"

namespace {

using qbal::SunWindow;
using qbal::units::pi;
using qbal::units::two_pi;

// window_peaks for values(th) and shape(th) given apart: a piece's shape changes nothing here.
template <std::size_t K, class Values, class Shape>
std::array<qbal::WindowPeak, K> peaks_of(Values values, Shape shape, const SunWindow& window) {
  return qbal::window_peaks<K>(
      [&](double th) { return qbal::ShapedValues<K>{shape(th), values(th)}; },
      [&](double lo, double hi, int shape_lo) { return qbal::bisect_shape_change(shape, lo, hi, shape_lo); },
      [&](double th, int) { return values(th); }, window);
}

// 1 + 0.3 cos(th - 1) + 0.2 cos(3 th + 0.5): a known smooth function with several local maxima,
// maximized here by a fine scan refined with Newton's method on its derivative.
double smooth(double th) { return 1.0 + 0.3 * std::cos(th - 1.0) + 0.2 * std::cos(3.0 * th + 0.5); }

TEST(WindowPeaks, FindsTheGlobalMaximumOfASmoothFunction) {
  double best = 0.0, best_th = 0.0;
  for (int k = 0; k < 1000000; ++k) {
    const double th = two_pi * k / 1000000;
    if (smooth(th) > best) best = smooth(th), best_th = th;
  }
  for (int it = 0; it < 20; ++it) {
    const double d1 = -0.3 * std::sin(best_th - 1.0) - 0.6 * std::sin(3.0 * best_th + 0.5);
    const double d2 = -0.3 * std::cos(best_th - 1.0) - 1.8 * std::cos(3.0 * best_th + 0.5);
    best_th -= d1 / d2;
  }
  const auto peak = peaks_of<1>([](double th) { return std::array<double, 1>{smooth(th)}; },
                                [](double) { return 0; }, SunWindow::full_year());
  EXPECT_NEAR(peak[0].value, smooth(best_th), 1e-14);
  EXPECT_NEAR(peak[0].theta_rad, best_th, 1e-7);
}

// A cusp where the shape changes: f = 1 - sqrt(th - t0) past t0, rising before it. The maximum is
// the cusp itself, which no smooth refinement would find.
TEST(WindowPeaks, FindsAMaximumOnACusp) {
  const double t0 = 2.0;
  const auto f = [&](double th) {
    return std::array<double, 1>{th < t0 ? 1.0 - 0.1 * (t0 - th) : 1.0 - std::sqrt(th - t0)};
  };
  const auto shape = [&](double th) { return th < t0 ? 0 : 1; };
  const auto peak = peaks_of<1>(f, shape, SunWindow{0.5, 3.0});
  EXPECT_NEAR(peak[0].value, 1.0, 1e-10);
  EXPECT_NEAR(peak[0].theta_rad, t0, 1e-9);
}

// Past a cusp the function first falls like a square root, then a bump within the grid step lifts it
// above the cusp's value, and it is back below by the next sample. A probe just past the cusp sees
// only the fall; the search must still find the bump's top, for a wide bump and for a narrow one
// that a first golden-section step from the cusp (at 0.38 of the step) would land before.
TEST(WindowPeaks, FindsAMaximumJustPastACuspThatFirstFalls) {
  const double t0 = 2.0;  // the next grid sample is some 0.038 rad past t0
  for (const auto& [bump_lo, bump_hi] : {std::pair{0.0, 0.03}, std::pair{0.015, 0.023}}) {
    SCOPED_TRACE(bump_lo);
    const auto f = [&](double th) {
      if (th < t0) return std::array<double, 1>{1.0 - 0.1 * (t0 - th)};
      const double x = th - t0;
      const double bump = x > bump_lo && x < bump_hi ? 0.05 * std::sin(pi * (x - bump_lo) / (bump_hi - bump_lo)) : 0.0;
      return std::array<double, 1>{1.0 - 0.01 * std::sqrt(x) + bump};
    };
    const auto shape = [&](double th) { return th < t0 ? 0 : 1; };
    double best = 0.0;
    for (int k = 0; k <= 300000; ++k) best = std::max(best, f(t0 + bump_hi * k / 300000)[0]);
    ASSERT_GT(best, 1.04);
    const auto peak = peaks_of<1>(f, shape, SunWindow{0.5, 3.0});
    EXPECT_NEAR(peak[0].value, best, 1e-9);
  }
}

TEST(WindowPeaks, SingleDateAndWindowEnds) {
  const auto f = [](double th) { return std::array<double, 2>{th, -th}; };
  const auto none = [](double) { return 0; };
  const auto at = peaks_of<2>(f, none, SunWindow::at(1.25));
  EXPECT_EQ(at[0].value, 1.25);
  EXPECT_EQ(at[1].value, -1.25);
  const auto w = peaks_of<2>(f, none, SunWindow{0.5, 1.5});
  EXPECT_EQ(w[0].value, 1.5);   // rising: the upper end
  EXPECT_EQ(w[1].value, -0.5);  // falling: the lower end
  EXPECT_THROW(peaks_of<2>(f, none, SunWindow{1.0, 0.0}), qbal::InputError);
}

// Without a shadow the rates are A cos(th - phi): the search must agree with peak.hpp's exact peak.
TEST(ShadowPeakCharges, WithoutShadowMatchesTheClosedFormPeak) {
  const qbal::Environment env;
  double worst = 0.0;
  int k = 0;
  for (const qbal::Orbit& o : qbal::test_support::random_orbits(200, 0x9eac)) {
    const SunWindow window = k++ % 2 == 0 ? SunWindow::full_year() : SunWindow{0.3 * k, 0.3 * k + 0.1 * (k % 30)};
    const auto search = qbal::shadow_peak_charges(o, env, window, qbal::ShadowModel::none);
    const auto exact = qbal::peak_charges(qbal::secular_rates(o, env), window);
    const double err = std::max(std::abs(search.q_h.q_C_kg / exact.q_h - 1.0), std::abs(search.q_g.q_C_kg / exact.q_g - 1.0));
    worst = std::max(worst, err);
    EXPECT_EQ(search.q_h.shadow_fraction, 0.0);
  }
  std::printf("worst relative difference from the closed-form peak: %.2e\n", worst);
  EXPECT_LT(worst, 1e-12);
}

// The worked point (m = +z) over a year with the cylindrical shadow: where it peaks and how dark it is there.
TEST(ShadowPeakCharges, WorkedPointFullYear) {
  qbal::Environment env;
  env.dipole = qbal::DipolePolarity::paper;
  const qbal::Orbit o = qbal::orbit_from_km_deg(7100.0, 0.05, 45.0, qbal::units::rad_to_deg(0.7), qbal::units::rad_to_deg(1.1));
  const auto p = qbal::shadow_peak_charges(o, env, SunWindow::full_year(), qbal::ShadowModel::cylindrical);
  const auto sunlit = qbal::peak_charges(qbal::secular_rates(o, env), SunWindow::full_year());
  std::printf("worked point, full year: peak q_h %.6e C/kg at th %.4f deg (shadow %.4f), q_g %.6e at th %.4f deg "
              "(shadow %.4f); sunlit peaks %.6e, %.6e\n",
              p.q_h.q_C_kg, qbal::units::rad_to_deg(p.q_h.theta_rad), p.q_h.shadow_fraction, p.q_g.q_C_kg,
              qbal::units::rad_to_deg(p.q_g.theta_rad), p.q_g.shadow_fraction, sunlit.q_h, sunlit.q_g);
  const auto at = qbal::shadow_peak_charges(o, env, SunWindow::at(p.q_h.theta_rad), qbal::ShadowModel::cylindrical);
  EXPECT_EQ(at.q_h.q_C_kg, p.q_h.q_C_kg);
  EXPECT_GT(p.q_h.q_C_kg, sunlit.q_h);  // the shadow raises the node's peak
  EXPECT_GT(p.q_h.shadow_fraction, 0.0);
}

}  // namespace

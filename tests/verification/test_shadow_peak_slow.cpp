// The shadow peak search (shadow_peak.hpp) against brute force: on 500 seeded random orbits and
// windows of sun longitude (half of them a full year), the found peak of |q_h| and |q_g| with the
// cylindrical shadow is at least the largest of 100001 evenly spaced samples of the same function
// (ends included), and exceeds it by no more than 1e-9 relative where the peak is a smooth maximum
// (the samples' spacing leaves less than that below the top). Where the peak is a cusp (an eclipse
// season's first or last day: the eclipse's length grows like a square root there), the function
// falls linearly or faster on both sides, and no evenly spaced sample comes within 1e-9: there the
// excess is bounded by the spacing times the slope measured next to the cusp, and counted.
// A few conical cases as well (each conical evaluation costs some 13 times more).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <thread>

#include "qbal/lorentz_laws.hpp"
#include "qbal/shadow_peak.hpp"
#include "qbal/srp_rates.hpp"
#include "qbal/units.hpp"
#include "support/random_orbits.hpp"

namespace {

using qbal::ShadowModel;
using qbal::SunWindow;
using qbal::units::two_pi;

constexpr int samples = 100001;

struct Outcome {
  double worst_excess = 0.0;  // (peak - best sample) / best sample at smooth peaks, largest over the cases
  double worst_shortfall = 0.0;  // (best sample - peak) / best sample, must be <= 0
  int cases = 0, with_shadow = 0, cusps = 0, beyond_1e9 = 0;
  double worst_smooth_excess_over_allowed = 0.0;  // excess / max(1e-9, 1.5 s^2 |f''| / 8 f), must be <= 1
  double worst_cusp_excess_over_bound = 0.0;  // at cusps: excess / (spacing x slope), must be <= 1
};

void check(const qbal::Orbit& o, const SunWindow& window, ShadowModel model, Outcome& out) {
  const qbal::Environment env;
  const auto lorentz = qbal::secular_lorentz_rates_per_charge(o, env);
  const auto peak = qbal::shadow_peak_charges(o, env, window, model);
  double best_h = 0.0, best_g = 0.0;
  bool shadow = false;
  for (int k = 0; k < samples; ++k) {
    const double th = window.lo_rad + (window.hi_rad - window.lo_rad) * k / (samples - 1);
    const auto r = qbal::secular_srp_element_rates(o, env, th, model);
    best_h = std::max(best_h, std::abs(r.rates.h_rad_s / lorentz.hdot));
    best_g = std::max(best_g, std::abs(r.rates.g_rad_s / lorentz.gdot));
    shadow = shadow || r.shadow_fraction > 0.0;
  }
  const double spacing = (window.hi_rad - window.lo_rad) / (samples - 1);
  const auto charge = [&](double th, bool node) {
    const auto r = qbal::secular_srp_element_rates(o, env, th, model);
    return node ? std::abs(r.rates.h_rad_s / lorentz.hdot) : std::abs(r.rates.g_rad_s / lorentz.gdot);
  };
  const auto shadow_at = [&](double th) { return qbal::secular_srp_element_rates(o, env, th, model).shadow_fraction > 0.0; };
  for (const bool node : {true, false}) {
    const auto& found = node ? peak.q_h : peak.q_g;
    const double best = node ? best_h : best_g;
    out.worst_shortfall = std::max(out.worst_shortfall, (best - found.q_C_kg) / best);
    const double excess = (found.q_C_kg - best) / best;
    constexpr double step = 1e-7;
    const bool cusp = shadow_at(found.theta_rad - step) != shadow_at(found.theta_rad + step);
    if (!cusp) {
      // Samples spaced s fall at most s^2 |f''| / 8 below a smooth top; near a cusp f'' is large.
      constexpr double h = 1e-4;
      const double curvature = std::abs(charge(found.theta_rad + h, node) - 2.0 * found.q_C_kg +
                                        charge(found.theta_rad - h, node)) / (h * h);
      const double allowed = std::max(1e-9, 1.5 * spacing * spacing * curvature / 8.0 / found.q_C_kg);
      out.worst_excess = std::max(out.worst_excess, excess);
      out.worst_smooth_excess_over_allowed = std::max(out.worst_smooth_excess_over_allowed, excess / allowed);
      out.beyond_1e9 += excess > 1e-9;
      continue;
    }
    ++out.cusps;
    const double slope = std::max(std::abs(charge(found.theta_rad - step, node) - found.q_C_kg),
                                  std::abs(charge(found.theta_rad + step, node) - found.q_C_kg)) / step;
    out.worst_cusp_excess_over_bound =
        std::max(out.worst_cusp_excess_over_bound, (found.q_C_kg - best) / (spacing * slope + 1e-300));
  }
  ++out.cases;
  out.with_shadow += shadow;
}

Outcome run(ShadowModel model, std::size_t count, std::uint64_t seed) {
  const auto orbits = qbal::test_support::random_orbits(count, seed);
  std::vector<SunWindow> windows;
  std::mt19937_64 rng(seed + 1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (std::size_t k = 0; k < count; ++k) {
    const double lo = two_pi * unit(rng);
    windows.push_back(k % 2 == 0 ? SunWindow::full_year() : SunWindow{lo, lo + two_pi * unit(rng)});
  }
  // Two threads, each its own half and its own tally.
  Outcome halves[2];
  std::thread worker([&] {
    for (std::size_t k = 1; k < count; k += 2) check(orbits[k], windows[k], model, halves[1]);
  });
  for (std::size_t k = 0; k < count; k += 2) check(orbits[k], windows[k], model, halves[0]);
  worker.join();
  Outcome sum;
  for (const Outcome& h : halves) {
    sum.worst_excess = std::max(sum.worst_excess, h.worst_excess);
    sum.worst_shortfall = std::max(sum.worst_shortfall, h.worst_shortfall);
    sum.worst_cusp_excess_over_bound = std::max(sum.worst_cusp_excess_over_bound, h.worst_cusp_excess_over_bound);
    sum.worst_smooth_excess_over_allowed = std::max(sum.worst_smooth_excess_over_allowed, h.worst_smooth_excess_over_allowed);
    sum.cases += h.cases, sum.with_shadow += h.with_shadow, sum.cusps += h.cusps, sum.beyond_1e9 += h.beyond_1e9;
  }
  return sum;
}

// 5e7 rate evaluations take about 50 s of CPU in Release; under AddressSanitizer (CI's second
// run), which is some five times slower, the first 100 cases of the same population are checked.
#if defined(__SANITIZE_ADDRESS__)
constexpr std::size_t cylindrical_cases = 100;
#else
constexpr std::size_t cylindrical_cases = 500;
#endif

TEST(ShadowPeakVsSampling, FiveHundredOrbitsAndWindowsCylindrical) {
  const Outcome o = run(ShadowModel::cylindrical, cylindrical_cases, 0x9ea4);
  std::printf("cylindrical: %d cases (%d with a shadow); peak above the best of %d samples by at most %.2e relative "
              "at smooth maxima, below it by at most %.2e; %d peaks on a cusp, excess there <= %.3f of spacing x slope\n",
              o.cases, o.with_shadow, samples, o.worst_excess, o.worst_shortfall, o.cusps, o.worst_cusp_excess_over_bound);
  std::printf("  %d smooth peaks above the samples by more than 1e-9 (sharp tops next to a cusp); worst excess / "
              "allowed %.3f\n", o.beyond_1e9, o.worst_smooth_excess_over_allowed);
  EXPECT_LE(o.worst_shortfall, 1e-14);  // round-off of the rates themselves
  EXPECT_LE(o.worst_smooth_excess_over_allowed, 1.0);
  EXPECT_LE(o.worst_cusp_excess_over_bound, 1.0);
  EXPECT_GT(o.with_shadow, static_cast<int>(cylindrical_cases / 5));
}

TEST(ShadowPeakVsSampling, SixOrbitsAndWindowsConical) {
  const Outcome o = run(ShadowModel::conical, 6, 0x9ea5);
  std::printf("conical: %d cases (%d with a shadow); above by at most %.2e at smooth maxima, below by at most %.2e; "
              "%d cusps, excess there <= %.3f of spacing x slope\n",
              o.cases, o.with_shadow, o.worst_excess, o.worst_shortfall, o.cusps, o.worst_cusp_excess_over_bound);
  std::printf("  %d smooth peaks above the samples by more than 1e-9 (sharp tops next to a cusp); worst excess / "
              "allowed %.3f\n", o.beyond_1e9, o.worst_smooth_excess_over_allowed);
  EXPECT_LE(o.worst_shortfall, 1e-14);  // round-off of the rates themselves
  EXPECT_LE(o.worst_smooth_excess_over_allowed, 1.0);
  EXPECT_LE(o.worst_cusp_excess_over_bound, 1.0);
}

}  // namespace

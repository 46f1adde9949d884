// The closed-form peak of |c cos th + s sin th| over a window of sun longitude (peak.hpp), against
// a dense sampled maximum, and the window's validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "qbal/balance.hpp"
#include "qbal/errors.hpp"
#include "qbal/peak.hpp"

namespace {

using qbal::SunLinear;
using qbal::SunWindow;
using qbal::units::deg_to_rad;
using qbal::units::pi;
using qbal::units::two_pi;

constexpr int samples = 100000;
// The sampled maximum misses the true one by at most A (1 - cos(d/2)) ~ A d^2 / 8 for a sample
// spacing d <= 2 pi / (samples - 1): 5e-10 A over a full year.
constexpr double sampling_tolerance = 1e-9;
constexpr double rounding = 4.0 * std::numeric_limits<double>::epsilon();

// Sampled max over samples points spread evenly over [lo, hi], both ends included.
double sampled_peak(const SunLinear<double>& x, const SunWindow& w) {
  double best = std::abs(x.at(w.lo_rad));
  for (int k = 1; k < samples; ++k)
    best = std::max(best, std::abs(x.at(w.lo_rad + (w.hi_rad - w.lo_rad) * k / (samples - 1))));
  return best;
}

// Returns |closed - sampled| / sampled, for the tests to print their worst case.
double expect_matches_sampling(const SunLinear<double>& x, const SunWindow& w) {
  const double closed = qbal::peak_magnitude(x, w);
  const double sampled = sampled_peak(x, w);
  const double amplitude = std::hypot(x.cos_coeff, x.sin_coeff);
  SCOPED_TRACE(testing::Message() << "c = " << x.cos_coeff << ", s = " << x.sin_coeff << ", window [" << w.lo_rad
                                  << ", " << w.hi_rad << "] rad");
  EXPECT_GE(closed, sampled - rounding * amplitude);  // never below what is attained
  EXPECT_LE(closed, sampled + sampling_tolerance * sampled);
  EXPECT_LE(closed, amplitude * (1.0 + rounding));  // an end value may round one ulp above hypot
  return sampled > 0.0 ? std::abs(closed - sampled) / sampled : std::abs(closed - sampled);
}

SunLinear<double> random_linear(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> coeff(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-12, 3);
  const double scale = std::pow(10.0, exponent(rng));
  return {scale * coeff(rng), scale * coeff(rng)};
}

TEST(PeakMagnitude, FullYearIsTheAmplitude) {
  std::mt19937_64 rng(7);
  double worst = 0.0;
  for (int k = 0; k < 20; ++k) {
    const auto x = random_linear(rng);
    worst = std::max(worst, expect_matches_sampling(x, SunWindow::full_year()));
    EXPECT_NEAR(qbal::peak_magnitude(x, SunWindow::full_year()), std::hypot(x.cos_coeff, x.sin_coeff),
                rounding * std::hypot(x.cos_coeff, x.sin_coeff));
  }
  std::printf("full year: closed form vs %d-point sampled maximum, worst relative difference %.2e\n", samples, worst);
}

// Windows of every kind: arbitrary, crossing 0/360 (written as [350, 370] deg or [-10, 10] deg),
// shorter than a degree, a microradian, single dates, and just under and over half a year.
std::vector<SunWindow> partial_windows(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<SunWindow> out;
  for (int k = 0; k < 40; ++k) {
    const double lo = two_pi * unit(rng);
    out.push_back({lo, lo + two_pi * unit(rng)});
  }
  for (int k = 0; k < 20; ++k) {
    const double lo = deg_to_rad(300.0 + 60.0 * unit(rng));
    out.push_back({lo, lo + deg_to_rad(10.0 + 110.0 * unit(rng))});
  }
  for (int k = 0; k < 10; ++k) {
    const double lo = -deg_to_rad(60.0 * unit(rng));
    out.push_back({lo, deg_to_rad(60.0 * unit(rng))});
  }
  for (int k = 0; k < 20; ++k) {
    const double lo = two_pi * unit(rng);
    out.push_back({lo, lo + deg_to_rad(1.0) * unit(rng)});
    out.push_back({lo, lo + 1e-6 * unit(rng)});
    out.push_back(SunWindow::at(lo));
  }
  for (int k = 0; k < 10; ++k) {
    const double lo = two_pi * unit(rng);
    out.push_back({lo, lo + pi * (1.0 - 1e-3 * unit(rng))});
    out.push_back({lo, lo + pi});
  }
  return out;
}

TEST(PeakMagnitude, PartialWindowsMatchDenseSampling) {
  std::mt19937_64 rng(11);
  double worst = 0.0;
  for (const SunWindow& w : partial_windows(rng)) worst = std::max(worst, expect_matches_sampling(random_linear(rng), w));
  std::printf("partial windows: closed form vs %d-point sampled maximum, worst relative difference %.2e\n", samples,
              worst);
}

// A peak phi + k pi sitting exactly on or next to an end of the window.
TEST(PeakMagnitude, PeakAtTheWindowEdges) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < 10; ++k) {
    const double phi = two_pi * unit(rng) - pi;
    const SunLinear<double> x{std::cos(phi), std::sin(phi)};
    for (const double offset : {0.0, 1e-12, -1e-12, 1e-4, -1e-4}) {
      expect_matches_sampling(x, {phi + offset, phi + offset + 0.3});
      expect_matches_sampling(x, {phi - 0.3 + offset, phi + offset});
      expect_matches_sampling(x, {phi + pi + offset, phi + pi + offset + 0.3});
    }
  }
}

TEST(PeakMagnitude, SingleDateIsTheValueThere) {
  const SunLinear<double> x{3.0, -4.0};
  for (const double th : {0.0, 1.0, -2.5, 7.0}) EXPECT_EQ(qbal::peak_magnitude(x, SunWindow::at(th)), std::abs(x.at(th)));
}

TEST(PeakMagnitude, DegenerateLinearForms) {
  EXPECT_EQ(qbal::peak_magnitude({0.0, 0.0}, SunWindow::full_year()), 0.0);
  EXPECT_EQ(qbal::peak_magnitude({0.0, 0.0}, {0.1, 0.2}), 0.0);
  expect_matches_sampling({2.0, 0.0}, {0.2, 0.4});
  expect_matches_sampling({0.0, -2.0}, {-0.1, 0.1});
  expect_matches_sampling({0.0, -2.0}, {1.0, 2.0});
}

// The amplitude is sqrt(c^2 + s^2) with the squares taken after a power-of-two scaling where they
// would overflow or underflow; std::hypot is the reference across the whole double range.
TEST(PeakMagnitude, FullYearAmplitudeHoldsAcrossTheDoubleRange) {
  const double denormal = std::numeric_limits<double>::denorm_min();
  const double largest = std::numeric_limits<double>::max();
  const std::vector<SunLinear<double>> forms = {
      {3e-160, 4e-160}, {1e-170, -1e-175}, {denormal, 0.0}, {-5.0 * denormal, 12.0 * denormal},
      {3e160, -4e160},  {1e200, 1e190},    {largest / 4, largest / 4}, {1e-300, 1e300}, {1e-151, 1e-151}};
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  for (const SunLinear<double>& x : {SunLinear<double>{inf, 1.0}, {-2.0, -inf}, {nan, inf}, {-inf, nan}})
    EXPECT_EQ(qbal::peak_magnitude(x, SunWindow::full_year()), inf) << "c = " << x.cos_coeff << ", s = " << x.sin_coeff;
  EXPECT_TRUE(std::isnan(qbal::peak_magnitude({nan, 1.0}, SunWindow::full_year())));
  for (const SunLinear<double>& x : forms) {
    const double expected = std::hypot(x.cos_coeff, x.sin_coeff);
    EXPECT_NEAR(qbal::peak_magnitude(x, SunWindow::full_year()), expected, rounding * expected)
        << "c = " << x.cos_coeff << ", s = " << x.sin_coeff;
    // A window that holds the peak (the amplitude) as much as one that does not (an end value).
    EXPECT_NEAR(qbal::peak_magnitude(x, {0.0, 3.0}), sampled_peak(x, {0.0, 3.0}), sampling_tolerance * expected);
  }
}

// ---------------------------------------------------------------------------------------------
// peak_charges divides by |Lorentz rate|; a vanishing one gives an unbounded raw peak.

TEST(PeakCharges, AreSrpPeaksOverLorentzMagnitudes) {
  const qbal::AveragedRates rates{{3e-10, -4e-10}, {1e-9, 0.0}, -2e-5, 4e-5};
  const auto year = qbal::peak_charges(rates, SunWindow::full_year());
  EXPECT_DOUBLE_EQ(year.q_h, 5e-10 / 2e-5);
  EXPECT_DOUBLE_EQ(year.q_g, 1e-9 / 4e-5);
  const auto date = qbal::peak_charges(rates, SunWindow::at(pi / 2));
  EXPECT_DOUBLE_EQ(date.q_h, 4e-10 / 2e-5);
  EXPECT_NEAR(date.q_g, 0.0, 1e-20);
  const qbal::AveragedRates no_authority{{3e-10, -4e-10}, {1e-9, 0.0}, 0.0, 4e-5};
  EXPECT_TRUE(std::isinf(qbal::peak_charges(no_authority, SunWindow::full_year()).q_h));
}

// ---------------------------------------------------------------------------------------------
// Window validation: the field, the value shown in degrees, and what is allowed.

qbal::InputError window_error(const SunWindow& w) {
  try {
    qbal::validate(w);
  } catch (const qbal::InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for [" << w.lo_rad << ", " << w.hi_rad << "]";
  return {"", "", ""};
}

TEST(SunWindowValidation, AcceptsEveryWellFormedWindow) {
  EXPECT_NO_THROW(qbal::validate(SunWindow::full_year()));
  EXPECT_NO_THROW(qbal::validate(SunWindow{deg_to_rad(0.0), deg_to_rad(360.0)}));
  EXPECT_NO_THROW(qbal::validate(SunWindow{deg_to_rad(-180.0), deg_to_rad(180.0)}));
  EXPECT_NO_THROW(qbal::validate(SunWindow{deg_to_rad(350.0), deg_to_rad(370.0)}));
  EXPECT_NO_THROW(qbal::validate(SunWindow::at(deg_to_rad(123.0))));
}

TEST(SunWindowValidation, RejectsLoAboveHi) {
  const auto e = window_error({deg_to_rad(10.0), deg_to_rad(5.0)});
  EXPECT_EQ(e.field(), "sun_longitude_deg");
  EXPECT_EQ(e.value(), "[10, 5]");
  EXPECT_NE(e.allowed().find("lo <= hi"), std::string::npos) << e.allowed();
}

TEST(SunWindowValidation, RejectsWindowsLongerThanAYear) {
  const auto e = window_error({0.0, deg_to_rad(361.0)});
  EXPECT_EQ(e.field(), "sun_longitude_deg");
  EXPECT_EQ(e.value(), "[0, 361]");
  EXPECT_NE(e.allowed().find("at most 360 deg"), std::string::npos) << e.allowed();
  EXPECT_THROW(qbal::validate(SunWindow{0.0, two_pi * (1.0 + 1e-12)}), qbal::InputError);
}

TEST(SunWindowValidation, RejectsNonFiniteEnds) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const SunWindow& w : {SunWindow{nan, 0.0}, SunWindow{0.0, nan}, SunWindow{-inf, 0.0}, SunWindow{0.0, inf}}) {
    const auto e = window_error(w);
    EXPECT_EQ(e.field(), "sun_longitude_deg");
    EXPECT_NE(e.allowed().find("finite"), std::string::npos) << e.allowed();
    EXPECT_TRUE(e.value().find("nan") != std::string::npos || e.value().find("inf") != std::string::npos) << e.value();
  }
}

}  // namespace

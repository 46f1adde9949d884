// The closed-form secular laws (srp_laws.hpp, lorentz_laws.hpp) against the referee: the
// trapezoidal average over MEAN anomaly of the Gauss equations driven by the actual force vectors
// (quadrature_laws.hpp). The two share no formula: the referee never sees <r cos f> = -3ae/2 or
// the closed forms of the dipole averages.
//
// What "relative" means here. Every rate passes through zero somewhere (at sin g = 0, where S is
// perpendicular to W or P, on the no-authority surface of the Lorentz rates), so an error is
// measured against the size of the terms the law is made of, with every bounded direction cosine
// (sin g, S.W, S.P, cos 2g) replaced by its bound 1:
//   SRP h:     T_h = (3/2) R_c e / (n a eta sin i)
//   SRP g:     T_g = (3/2) R_c eta / (n a e) + |cos i| T_h
//   Lorentz h: L_h = (B0/a^3) [1/eta^3 + w |c|/eta (1 + (1 - eta)/(1 + eta))]
//   Lorentz g: L_g = (B0/a^3) [3|c|/eta^3 + (w/eta) (c^2 + |c^2 (eta^2 - eta - 1) + eta|/(1 + eta)^2)]
// Both coefficients of each SunLinear SRP rate are compared, so the check holds at every sun
// longitude. The charges are compared as plain relative errors where they are well conditioned:
// the SRP rate at the drawn th and the Lorentz rate are both at least 1e-2 of their term sizes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <random>

#include "qbal/balance.hpp"
#include "qbal/law_set.hpp"
#include "qbal/quadrature_laws.hpp"

namespace {

using qbal::AveragedRates;
using qbal::Environment;
using qbal::Orbit;

constexpr std::uint64_t seed = 0x5eed2020;
constexpr int orbit_count = 2000;
constexpr double rate_tolerance = 1e-10;    // relative to the term sizes above
constexpr double charge_tolerance = 1e-9;   // relative, well-conditioned charges only
constexpr double conditioning_floor = 1e-2;

struct TermSizes {
  double srp_h, srp_g, lorentz_h, lorentz_g;
};

TermSizes term_sizes(const Orbit& o, const Environment& env) {
  const double eta = std::sqrt(1.0 - o.e * o.e);
  const double n = qbal::mean_motion(o.a_m, env.mu_m3_s2);
  const double w = env.earth_rotation_rad_s / n;
  const double s = std::abs(std::sin(o.i_rad)), c = std::cos(o.i_rad);
  const double k = env.dipole_T_m3 / (o.a_m * o.a_m * o.a_m);
  const double srp_h = 1.5 * env.srp_accel_m_s2 * o.e / (n * o.a_m * eta * s);
  return {srp_h, 1.5 * env.srp_accel_m_s2 * eta / (n * o.a_m * o.e) + std::abs(c) * srp_h,
          k * (1.0 / (eta * eta * eta) + w * std::abs(c) / eta * (1.0 + (1.0 - eta) / (1.0 + eta))),
          k * (3.0 * std::abs(c) / (eta * eta * eta) +
               (w / eta) * (c * c + std::abs(c * c * (eta * eta - eta - 1.0) + eta) / ((1.0 + eta) * (1.0 + eta))))};
}

// a uniform in [6700, 45000] km; e log-uniform in [1e-3, 0.95] for every other orbit and uniform
// for the rest, so that both the near-circular and the very eccentric ends are dense; i uniform in
// [1, 179] deg; h, g uniform. Orbits whose perigee is under the Earth's surface are redrawn.
Orbit random_orbit(std::mt19937_64& rng, const Environment& env, bool log_uniform_e) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (;;) {
    const double a_km = 6700.0 + (45000.0 - 6700.0) * unit(rng);
    const double e = log_uniform_e ? 1e-3 * std::pow(950.0, unit(rng)) : 1e-3 + (0.95 - 1e-3) * unit(rng);
    const double i_deg = 1.0 + 178.0 * unit(rng);
    const Orbit o = qbal::orbit_from_km_deg(a_km, e, i_deg, 360.0 * unit(rng), 360.0 * unit(rng));
    if (o.a_m * (1.0 - o.e) >= env.earth_radius_m) return o;
  }
}

struct WorstErrors {
  double srp_h = 0, srp_g = 0, lorentz_h = 0, lorentz_g = 0, q_h = 0, q_g = 0, peak_q_h = 0, peak_q_g = 0;
  int q_h_compared = 0, q_g_compared = 0;
};

double relative_to(double a, double b, double scale) { return std::abs(a - b) / scale; }

double coefficient_error(const qbal::SunLinear<double>& a, const qbal::SunLinear<double>& b, double scale) {
  return std::max(relative_to(a.cos_coeff, b.cos_coeff, scale), relative_to(a.sin_coeff, b.sin_coeff, scale));
}

// Compares one orbit at sun longitude th and folds the errors into `worst`.
void compare(const Orbit& o, const Environment& env, double theta_rad, WorstErrors& worst) {
  const AveragedRates secular = qbal::secular_rates(o, env);
  const AveragedRates referee = qbal::quadrature_rates(o, env, {qbal::AnomalyAverage::mean});
  const TermSizes size = term_sizes(o, env);
  worst.srp_h = std::max(worst.srp_h, coefficient_error(secular.srp_hdot, referee.srp_hdot, size.srp_h));
  worst.srp_g = std::max(worst.srp_g, coefficient_error(secular.srp_gdot, referee.srp_gdot, size.srp_g));
  worst.lorentz_h = std::max(
      worst.lorentz_h, relative_to(secular.lorentz_hdot_per_q, referee.lorentz_hdot_per_q, size.lorentz_h));
  worst.lorentz_g = std::max(
      worst.lorentz_g, relative_to(secular.lorentz_gdot_per_q, referee.lorentz_gdot_per_q, size.lorentz_g));

  const auto q_s = qbal::balancing_charges(secular, o, env, theta_rad);
  const auto q_r = qbal::balancing_charges(referee, o, env, theta_rad);
  const auto peak_s = qbal::peak_charges(secular, qbal::SunWindow::full_year());
  const auto peak_r = qbal::peak_charges(referee, qbal::SunWindow::full_year());
  const auto relative = [](double a, double b) { return std::abs(a - b) / std::abs(b); };
  if (std::abs(referee.lorentz_hdot_per_q) >= conditioning_floor * size.lorentz_h) {
    if (std::abs(referee.srp_hdot.at(theta_rad)) >= conditioning_floor * size.srp_h) {
      ASSERT_TRUE(q_s.q_h.q_C_kg && q_r.q_h.q_C_kg);
      worst.q_h = std::max(worst.q_h, relative(*q_s.q_h.q_C_kg, *q_r.q_h.q_C_kg));
      ++worst.q_h_compared;
    }
    if (std::hypot(referee.srp_hdot.cos_coeff, referee.srp_hdot.sin_coeff) >= conditioning_floor * size.srp_h)
      worst.peak_q_h = std::max(worst.peak_q_h, relative(peak_s.q_h, peak_r.q_h));
  }
  if (std::abs(referee.lorentz_gdot_per_q) >= conditioning_floor * size.lorentz_g) {
    if (std::abs(referee.srp_gdot.at(theta_rad)) >= conditioning_floor * size.srp_g) {
      ASSERT_TRUE(q_s.q_g.q_C_kg && q_r.q_g.q_C_kg);
      worst.q_g = std::max(worst.q_g, relative(*q_s.q_g.q_C_kg, *q_r.q_g.q_C_kg));
      ++worst.q_g_compared;
    }
    if (std::hypot(referee.srp_gdot.cos_coeff, referee.srp_gdot.sin_coeff) >= conditioning_floor * size.srp_g)
      worst.peak_q_g = std::max(worst.peak_q_g, relative(peak_s.q_g, peak_r.q_g));
  }
}

void expect_within_tolerance(const WorstErrors& worst, int orbits) {
  EXPECT_LT(worst.srp_h, rate_tolerance);
  EXPECT_LT(worst.srp_g, rate_tolerance);
  EXPECT_LT(worst.lorentz_h, rate_tolerance);
  EXPECT_LT(worst.lorentz_g, rate_tolerance);
  EXPECT_LT(worst.q_h, charge_tolerance);
  EXPECT_LT(worst.q_g, charge_tolerance);
  EXPECT_LT(worst.peak_q_h, charge_tolerance);
  EXPECT_LT(worst.peak_q_g, charge_tolerance);
  // The conditioning filter must leave most orbits in the charge comparison, or it proves nothing.
  EXPECT_GT(worst.q_h_compared, orbits / 2);
  EXPECT_GT(worst.q_g_compared, orbits / 2);
  std::printf(
      "worst errors: SRP h %.2e, SRP g %.2e, Lorentz h %.2e, Lorentz g %.2e (of term sizes); "
      "q_h %.2e (%d orbits), q_g %.2e (%d orbits), peak q_h %.2e, peak q_g %.2e (relative)\n",
      worst.srp_h, worst.srp_g, worst.lorentz_h, worst.lorentz_g, worst.q_h, worst.q_h_compared, worst.q_g,
      worst.q_g_compared, worst.peak_q_h, worst.peak_q_g);
}

TEST(SecularVsQuadrature, AgreeOnRandomOrbitsOfBothPolarities) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> theta(0.0, qbal::units::two_pi);
  for (const auto polarity : {qbal::DipolePolarity::earth, qbal::DipolePolarity::paper}) {
    Environment env;
    env.dipole = polarity;
    WorstErrors worst;
    double max_e = 0.0;
    for (int k = 0; k < orbit_count; ++k) {
      const Orbit o = random_orbit(rng, env, k % 2 == 0);
      max_e = std::max(max_e, o.e);
      compare(o, env, theta(rng), worst);
      if (HasFatalFailure()) return;
    }
    SCOPED_TRACE(qbal::to_string(polarity));
    expect_within_tolerance(worst, orbit_count);
    // a <= 45000 km with the perigee above ground allows e up to 1 - R_E / a = 0.858.
    EXPECT_GT(max_e, 0.84);
  }
}

// e = 0.9 .. 0.95 needs a > R_E / 0.05 = 127563 km: the far end of the eccentricity range, where
// the referee uses its largest node count.
TEST(SecularVsQuadrature, AgreeAtTheHighestEccentricities) {
  std::mt19937_64 rng(seed + 1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Environment env;
  WorstErrors worst;
  constexpr int orbits = 200;
  for (int k = 0; k < orbits; ++k) {
    const Orbit o = qbal::orbit_from_km_deg(130000.0 + 70000.0 * unit(rng), 0.9 + 0.05 * unit(rng),
                                            1.0 + 178.0 * unit(rng), 360.0 * unit(rng), 360.0 * unit(rng));
    EXPECT_EQ(qbal::default_quadrature_nodes(o.e), 256);
    compare(o, env, qbal::units::two_pi * unit(rng), worst);
    if (HasFatalFailure()) return;
  }
  expect_within_tolerance(worst, orbits);
}

// The referee itself has converged: doubling its nodes moves no rate by more than rounding
// (amplified by 1/e at e = 1e-3, where the g integrand is 1/e times its average).
TEST(SecularVsQuadrature, RefereeHasConvergedAtItsDefaultNodeCount) {
  const Environment env;
  for (const double e : {1e-3, 0.3, 0.7, 0.95}) {
    const Orbit o = qbal::orbit_from_km_deg(150000.0, e, 63.0, 20.0, 250.0);
    const int nodes = qbal::default_quadrature_nodes(e);
    const AveragedRates base = qbal::quadrature_rates(o, env, {qbal::AnomalyAverage::mean, nodes});
    const AveragedRates doubled = qbal::quadrature_rates(o, env, {qbal::AnomalyAverage::mean, 2 * nodes});
    const TermSizes size = term_sizes(o, env);
    SCOPED_TRACE(e);
    EXPECT_LT(coefficient_error(base.srp_hdot, doubled.srp_hdot, size.srp_h), 1e-12);
    EXPECT_LT(coefficient_error(base.srp_gdot, doubled.srp_gdot, size.srp_g), 1e-12);
    EXPECT_LT(relative_to(base.lorentz_hdot_per_q, doubled.lorentz_hdot_per_q, size.lorentz_h), 1e-12);
    EXPECT_LT(relative_to(base.lorentz_gdot_per_q, doubled.lorentz_gdot_per_q, size.lorentz_g), 1e-12);
  }
}

}  // namespace

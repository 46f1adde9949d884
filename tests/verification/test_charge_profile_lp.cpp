// The least-peak charge history (charge_profile.hpp) against the linear program it is the dual
// of, discretized on 4096 samples in mean anomaly and solved by COIN-OR Clp:
//     minimize t  s.t.  -t <= q_k <= t,  (1/N) sum_k q_k Gamma_x(M(E_k)) (1 - e cos E_k) = b_x
// for held x, with E_k uniform (the time average as a sum).
// The LP shares nothing with the solver but Gamma_x (lorentz_gauss_rates.hpp) and b (srp_rates.hpp).
// Also: the certificate of every solve on 2000 seeded random orbits and held sets.
#include <ClpSimplex.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>
#include <vector>

#include "qbal/charge_profile.hpp"
#include "qbal/lorentz_gauss_rates.hpp"
#include "qbal/srp_rates.hpp"
#include "support/random_orbits.hpp"

namespace {

using qbal::Element;
using qbal::HeldSet;

constexpr int lp_samples = 4096;

// The LP's least peak, C/kg.
double lp_least_peak(const qbal::Orbit& o, const qbal::Environment& env, const HeldSet& held, double theta) {
  const auto srp = qbal::secular_srp_element_rates(o, env, theta, qbal::ShadowModel::none).rates;
  const std::vector<Element> xs = held.elements();
  const int n = lp_samples;
  const int rows = 2 * n + static_cast<int>(xs.size());
  // Each held row is scaled to unit rms and q to the size of the answer, so that Clp's
  // tolerances mean the same for every orbit.
  std::vector<std::vector<double>> gamma(xs.size(), std::vector<double>(static_cast<std::size_t>(n)));
  // Samples uniform in the eccentric anomaly E_k, weighted by dM/dE = 1 - e cos E_k: the time
  // average with the samples dense near perigee, where the rates of an eccentric orbit peak.
  for (int k = 0; k < n; ++k) {
    const double ecc_anomaly = qbal::units::two_pi * (k + 0.5) / n;
    const auto rates = qbal::lorentz_gauss_rates(o, env, ecc_anomaly - o.e * std::sin(ecc_anomaly));
    for (std::size_t r = 0; r < xs.size(); ++r)
      gamma[r][static_cast<std::size_t>(k)] = rates[xs[r]] * (1.0 - o.e * std::cos(ecc_anomaly));
  }
  std::vector<double> row_scale(xs.size());
  double q_scale = 0.0;
  for (std::size_t r = 0; r < xs.size(); ++r) {
    double sum2 = 0.0, sum_abs = 0.0;
    for (const double g : gamma[r]) sum2 += g * g, sum_abs += std::abs(g);
    row_scale[r] = 1.0 / std::sqrt(sum2 / n);
    q_scale = std::max(q_scale, std::abs(srp[xs[r]]) / (sum_abs / n));
  }
  // Column-major: columns q_0..q_{n-1}, then t.
  std::vector<CoinBigIndex> start;
  std::vector<int> index;
  std::vector<double> value;
  for (int k = 0; k < n; ++k) {
    start.push_back(static_cast<CoinBigIndex>(index.size()));
    index.push_back(2 * k), value.push_back(1.0);       // q_k - t <= 0
    index.push_back(2 * k + 1), value.push_back(-1.0);  // -q_k - t <= 0
    for (std::size_t r = 0; r < xs.size(); ++r) {
      index.push_back(2 * n + static_cast<int>(r));
      value.push_back(q_scale * gamma[r][static_cast<std::size_t>(k)] * row_scale[r] / n);
    }
  }
  start.push_back(static_cast<CoinBigIndex>(index.size()));
  for (int k = 0; k < 2 * n; ++k) index.push_back(k), value.push_back(-1.0);
  start.push_back(static_cast<CoinBigIndex>(index.size()));
  std::vector<double> col_lo(static_cast<std::size_t>(n) + 1, -COIN_DBL_MAX), col_hi(col_lo.size(), COIN_DBL_MAX);
  col_lo.back() = 0.0;
  std::vector<double> objective(col_lo.size(), 0.0);
  objective.back() = 1.0;
  std::vector<double> row_lo(static_cast<std::size_t>(rows), -COIN_DBL_MAX), row_hi(row_lo.size(), 0.0);
  for (std::size_t r = 0; r < xs.size(); ++r) {
    const double b = -srp[xs[r]] * row_scale[r];
    row_lo[2 * static_cast<std::size_t>(n) + r] = b;
    row_hi[2 * static_cast<std::size_t>(n) + r] = b;
  }
  ClpSimplex model;
  model.setLogLevel(0);
  model.loadProblem(n + 1, rows, start.data(), index.data(), value.data(), col_lo.data(), col_hi.data(),
                    objective.data(), row_lo.data(), row_hi.data());
  model.setPrimalTolerance(1e-12);
  model.setDualTolerance(1e-12);
  model.dual();
  EXPECT_TRUE(model.isProvenOptimal()) << "Clp status " << model.status();
  return model.objectiveValue() * q_scale;
}

TEST(ChargeProfileLp, AgreesWithClp) {
  qbal::Environment paper;
  paper.dipole = qbal::DipolePolarity::paper;
  const qbal::Orbit worked{7100e3, 0.05, qbal::units::deg_to_rad(45.0), 0.7, 1.1};
  struct Case {
    qbal::Orbit orbit;
    qbal::Environment env;
    HeldSet held;
    double theta;
  };
  std::vector<Case> cases = {{worked, paper, {Element::h}, 0.0},
                             {worked, paper, {Element::g}, 0.0},
                             {worked, paper, {Element::h, Element::g}, 0.0},
                             {worked, paper, {Element::a, Element::h, Element::g}, 0.0},
                             {worked, paper, {Element::a, Element::e, Element::h, Element::g}, 0.0}};
  const HeldSet sets[] = {{Element::h, Element::g}, {Element::a, Element::h, Element::g}, {Element::e, Element::g},
                          {Element::i, Element::h, Element::g}, {Element::e, Element::i, Element::h, Element::g}};
  // Random orbits up to e = 0.7: beyond, the 4096-sample LP itself is off by about 1e-6 (its
  // samples cannot place the switches more finely), so it no longer referees to 1e-6.
  std::size_t added = 0;
  for (const auto& o : qbal::test_support::random_orbits(12, 21)) {
    if (o.e > 0.7 || added == 6) continue;
    cases.push_back({o, qbal::Environment{}, sets[added % std::size(sets)], 0.37 * static_cast<double>(added)});
    ++added;
  }
  double worst = 0.0;
  for (const auto& c : cases) {
    const auto p = qbal::solve_charge_profile(c.orbit, c.env, c.held, qbal::ChargeFamily::switched, c.theta);
    ASSERT_EQ(p.status, qbal::ProfileStatus::ok) << p.reason;
    const double lp = lp_least_peak(c.orbit, c.env, c.held, c.theta);
    const double difference = std::abs(lp - p.peak_C_kg) / p.peak_C_kg;
    worst = std::max(worst, difference);
    std::cout << "hold " << c.held.to_string() << " e = " << c.orbit.e << ": dual " << p.peak_C_kg << ", Clp "
              << lp << " (relative " << difference << ")\n";
    EXPECT_LE(difference, 1e-6) << c.held.to_string();
  }
  std::cout << "largest relative difference from the LP: " << worst << "\n";
}

TEST(ChargeProfileLp, CertificateOnRandomOrbitsAndSets) {
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto orbits = qbal::test_support::random_orbits(2000, 7);
  double worst_residual = 0.0, worst_gap = 0.0;
  int solved = 0, unholdable = 0, above_target = 0;
  for (const auto& o : orbits) {
    HeldSet held;
    while (held.empty())
      for (const Element x : qbal::all_elements)
        if (unit(rng) < 0.4) held = held.with(x);
    qbal::Environment env;
    if (unit(rng) < 0.5) env.dipole = qbal::DipolePolarity::paper;
    const auto p = qbal::solve_charge_profile(o, env, held, qbal::ChargeFamily::switched, qbal::units::two_pi * unit(rng));
    if (p.status != qbal::ProfileStatus::ok) {
      EXPECT_EQ(p.status, qbal::ProfileStatus::energy_momentum) << p.reason;
      EXPECT_TRUE(held.contains(Element::a) && held.contains(Element::e) && held.contains(Element::i));
      ++unholdable;
      continue;
    }
    ++solved;
    EXPECT_TRUE(std::isfinite(p.peak_C_kg));
    EXPECT_LE(p.certificate.equation_residual, 1e-10);
    // The target gap is 1e-9; where the held equations nearly cancel it is measured only to a
    // few 1e-9 (charge_profile.cpp), so those are counted and printed.
    EXPECT_LE(p.certificate.duality_gap, 1e-8);
    if (p.certificate.duality_gap > 1e-9) ++above_target;
    worst_residual = std::max(worst_residual, p.certificate.equation_residual);
    worst_gap = std::max(worst_gap, p.certificate.duality_gap);
  }
  std::cout << solved << " solved, " << unholdable << " unholdable (a, e, i held); worst equation residual "
            << worst_residual << ", worst duality gap " << worst_gap << " (" << above_target << " above 1e-9)\n";
}

}  // namespace

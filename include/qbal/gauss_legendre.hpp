#pragma once
// Gauss-Legendre rules on an interval: the arc-by-arc quadrature of the shadow-aware SRP rates
// (srp_rates.cpp on penumbra arcs, quadrature_laws.cpp on every arc) integrates with these.
#include <array>
#include <cmath>
#include <numbers>

namespace qbal {

// Nodes x_k and weights w_k of the N-point rule on [-1, 1], from Newton's iteration on the
// Legendre polynomial P_N (to round-off), computed once per N.
template <int N>
struct GaussLegendre {
  std::array<double, N> nodes{};
  std::array<double, N> weights{};
};

template <int N>
const GaussLegendre<N>& gauss_legendre() {
  static const GaussLegendre<N> rule = [] {
    GaussLegendre<N> r;
    for (int k = 0; k < N; ++k) {
      double x = std::cos(std::numbers::pi * (k + 0.75) / (N + 0.5));
      double dp = 1.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = x;  // P_0, P_1, then the three-term recurrence up to P_N
        for (int j = 2; j <= N; ++j) {
          const double p2 = ((2.0 * j - 1.0) * x * p1 - (j - 1.0) * p0) / j;
          p0 = p1;
          p1 = p2;
        }
        dp = N * (x * p1 - p0) / (x * x - 1.0);
        const double step = p1 / dp;
        x -= step;
        if (std::abs(step) < 1e-16) break;
      }
      r.nodes[static_cast<std::size_t>(k)] = x;
      r.weights[static_cast<std::size_t>(k)] = 2.0 / ((1.0 - x * x) * dp * dp);
    }
    return r;
  }();
  return rule;
}

// Calls f(x, weight) at the nodes of the N-point rule mapped onto [lo, hi], split into `panels`
// equal panels: the sum of weight * g(x) over the calls is the integral of g over [lo, hi].
template <int N, class F>
void for_each_gauss_node(double lo, double hi, int panels, F&& f) {
  const auto& rule = gauss_legendre<N>();
  const double width = (hi - lo) / panels;
  for (int p = 0; p < panels; ++p) {
    const double mid = lo + (p + 0.5) * width, half = 0.5 * width;
    for (std::size_t k = 0; k < static_cast<std::size_t>(N); ++k) f(mid + half * rule.nodes[k], half * rule.weights[k]);
  }
}

}  // namespace qbal

#pragma once
// Small SmoothProblems with optima known in closed form, shared by the NLopt and Ipopt driver
// tests, plus wrappers that count or sabotage the calls a solver makes.
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "qbal/smooth_problem.hpp"

namespace qbal::test {

// minimize x0 + x1 subject to x0^2 + x1^2 <= 1 in a box around the unit disk (asymmetric, so that
// no grid-based search lands on the optimum by symmetry). Optimum -sqrt(2) at -(1, 1)/sqrt(2).
class DiskProblem : public SmoothProblem {
 public:
  static constexpr double optimum = -1.4142135623730951;
  static std::vector<double> minimizer() { return {-0.7071067811865476, -0.7071067811865476}; }

  explicit DiskProblem(std::vector<double> lower = {-1.6, -1.3}, std::vector<double> upper = {1.2, 1.7})
      : lower_(std::move(lower)), upper_(std::move(upper)) {}

  std::size_t dimension() const override { return 2; }
  std::vector<double> lower_bounds() const override { return lower_; }
  std::vector<double> upper_bounds() const override { return upper_; }
  std::size_t inequality_count() const override { return 1; }
  std::string inequality_name(std::size_t) const override { return "unit disk"; }
  double objective(std::span<const double> x, std::span<double> grad) const override {
    if (!grad.empty()) grad[0] = grad[1] = 1.0;
    return x[0] + x[1];
  }
  double inequality(std::size_t, std::span<const double> x, std::span<double> grad) const override {
    if (!grad.empty()) {
      grad[0] = 2.0 * x[0];
      grad[1] = 2.0 * x[1];
    }
    return x[0] * x[0] + x[1] * x[1] - 1.0;
  }

 private:
  std::vector<double> lower_;
  std::vector<double> upper_;
};

// The epigraph form of a minimax: minimize t over (x0, x1, t) subject to |x - p_k|^2 - t <= 0 for
// the corners p_k of the acute triangle (1, 0), (-1, 0), (0, 2). The minimax point is the
// circumcentre (0, 3/4), where all three squared distances equal t = 1 + 9/16 = 25/16.
class EpigraphProblem : public SmoothProblem {
 public:
  static constexpr double optimum = 25.0 / 16.0;
  static std::vector<double> minimizer() { return {0.0, 0.75, 25.0 / 16.0}; }

  std::size_t dimension() const override { return 3; }
  std::vector<double> lower_bounds() const override { return {-2.0, -1.5, 0.0}; }
  std::vector<double> upper_bounds() const override { return {1.7, 2.5, 9.0}; }
  std::size_t inequality_count() const override { return 3; }
  std::string inequality_name(std::size_t k) const override { return "distance to corner " + std::to_string(k); }
  double objective(std::span<const double> x, std::span<double> grad) const override {
    if (!grad.empty()) {
      grad[0] = grad[1] = 0.0;
      grad[2] = 1.0;
    }
    return x[2];
  }
  double inequality(std::size_t k, std::span<const double> x, std::span<double> grad) const override {
    static constexpr double corners[3][2] = {{1.0, 0.0}, {-1.0, 0.0}, {0.0, 2.0}};
    const double dx = x[0] - corners[k][0];
    const double dy = x[1] - corners[k][1];
    if (!grad.empty()) {
      grad[0] = 2.0 * dx;
      grad[1] = 2.0 * dy;
      grad[2] = -1.0;
    }
    return dx * dx + dy * dy - x[2];
  }
};

// Rosenbrock's valley in a box, unconstrained: optimum 0 at (1, 1).
class RosenbrockProblem : public SmoothProblem {
 public:
  static constexpr double optimum = 0.0;
  static std::vector<double> minimizer() { return {1.0, 1.0}; }

  std::size_t dimension() const override { return 2; }
  std::vector<double> lower_bounds() const override { return {-1.8, -1.2}; }
  std::vector<double> upper_bounds() const override { return {2.1, 2.9}; }
  std::size_t inequality_count() const override { return 0; }
  std::string inequality_name(std::size_t) const override { return {}; }
  double objective(std::span<const double> x, std::span<double> grad) const override {
    const double a = 1.0 - x[0];
    const double b = x[1] - x[0] * x[0];
    if (!grad.empty()) {
      grad[0] = -2.0 * a - 400.0 * x[0] * b;
      grad[1] = 200.0 * b;
    }
    return a * a + 100.0 * b * b;
  }
  double inequality(std::size_t, std::span<const double>, std::span<double>) const override { return 0.0; }
};

// Three Gaussian wells, -sum_k depth_k exp(-|x - centre_k|^2 / 0.1), inside the disk |x| <= 3/2.
// The deepest well (depth 2 at (2.2, -1.2), 2.5 from the origin) lies outside the disk, a shallow
// one (depth 0.7 at (0.8, 0.9)) traps local searches started near it, and the constrained optimum
// is the bottom of the well of depth 1 at (-1, 0): the others add less than 1e-17 there.
class WellsProblem : public SmoothProblem {
 public:
  static constexpr double optimum = -1.0;
  static std::vector<double> minimizer() { return {-1.0, 0.0}; }
  static constexpr double trap_depth = 0.7;

  std::size_t dimension() const override { return 2; }
  std::vector<double> lower_bounds() const override { return {-2.5, -2.4}; }
  std::vector<double> upper_bounds() const override { return {2.6, 2.5}; }
  std::size_t inequality_count() const override { return 1; }
  std::string inequality_name(std::size_t) const override { return "disk of radius 3/2"; }
  double objective(std::span<const double> x, std::span<double> grad) const override {
    struct Well {
      double x0, x1, depth;
    };
    static constexpr Well wells[3] = {{-1.0, 0.0, 1.0}, {0.8, 0.9, trap_depth}, {2.2, -1.2, 2.0}};
    static constexpr double width = 0.1;
    double value = 0.0;
    if (!grad.empty()) grad[0] = grad[1] = 0.0;
    for (const Well& w : wells) {
      const double d0 = x[0] - w.x0;
      const double d1 = x[1] - w.x1;
      const double term = -w.depth * std::exp(-(d0 * d0 + d1 * d1) / width);
      value += term;
      if (!grad.empty()) {
        grad[0] += -2.0 * d0 / width * term;
        grad[1] += -2.0 * d1 / width * term;
      }
    }
    return value;
  }
  double inequality(std::size_t, std::span<const double> x, std::span<double> grad) const override {
    if (!grad.empty()) {
      grad[0] = 2.0 * x[0];
      grad[1] = 2.0 * x[1];
    }
    return x[0] * x[0] + x[1] * x[1] - 2.25;
  }
};

// The unit disk together with x0 >= 3/2: no point satisfies both. The smallest achievable worst
// violation is at x1 = 0 where x0^2 - 1 = 3/2 - x0, i.e. x0 = (sqrt(11) - 1) / 2, so every point
// violates some constraint by at least 3/2 - x0 = (4 - sqrt(11)) / 2 = 0.3416...
class ContradictoryProblem : public SmoothProblem {
 public:
  static double least_violation() { return (4.0 - std::sqrt(11.0)) / 2.0; }

  std::size_t dimension() const override { return 2; }
  std::vector<double> lower_bounds() const override { return {-1.6, -1.3}; }
  std::vector<double> upper_bounds() const override { return {1.9, 1.7}; }
  std::size_t inequality_count() const override { return 2; }
  std::string inequality_name(std::size_t j) const override { return j == 0 ? "unit disk" : "x0 >= 3/2"; }
  double objective(std::span<const double> x, std::span<double> grad) const override {
    return disk_.objective(x, grad);
  }
  double inequality(std::size_t j, std::span<const double> x, std::span<double> grad) const override {
    if (j == 0) return disk_.inequality(0, x, grad);
    if (!grad.empty()) {
      grad[0] = -1.0;
      grad[1] = 0.0;
    }
    return 1.5 - x[0];
  }

 private:
  DiskProblem disk_;
};

// sum_i x_i^2 in [lower, upper]^n, unconstrained: for dimension limits and unbounded boxes.
class SphereProblem : public SmoothProblem {
 public:
  SphereProblem(std::size_t n, double lower, double upper) : n_(n), lower_(lower), upper_(upper) {}

  std::size_t dimension() const override { return n_; }
  std::vector<double> lower_bounds() const override { return std::vector<double>(n_, lower_); }
  std::vector<double> upper_bounds() const override { return std::vector<double>(n_, upper_); }
  std::size_t inequality_count() const override { return 0; }
  std::string inequality_name(std::size_t) const override { return {}; }
  double objective(std::span<const double> x, std::span<double> grad) const override {
    double sum = 0.0;
    for (std::size_t i = 0; i < n_; ++i) {
      sum += x[i] * x[i];
      if (!grad.empty()) grad[i] = 2.0 * x[i];
    }
    return sum;
  }
  double inequality(std::size_t, std::span<const double>, std::span<double>) const override { return 0.0; }

 private:
  std::size_t n_;
  double lower_;
  double upper_;
};

// Another problem's box and constraints, for wrappers that watch or sabotage its evaluations.
class ForwardingProblem : public SmoothProblem {
 public:
  explicit ForwardingProblem(const SmoothProblem& inner) : inner_(inner) {}
  std::size_t dimension() const override { return inner_.dimension(); }
  std::vector<double> lower_bounds() const override { return inner_.lower_bounds(); }
  std::vector<double> upper_bounds() const override { return inner_.upper_bounds(); }
  std::size_t inequality_count() const override { return inner_.inequality_count(); }
  std::string inequality_name(std::size_t j) const override { return inner_.inequality_name(j); }

 protected:
  const SmoothProblem& inner_;
};

// Forwards to another problem and counts the calls.
class CountingProblem : public ForwardingProblem {
 public:
  explicit CountingProblem(const SmoothProblem& inner) : ForwardingProblem(inner) {}

  mutable std::size_t objective_calls = 0;
  mutable std::size_t inequality_calls = 0;

  double objective(std::span<const double> x, std::span<double> grad) const override {
    ++objective_calls;
    return inner_.objective(x, grad);
  }
  double inequality(std::size_t j, std::span<const double> x, std::span<double> grad) const override {
    ++inequality_calls;
    return inner_.inequality(j, x, grad);
  }
};

// Deliberately not a std::exception: a driver that translated or sliced it would be caught out.
struct SabotageError {
  int tag;
};

// Forwards to another problem until the targeted kind of call has been made `calls_before_throw`
// times, then throws SabotageError{tag} from the next one; counts any call made after the throw.
class SabotagedProblem : public ForwardingProblem {
 public:
  enum class Target {
    objective,            // any objective call
    objective_gradient,   // an objective call that asks for the gradient
    inequality,           // any inequality call
    inequality_gradient,  // an inequality call that asks for the gradient
  };

  SabotagedProblem(const SmoothProblem& inner, Target target, std::size_t calls_before_throw, int tag)
      : ForwardingProblem(inner), target_(target), remaining_(calls_before_throw), tag_(tag) {}

  mutable bool thrown = false;
  mutable std::size_t calls_after_throw = 0;

  double objective(std::span<const double> x, std::span<double> grad) const override {
    check(target_ == Target::objective || (target_ == Target::objective_gradient && !grad.empty()));
    return inner_.objective(x, grad);
  }
  double inequality(std::size_t j, std::span<const double> x, std::span<double> grad) const override {
    check(target_ == Target::inequality || (target_ == Target::inequality_gradient && !grad.empty()));
    return inner_.inequality(j, x, grad);
  }

 private:
  void check(bool targeted) const {
    if (thrown) {
      ++calls_after_throw;
      return;
    }
    if (!targeted) return;
    if (remaining_ == 0) {
      thrown = true;
      throw SabotageError{tag_};
    }
    --remaining_;
  }

  Target target_;
  mutable std::size_t remaining_;
  int tag_;
};

}  // namespace qbal::test

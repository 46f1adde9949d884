// The `auto` pipeline on a charge profile's objective (the switched history holding h and g)
// against a brute force that shares none of the optimizer's path (no Formulation, no candidates
// over the optimizer's window parts, no envelope gradients, no SLSQP): a grid over the free
// elements of the exact window peak (qbal::objective_peak), its best points refined by NLopt's
// COBYLA on an epigraph over eight parts of the window, with the perigee as a constraint, and
// judged on the exact peak again. The two must agree to 1e-6 relative,
// either way: a brute force that beats auto is a miss of auto's, one that loses is a miss of its
// own, and the test cannot tell which without failing.
#include <gtest/gtest.h>

#include <algorithm>
#include <boost/math/tools/minima.hpp>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <limits>
#include <numbers>
#include <nlopt.hpp>
#include <random>
#include <vector>

#include "qbal/charge_profile.hpp"
#include "qbal/objective.hpp"
#include "qbal/optimizer.hpp"
#include "qbal/problem.hpp"

namespace {

constexpr double agreement = 1e-6;
constexpr std::size_t grid_points_total = 3000;
constexpr std::size_t refined_points = 2;
// Not the optimizer's four: the brute force shares no split of the window with it.
constexpr std::size_t brute_force_parts = 8;

struct ProfileBruteForce {
  const qbal::Problem& problem;
  std::vector<qbal::Element> free;
  double radius_min_m;

  explicit ProfileBruteForce(const qbal::Problem& p) : problem(p), radius_min_m(qbal::perigee_radius_min_m(p)) {
    for (std::size_t k = 0; k < qbal::element_count; ++k)
      if (!p.orbit[k].fixed()) free.push_back(static_cast<qbal::Element>(k));
  }

  qbal::Orbit orbit(const std::vector<double>& u) const {
    std::array<double, qbal::element_count> x{};
    for (std::size_t k = 0; k < qbal::element_count; ++k) x[k] = problem.orbit[k].lo;
    for (std::size_t k = 0; k < free.size(); ++k) {
      const qbal::ElementRange& r = problem.range(free[k]);
      x[static_cast<std::size_t>(free[k])] = r.lo + std::clamp(u[k], 0.0, 1.0) * (r.hi - r.lo);
    }
    return qbal::orbit_at(x);
  }

  double perigee_violation(const std::vector<double>& u) const {
    const qbal::Orbit o = orbit(u);
    return 1.0 - o.a_m * (1.0 - o.e) / radius_min_m;
  }

  // +inf below the perigee limit and where the peak is undefined.
  double peak(const std::vector<double>& u) const {
    if (perigee_violation(u) > 0.0) return std::numeric_limits<double>::infinity();
    const qbal::ObjectivePeak p = qbal::objective_peak(problem.objective, problem.law_set, problem.shadow, orbit(u),
                                                       problem.env, problem.window);
    return p.charge.q_C_kg.value_or(std::numeric_limits<double>::infinity());
  }

  // The peak over each of brute_force_parts equal parts of the window (of one period of t*: pi
  // without a shadow, 2 pi with one), in C/kg, at the orbit of u, its e cut back to the perigee
  // limit. A window of a whole period starts its parts 1/sqrt(2) of a part late, so that no part
  // ends where a symmetric orbit peaks (the bundled problem's optimum peaks at 90 deg).
  std::vector<double> part_peaks(const std::vector<double>& u) const {
    qbal::Orbit o = orbit(u);
    // COBYLA may try points below the perigee limit, where the peak may be undefined (under the
    // surface); the constraint brings it back, so the peak at the limit serves there.
    if (o.a_m * (1.0 - o.e) < radius_min_m) {
      o.e = 1.0 - radius_min_m / o.a_m;
      while (o.a_m * (1.0 - o.e) < radius_min_m) o.e = std::nextafter(o.e, 0.0);
    }
    const qbal::SunWindow& w = problem.window;
    const double period = problem.shadow == qbal::ShadowModel::none ? qbal::units::pi : qbal::units::two_pi;
    const double span = std::min(w.hi_rad - w.lo_rad, period);
    const double part = span / static_cast<double>(brute_force_parts);
    const double start = w.lo_rad + (span >= period * (1.0 - 1e-12) ? std::numbers::sqrt2 / 2.0 * part : 0.0);
    std::vector<qbal::SunWindow> parts;
    for (std::size_t k = 0; k < brute_force_parts; ++k)
      parts.push_back({start + part * static_cast<double>(k),
                       k + 1 == brute_force_parts ? start + span : start + part * static_cast<double>(k + 1)});
    std::vector<double> out;
    for (const qbal::ChargeProfile& p : qbal::peak_charge_profiles(o, problem.env, problem.objective.hold,
                                                                   problem.objective.charge, parts, problem.shadow))
      out.push_back(p.status == qbal::ProfileStatus::ok ? p.peak_C_kg : 1e6);
    return out;
  }

  // The minimum of a max is the minimum of s over points where every part's peak is at most s:
  // each part's peak is smooth where the window's is kinked by two parts' peaks tying, so that
  // COBYLA, which stalls on a kink, meets only smooth constraints. From u, scaled so that s
  // starts at 1; u moves to the end if that is lower than best.
  double epigraph_cobyla(std::vector<double>& u, double best) const {
    const std::size_t n = free.size();
    struct Context {
      const ProfileBruteForce* self;
      double scale_C_kg;
    } context{this, best};
    nlopt::opt opt(nlopt::LN_COBYLA, static_cast<unsigned>(n + 1));
    std::vector<double> lower(n + 1, 0.0), upper(n + 1, 1.0);
    lower[n] = 0.0;
    upper[n] = 10.0;
    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    opt.set_min_objective([](unsigned, const double* x, double*, void* data) {
      return x[static_cast<const Context*>(data)->self->free.size()];
    }, &context);
    opt.add_inequality_mconstraint(
        [](unsigned m, double* result, unsigned, const double* x, double*, void* data) {
          const auto* c = static_cast<const Context*>(data);
          const std::size_t dims = c->self->free.size();
          const std::vector<double> v(x, x + dims);
          const std::vector<double> peaks = c->self->part_peaks(v);
          for (std::size_t k = 0; k < peaks.size(); ++k) result[k] = peaks[k] / c->scale_C_kg - x[dims];
          result[m - 1] = c->self->perigee_violation(v);
        },
        &context, std::vector<double>(brute_force_parts + 1, 1e-12));
    opt.set_xtol_rel(1e-12);
    opt.set_maxeval(600);
    std::vector<double> step(n + 1, 0.05);
    step[n] = 0.05;
    opt.set_initial_step(step);
    std::vector<double> x = u;
    x.push_back(1.0);
    double value = 0.0;
    try {
      opt.optimize(x, value);
    } catch (const std::exception&) {
      // a roundoff-limited stop keeps the best point so far in x
    }
    x.resize(n);
    const double reached = peak(x);
    if (!(reached < best)) return best;
    u = x;
    return reached;
  }

  // Brent along each free element in turn over its whole range; u moves wherever that is lower.
  // It gets past what stalls the epigraph's COBYLA at a box face (seen: 3e-3 above the minimum).
  double coordinate_sweep(std::vector<double>& u, double best) const {
    for (std::size_t k = 0; k < free.size(); ++k) {
      std::vector<double> v = u;
      const auto along = [&](double t) {
        v[k] = t;
        return peak(v);
      };
      std::uintmax_t iterations = 200;
      const auto found = boost::math::tools::brent_find_minima(along, 0.0, 1.0, 40, iterations);
      for (const double t : {found.first, 0.0, 1.0}) {
        const double reached = along(t);
        if (reached < best) {
          best = reached;
          u[k] = t;
        }
      }
    }
    return best;
  }

  // Rounds of the epigraph's COBYLA and a sweep, each from where the last ended, until one
  // gains nothing.
  double refine(std::vector<double> u) const {
    double best = peak(u);
    for (int round = 0; round < 6; ++round) {
      const double before = best;
      best = coordinate_sweep(u, epigraph_cobyla(u, best));
      if (!(best < before * (1.0 - 1e-12))) break;
    }
    return best;
  }

  double solve() const {
    const std::size_t n = free.size();
    const auto per_axis = static_cast<std::size_t>(std::floor(std::pow(double(grid_points_total), 1.0 / double(n))));
    std::size_t total = 1;
    for (std::size_t k = 0; k < n; ++k) total *= per_axis;
    struct Point {
      std::vector<double> u;
      double peak;
    };
    std::vector<Point> points;
    for (std::size_t flat = 0; flat < total; ++flat) {
      std::vector<double> u(n);
      std::size_t rest = flat;
      for (std::size_t k = 0; k < n; ++k) {
        u[k] = static_cast<double>(rest % per_axis) / static_cast<double>(per_axis - 1);
        rest /= per_axis;
      }
      points.push_back({u, peak(u)});
    }
    std::sort(points.begin(), points.end(), [](const Point& a, const Point& b) { return a.peak < b.peak; });
    double best = points.front().peak;
    for (std::size_t k = 0; k < std::min(refined_points, points.size()); ++k) best = std::min(best, refine(points[k].u));
    return best;
  }
};

void expect_agreement(const qbal::Problem& problem, const std::string& label) {
  const qbal::Summary summary = qbal::optimize(problem);
  ASSERT_TRUE(summary.usable) << label << ": " << summary.message;
  const double found = *summary.objective_value.q_C_kg;
  ASSERT_GE(summary.orbit.a_m * (1.0 - summary.orbit.e), qbal::perigee_radius_min_m(problem)) << label;
  const double reference = ProfileBruteForce(problem).solve();
  fmt::print("{}: auto {:.10e} C/kg in {:.2f} s, brute force {:.10e} C/kg, auto - brute force {:+.2e} relative\n",
             label, found, summary.wall_time_s, reference, (found - reference) / reference);
  EXPECT_LE(std::abs(found - reference) / reference, agreement)
      << label << fmt::format(": auto {:.12e} C/kg against the brute force's {:.12e} C/kg\n{}", found, reference,
                              summary.message);
}

TEST(ProfileOptimizerBruteForce, TheBundledSwitchedProblem) {
  expect_agreement(qbal::load_problem(std::filesystem::path(QBAL_SOURCE_DIR) / "problems" / "leo_hold_node_perigee.toml"),
                   "leo_hold_node_perigee.toml");
}

// Twenty boxes of two or three free elements, LEO to GSO, windows full and partial.
TEST(ProfileOptimizerBruteForce, SeededRandomSwitchedProblems) {
  std::mt19937_64 rng(20261216);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    qbal::Problem p;
    p.name = "random switched";
    p.env.srp_accel_m_s2 = 2e-5 + 8e-5 * unit(rng);
    const double a_km = unit(rng) < 0.6 ? 7000.0 + 2000.0 * unit(rng) : 26000.0 + 16000.0 * unit(rng);
    p.range(qbal::Element::a) = {a_km * 1e3, a_km * 1e3};
    // Every fifth box near circular, where v*.Gamma nearly touches zero (a gradient in e had erred
    // there), the others from 0.01.
    const double e_lo = k % 5 == 4 ? 0.001 * (1.0 + unit(rng)) : 0.01 + 0.1 * unit(rng);
    p.range(qbal::Element::e) = {e_lo, e_lo + 0.1 * unit(rng)};
    const double i = qbal::units::deg_to_rad(20.0 + 120.0 * unit(rng));
    p.range(qbal::Element::i) = {i, i};
    const double g_lo = qbal::units::two_pi * unit(rng);
    p.range(qbal::Element::g) = {g_lo, g_lo + qbal::units::deg_to_rad(40.0 + 100.0 * unit(rng))};
    const double h = qbal::units::two_pi * unit(rng);
    p.range(qbal::Element::h) = k % 2 == 0 ? qbal::ElementRange{h, h} : qbal::ElementRange{h, h + 1.0};
    const double theta = qbal::units::two_pi * unit(rng);
    p.window = k % 4 < 2 ? qbal::SunWindow::full_year() : qbal::SunWindow{theta, theta + 1.5};
    p.solver.seed = rng();
    expect_agreement(p, fmt::format("random switched problem {}", k));
  }
}

}  // namespace

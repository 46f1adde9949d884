// The `auto` pipeline against a brute force that shares none of its code path: a dense grid over
// the free elements on the exact peak (averaged_rates + peak_charges, no formulation, no
// regularization), its best local minima refined by NLopt's COBYLA called directly on an epigraph
// of the exact peaks and signed end values, with the perigee as a constraint. On every bundled
// problem and on seeded random problems, auto is never worse than it by more than 1e-6 relative,
// and within 1e-6 of it (see expect_agreement).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <limits>
#include <nlopt.hpp>
#include <random>
#include <vector>

#include "qbal/law_set.hpp"
#include "qbal/optimizer.hpp"
#include "qbal/problem.hpp"

namespace {

constexpr double agreement = 1e-6;
// Below this fraction of the box's median charge, the optimum is a zero of the charge (e.g. SRP's
// rate of g vanishes at every sun longitude on a surface of (e, i, h, g)); both must then reach it.
constexpr double zero_charge = 1e-6;
constexpr double grid_points_total = 2.0e5;
constexpr std::size_t refined_minima = 12;

struct BruteForce {
  const qbal::Problem& problem;
  std::vector<qbal::Element> free;
  double radius_min_m;

  explicit BruteForce(const qbal::Problem& p)
      : problem(p), radius_min_m(p.env.earth_radius_m + p.constraints.perigee_altitude_min_m) {
    for (std::size_t k = 0; k < qbal::element_count; ++k)
      if (!p.orbit[k].fixed()) free.push_back(static_cast<qbal::Element>(k));
  }

  std::array<double, qbal::element_count> elements(const std::vector<double>& u) const {
    std::array<double, qbal::element_count> x{};
    for (std::size_t k = 0; k < qbal::element_count; ++k) x[k] = problem.orbit[k].lo;
    for (std::size_t k = 0; k < free.size(); ++k) {
      const qbal::ElementRange& r = problem.range(free[k]);
      x[static_cast<std::size_t>(free[k])] = r.lo + std::clamp(u[k], 0.0, 1.0) * (r.hi - r.lo);
    }
    return x;
  }

  double perigee_violation(const std::vector<double>& u) const {
    const auto x = elements(u);
    return 1.0 - x[0] * (1.0 - x[1]) / radius_min_m;
  }

  bool singular(const qbal::Orbit& o) const { return o.e == 0.0 || std::abs(std::sin(o.i_rad)) < 1e-12; }

  std::vector<bool> balanced() const {
    return {problem.objective != qbal::Objective::constant(qbal::Element::g), problem.objective != qbal::Objective::constant(qbal::Element::h)};
  }

  // The objective's exact peak (C/kg); +inf where a charge is unbounded or undefined.
  double peak(const std::vector<double>& u) const {
    const qbal::Orbit o = qbal::orbit_at(elements(u));
    if (singular(o)) return std::numeric_limits<double>::infinity();
    const qbal::PeakCharges peaks = qbal::peak_charges(qbal::averaged_rates(problem.law_set, o, problem.env), problem.window);
    const double value = std::max(balanced()[0] ? peaks.q_h : 0.0, balanced()[1] ? peaks.q_g : 0.0);
    return std::isfinite(value) ? value : std::numeric_limits<double>::infinity();
  }

  // Charges the peak is made of, each smooth where the peak has a kink: the exact peak of each
  // balanced element and, for a window shorter than 180 deg, the signed charges at both ends.
  const std::vector<double>& pieces(const std::vector<double>& u) const {
    if (u != cached_u) {
      cached_u = u;
      cached_pieces = uncached_pieces(u);
    }
    return cached_pieces;
  }

  std::vector<double> uncached_pieces(const std::vector<double>& u) const {
    const qbal::Orbit o = qbal::orbit_at(elements(u));
    const double inf = std::numeric_limits<double>::infinity();
    const bool partial = problem.window.hi_rad - problem.window.lo_rad < qbal::units::pi;
    std::vector<double> out;
    if (singular(o)) return std::vector<double>(partial ? 10 : 2, inf);
    const qbal::AveragedRates rates = qbal::averaged_rates(problem.law_set, o, problem.env);
    const qbal::PeakCharges peaks = qbal::peak_charges(rates, problem.window);
    const std::array<double, 2> peak_of{peaks.q_h, peaks.q_g};
    const std::array<qbal::SunLinear<double>, 2> srp{rates.srp_hdot, rates.srp_gdot};
    const std::array<double, 2> lorentz{rates.lorentz_hdot_per_q, rates.lorentz_gdot_per_q};
    for (std::size_t el = 0; el < 2; ++el) {
      const bool on = balanced()[el];
      out.push_back(on ? peak_of[el] : 0.0);
      if (!partial) continue;
      for (const double theta : {problem.window.lo_rad, problem.window.hi_rad}) {
        const double q = srp[el].at(theta) / std::abs(lorentz[el]);
        out.push_back(on ? q : 0.0);
        out.push_back(on ? -q : 0.0);
      }
    }
    for (double& v : out)
      if (!std::isfinite(v)) v = inf;
    return out;
  }

  // The grid, then COBYLA from the best of its local minima (cells no higher than any neighbour
  // along an axis).
  double solve() const {
    const std::size_t n = free.size();
    if (n == 0) return peak({});
    const auto per_axis = static_cast<std::size_t>(
        std::clamp(std::floor(std::pow(grid_points_total, 1.0 / static_cast<double>(n))), 3.0, 4000.0));
    std::size_t total = 1;
    for (std::size_t k = 0; k < n; ++k) total *= per_axis;
    const auto point = [&](std::size_t flat) {
      std::vector<double> u(n);
      for (std::size_t k = 0; k < n; ++k, flat /= per_axis)
        u[k] = static_cast<double>(flat % per_axis) / static_cast<double>(per_axis - 1);
      return u;
    };
    std::vector<double> values(total);
    for (std::size_t c = 0; c < total; ++c) {
      const std::vector<double> u = point(c);
      values[c] = perigee_violation(u) <= 0.0 ? peak(u) : std::numeric_limits<double>::infinity();
    }
    std::vector<double> finite;
    for (const double v : values)
      if (std::isfinite(v)) finite.push_back(v);
    EXPECT_FALSE(finite.empty()) << "no grid point meets the perigee limit";
    std::nth_element(finite.begin(), finite.begin() + static_cast<std::ptrdiff_t>(finite.size() / 2), finite.end());
    scale = finite[finite.size() / 2];
    std::vector<std::size_t> minima;
    for (std::size_t c = 0; c < total; ++c) {
      if (!std::isfinite(values[c])) continue;
      bool lowest = true;
      for (std::size_t k = 0, stride = 1; k < n && lowest; ++k, stride *= per_axis) {
        const std::size_t along = (c / stride) % per_axis;
        if (along > 0 && values[c - stride] < values[c]) lowest = false;
        if (along + 1 < per_axis && values[c + stride] < values[c]) lowest = false;
      }
      if (lowest) minima.push_back(c);
    }
    std::sort(minima.begin(), minima.end(), [&](std::size_t x, std::size_t y) { return values[x] < values[y]; });
    minima.resize(std::min(minima.size(), refined_minima));
    grid_step = 1.0 / static_cast<double>(per_axis - 1);
    double best = values[minima.front()];
    for (const std::size_t c : minima) best = std::min(best, refine(point(c)));
    return best;
  }

  // COBYLA on the epigraph of the pieces, tau = charge / q_ref, restarted with a shrinking
  // initial step (and q_ref reset to the charge reached) until it stops improving.
  double refine(std::vector<double> u) const {
    double step = 0.5 * grid_step;
    const std::size_t n = u.size();
    const std::size_t m = pieces(u).size();
    struct Context {
      const BruteForce* self;
      double q_ref;
      std::size_t j;
    };
    double best = peak(u);
    for (int round = 0; round < 8 && best > 0.0; ++round) {
      Context shared{this, best, 0};
      std::vector<Context> per_piece(m, shared);
      nlopt::opt opt(nlopt::LN_COBYLA, static_cast<unsigned>(n + 1));
      std::vector<double> lo(n + 1, 0.0), hi(n + 1, 1.0);
      lo[n] = -1.0;
      hi[n] = 10.0;
      opt.set_lower_bounds(lo);
      opt.set_upper_bounds(hi);
      opt.set_min_objective([](const std::vector<double>& x, std::vector<double>&, void*) { return x.back(); }, nullptr);
      for (std::size_t j = 0; j < m; ++j) {
        per_piece[j].j = j;
        opt.add_inequality_constraint(
            [](const std::vector<double>& x, std::vector<double>&, void* data) {
              const auto& c = *static_cast<const Context*>(data);
              const std::vector<double> v(x.begin(), x.end() - 1);
              return std::min(c.self->pieces(v)[c.j] / c.q_ref, 1e6) - x.back();
            },
            &per_piece[j], 1e-14);
      }
      opt.add_inequality_constraint(
          [](const std::vector<double>& x, std::vector<double>&, void* data) {
            const auto& c = *static_cast<const Context*>(data);
            return c.self->perigee_violation(std::vector<double>(x.begin(), x.end() - 1));
          },
          &shared, 1e-14);
      opt.set_xtol_abs(1e-14);
      opt.set_maxeval(6000);
      std::vector<double> dx(n + 1, step);
      dx[n] = 0.1;
      opt.set_initial_step(dx);
      std::vector<double> x(u);
      x.push_back(1.0);
      double value = 0.0;
      try {
        opt.optimize(x, value);
      } catch (const nlopt::roundoff_limited&) {
      }
      const std::vector<double> v(x.begin(), x.end() - 1);
      const double refined = perigee_violation(v) <= 1e-12 ? peak(v) : std::numeric_limits<double>::infinity();
      if (!(refined < best * (1.0 - 1e-12))) break;
      best = refined;
      u = v;
      step *= 0.1;
    }
    return best;
  }

  // In the unit box of the free elements (exactly, for an orbit inside the box).
  std::vector<double> unit_point(const std::array<double, qbal::element_count>& x) const {
    std::vector<double> u;
    for (const qbal::Element el : free) {
      const qbal::ElementRange& r = problem.range(el);
      u.push_back((x[static_cast<std::size_t>(el)] - r.lo) / (r.hi - r.lo));
    }
    return u;
  }

  mutable double scale = 0.0;  // the median charge of the grid
  mutable double grid_step = 0.05;
  mutable std::vector<double> cached_u;
  mutable std::vector<double> cached_pieces;
};

// Two references: the brute force's own global search, which auto must never lose to, and COBYLA
// started from auto's orbit, which must gain nothing (auto's optimum is a converged local optimum).
// The grid can miss a narrow well that auto's polish finds, so auto may be better than the first;
// it must be within 1e-6 of the better of the two.
void expect_agreement(const qbal::Problem& problem, const std::string& label) {
  const qbal::Summary summary = qbal::optimize(problem);
  ASSERT_TRUE(summary.usable) << label << ": " << summary.message;
  ASSERT_TRUE(summary.objective_value.q_C_kg) << label;
  const double found = *summary.objective_value.q_C_kg;
  // The reported orbit lies in the problem's box, faces included, and meets the perigee limit.
  const std::array<double, qbal::element_count> elements{summary.orbit.a_m, summary.orbit.e, summary.orbit.i_rad,
                                                         summary.orbit.h_rad, summary.orbit.g_rad};
  for (std::size_t k = 0; k < qbal::element_count; ++k) {
    const qbal::ElementRange& r = problem.orbit[k];
    ASSERT_TRUE(r.lo <= elements[k] && elements[k] <= r.hi)
        << label << fmt::format(": element {} = {:.17g} outside [{:.17g}, {:.17g}]", k, elements[k], r.lo, r.hi);
  }
  ASSERT_GE(summary.orbit.a_m * (1.0 - summary.orbit.e), qbal::perigee_radius_min_m(problem)) << label;
  const BruteForce brute_force(problem);
  const double global = brute_force.solve();
  const double local = brute_force.refine(brute_force.unit_point(elements));
  const double reference = std::min(global, local);
  // A zero optimum has no relative error: both must come within zero_charge of the box's scale.
  const double zero = zero_charge * brute_force.scale;
  if (reference < zero) {
    fmt::print("{}: zero optimum: auto {:.3e} C/kg, brute force {:.3e} C/kg, grid median {:.3e} C/kg\n", label, found,
               reference, brute_force.scale);
    EXPECT_LT(found, zero) << label << ": brute force reaches a zero charge, " << reference << " C/kg, auto "
                           << found << " C/kg (median of the grid " << brute_force.scale << " C/kg)";
    return;
  }
  fmt::print("{}: auto {:.10e} C/kg, brute force {:.10e} C/kg (global search {:+.2e}, from auto's orbit {:+.2e})\n",
             label, found, reference, (found - global) / global, (found - local) / local);
  EXPECT_LE((found - global) / global, agreement)
      << label << fmt::format(": auto {:.12e} C/kg is worse than the brute force's {:.12e} C/kg\n{}", found, global,
                              summary.message);
  EXPECT_LE(std::abs(found - reference) / reference, agreement)
      << label << fmt::format(": auto {:.12e} C/kg, refined from auto's orbit {:.12e} C/kg\n{}", found, local,
                              summary.message);
}

TEST(OptimizerBruteForce, EveryBundledProblem) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(std::filesystem::path(QBAL_SOURCE_DIR) / "problems"))
    if (entry.path().extension() == ".toml") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 1u) << "no problems/*.toml";
  for (const auto& file : files) {
    const qbal::Problem problem = qbal::load_problem(file);
    // A charge profile's objective has its own brute force (test_profile_optimizer_brute_force_slow).
    if (!qbal::objective_on_balance_laws(problem.objective, problem.shadow)) continue;
    expect_agreement(problem, file.filename().string());
  }
}

// Random boxes: fixed and free elements, full-year, partial and single-date windows, every
// objective, both polarities, secular and paper laws, LEO to beyond GSO.
qbal::Problem random_problem(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto chance = [&](double p) { return unit(rng) < p; };
  qbal::Problem p;
  p.name = "random";
  p.law_set = chance(0.75) ? qbal::LawSet::secular : qbal::LawSet::paper;
  p.env.dipole = chance(0.5) ? qbal::DipolePolarity::earth : qbal::DipolePolarity::paper;
  p.env.srp_accel_m_s2 = 2e-5 + 8e-5 * unit(rng);
  const double a_lo_km = chance(0.7) ? 6900.0 + 3000.0 * unit(rng) : 20000.0 + 25000.0 * unit(rng);
  const double a_width_km = chance(0.4) ? 0.0 : 2000.0 * unit(rng);
  p.range(qbal::Element::a) = {a_lo_km * 1e3, (a_lo_km + a_width_km) * 1e3};
  // e_lo leaves the box's highest perigee at least 200 km up.
  const double e_room = 1.0 - (p.env.earth_radius_m + 2e5) / p.range(qbal::Element::a).hi;
  const double e_lo = std::min(0.002 + 0.15 * unit(rng), 0.9 * e_room);
  p.range(qbal::Element::e) = {e_lo, chance(0.3) ? e_lo : e_lo + 0.2 * unit(rng)};
  const double i_lo = qbal::units::deg_to_rad(15.0 + 130.0 * unit(rng));
  p.range(qbal::Element::i) = {i_lo, chance(0.6) ? i_lo : std::min(i_lo + qbal::units::deg_to_rad(30.0 * unit(rng)), 2.8)};
  for (const qbal::Element el : {qbal::Element::h, qbal::Element::g}) {
    const double lo = qbal::units::two_pi * unit(rng);
    const double u = unit(rng);
    p.range(el) = u < 0.35 ? qbal::ElementRange{0.0, qbal::units::two_pi}
                  : u < 0.7 ? qbal::ElementRange{lo, lo + qbal::units::deg_to_rad(20.0 + 100.0 * unit(rng))}
                            : qbal::ElementRange{lo, lo};
  }
  const double w = unit(rng);
  const double theta = qbal::units::two_pi * unit(rng);
  p.window = w < 0.4   ? qbal::SunWindow::full_year()
             : w < 0.8 ? qbal::SunWindow{theta, theta + qbal::units::deg_to_rad(10.0 + 160.0 * unit(rng))}
                       : qbal::SunWindow::at(theta);
  const double o = unit(rng);
  p.objective = o < 0.5 ? qbal::Objective::larger_single_element() : o < 0.75 ? qbal::Objective::constant(qbal::Element::h) : qbal::Objective::constant(qbal::Element::g);
  // A perigee limit that cuts through the box about half of the time.
  const double highest_altitude_m = p.range(qbal::Element::a).hi * (1.0 - e_lo) - p.env.earth_radius_m;
  const double lowest_altitude_m =
      std::max(0.0, p.range(qbal::Element::a).lo * (1.0 - p.range(qbal::Element::e).hi) - p.env.earth_radius_m);
  p.constraints.perigee_altitude_min_m =
      chance(0.5) ? lowest_altitude_m : lowest_altitude_m + (highest_altitude_m - lowest_altitude_m) * unit(rng);
  p.solver.seed = rng();
  return p;
}

TEST(OptimizerBruteForce, SeededRandomProblems) {
  std::mt19937_64 rng(20240611);
  for (int k = 0; k < 24; ++k) {
    const qbal::Problem p = random_problem(rng);
    expect_agreement(p, fmt::format("random problem {}", k));
  }
}

}  // namespace

#include "qbal/eclipse.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "qbal/errors.hpp"
#include "qbal/units.hpp"

namespace qbal {

double sun_apparent_radius_rad() {
  static const double alpha = std::asin(sun_radius_m / sun_mean_distance_m);
  return alpha;
}

double sunlit_fraction(const Eigen::Vector3d& r_m, const Eigen::Vector3d& sun, double earth_radius_m,
                       ShadowModel model) {
  const double x = r_m.dot(sun);
  switch (model) {
    case ShadowModel::none: return 1.0;
    case ShadowModel::cylindrical: return x < 0.0 && r_m.squaredNorm() - x * x < earth_radius_m * earth_radius_m ? 0.0 : 1.0;
    case ShadowModel::conical: break;
  }
  const double r = r_m.norm();
  const double sun_radius = sun_apparent_radius_rad();
  const double earth_radius = std::asin(std::min(1.0, earth_radius_m / r));
  const double separation = std::acos(std::clamp(-x / r, -1.0, 1.0));
  if (separation >= sun_radius + earth_radius) return 1.0;
  if (separation <= earth_radius - sun_radius) return 0.0;
  if (separation <= sun_radius - earth_radius) return 1.0 - (earth_radius * earth_radius) / (sun_radius * sun_radius);
  // Two overlapping disks (Montenbruck and Gill, Satellite Orbits, 3.4.2): the covered part is two
  // circular segments either side of the common chord, which lies at u from the sun's centre.
  // Written so that nothing cancels near a contact, where the covered part is a sliver: the chord's
  // half-length from the penetration depths, the segments from their angles by a series when thin.
  const double c = separation, alpha = sun_radius, beta = earth_radius;
  const double u = (c * c + alpha * alpha - beta * beta) / (2.0 * c);
  const double half_chord_sq = (alpha + beta - c) * (beta - alpha + c) * (alpha + beta + c) * (alpha - beta + c) / (4.0 * c * c);
  const double half_chord = std::sqrt(std::max(0.0, half_chord_sq));
  const auto segment = [](double radius, double half_angle) {
    // radius^2 (2 phi - sin 2 phi) / 2, by its series where 2 phi is small
    const double t = 2.0 * half_angle;
    const double lens = t < 0.1 ? t * t * t / 6.0 * (1.0 - t * t / 20.0 * (1.0 - t * t / 42.0 * (1.0 - t * t / 72.0)))
                                : t - std::sin(t);
    return 0.5 * radius * radius * lens;
  };
  const double covered = segment(alpha, std::atan2(half_chord, u)) + segment(beta, std::atan2(half_chord, c - u));
  return std::clamp(1.0 - covered / (units::pi * alpha * alpha), 0.0, 1.0);
}

Illumination illumination(const Eigen::Vector3d& r_m, const Eigen::Vector3d& sun, double earth_radius_m,
                          ShadowModel model) {
  if (model == ShadowModel::none) return Illumination::lit;
  const double r = r_m.norm();
  const double separation = std::acos(std::clamp(-r_m.dot(sun) / r, -1.0, 1.0));
  const double edge = separation - std::asin(std::min(1.0, earth_radius_m / r));
  const double sun_radius = model == ShadowModel::conical ? sun_apparent_radius_rad() : 0.0;
  return edge - sun_radius >= 0.0 ? Illumination::lit : edge + sun_radius < 0.0 ? Illumination::umbra : Illumination::penumbra;
}

Eigen::Vector3d position_at_eccentric_anomaly(const Orbit& orbit, const PerifocalFrame<double>& frame,
                                              double eccentric_anomaly_rad) {
  const double eta = std::sqrt(1.0 - orbit.e * orbit.e);
  return orbit.a_m * ((std::cos(eccentric_anomaly_rad) - orbit.e) * frame.p + eta * std::sin(eccentric_anomaly_rad) * frame.q);
}

namespace {

// p(E) = sum_k c_k cos kE + s_k sin kE, k = 0..4 (s_0 unused).
constexpr int max_degree = 4;
struct TrigPoly {
  std::array<double, max_degree + 1> c{}, s{};
  // The highest k with a nonzero term: the cylinder's boundary is of degree 2, the cones' of 4,
  // and evaluating it costs a step per degree.
  std::size_t degree() const {
    std::size_t k = max_degree;
    while (k > 0 && c[k] == 0.0 && s[k] == 0.0) --k;
    return k;
  }
};

TrigPoly operator+(TrigPoly p, const TrigPoly& q) {
  for (std::size_t k = 0; k <= max_degree; ++k) p.c[k] += q.c[k], p.s[k] += q.s[k];
  return p;
}
TrigPoly operator*(double f, TrigPoly p) {
  for (std::size_t k = 0; k <= max_degree; ++k) p.c[k] *= f, p.s[k] *= f;
  return p;
}
TrigPoly constant(double value) {
  TrigPoly p;
  p.c[0] = value;
  return p;
}

// Product by the product-to-sum identities; the degrees must add up to at most max_degree.
TrigPoly operator*(const TrigPoly& p, const TrigPoly& q) {
  TrigPoly out;
  const auto add = [&](int k, double cos_part, double sin_part) {
    // cos(-k) = cos k, sin(-k) = -sin k
    const auto m = static_cast<std::size_t>(std::abs(k));
    if (m > max_degree) throw InternalError("eclipse: trigonometric polynomial product above degree 4");
    out.c[m] += cos_part;
    out.s[m] += k < 0 ? -sin_part : sin_part;
  };
  for (int j = 0; j <= max_degree; ++j)
    for (int k = 0; k <= max_degree; ++k) {
      const double pc = p.c[static_cast<std::size_t>(j)], ps = j > 0 ? p.s[static_cast<std::size_t>(j)] : 0.0;
      const double qc = q.c[static_cast<std::size_t>(k)], qs = k > 0 ? q.s[static_cast<std::size_t>(k)] : 0.0;
      if (pc == 0.0 && ps == 0.0) continue;
      if (qc == 0.0 && qs == 0.0) continue;
      // cos j cos k = (cos(j+k) + cos(j-k))/2, sin j sin k = (cos(j-k) - cos(j+k))/2,
      // cos j sin k = (sin(j+k) - sin(j-k))/2, sin j cos k = (sin(j+k) + sin(j-k))/2
      add(j + k, 0.5 * (pc * qc - ps * qs), 0.5 * (pc * qs + ps * qc));
      add(j - k, 0.5 * (pc * qc + ps * qs), 0.5 * (ps * qc - pc * qs));
    }
  out.s[0] = 0.0;
  return out;
}

struct ValueSlope {
  double value, slope;
};
ValueSlope evaluate(const TrigPoly& p, std::size_t degree, double cos_e, double sin_e) {
  double value = p.c[0], slope = 0.0;
  double ck = 1.0, sk = 0.0;
  for (std::size_t k = 1; k <= degree; ++k) {
    const double next_c = ck * cos_e - sk * sin_e;
    sk = sk * cos_e + ck * sin_e;
    ck = next_c;
    value += p.c[k] * ck + p.s[k] * sk;
    slope += static_cast<double>(k) * (p.s[k] * ck - p.c[k] * sk);
  }
  return {value, slope};
}
ValueSlope evaluate(const TrigPoly& p, std::size_t degree, double e_rad) {
  return evaluate(p, degree, std::cos(e_rad), std::sin(e_rad));
}

// A bound on |p''|: sum k^2 (|c_k| + |s_k|).
double curvature_bound(const TrigPoly& p) {
  double bound = 0.0;
  for (std::size_t k = 1; k <= max_degree; ++k)
    bound += static_cast<double>(k * k) * (std::abs(p.c[k]) + std::abs(p.s[k]));
  return bound;
}

// Roots as found: more than a degree-4 polynomial has only where round-off makes a near-double root
// (a tangency) cross zero many times; tidy() clears that up.
struct Boundaries {
  std::array<double, 64> e_rad;  // the first `count` are set
  std::size_t count = 0;
  int tangencies = 0;
  // A root met twice (on a grid point, or at 0 and 2 pi) is one boundary.
  void add(double e) {
    for (std::size_t k = 0; k < count; ++k)
      if (std::abs(e_rad[k] - e) < 1e-13) return;
    if (count < e_rad.size()) e_rad[count++] = e;
  }
  // Sorts, then treats each cluster of three or more roots closer than 1e-8 rad to each other as
  // one contact: round-off noise of a near-double root (a tangency), which has a width of about
  // sqrt(1e-16) there. An odd number of sign changes is one crossing (kept), an even number a
  // contact of no duration. A lone pair is kept: a short eclipse, classified by its middle.
  void tidy() {
    std::sort(e_rad.begin(), e_rad.begin() + static_cast<std::ptrdiff_t>(count));
    std::size_t kept = 0;
    for (std::size_t first = 0; first < count;) {
      std::size_t last = first;
      while (last + 1 < count && e_rad[last + 1] - e_rad[last] < 1e-8) ++last;
      const std::size_t size = last - first + 1;
      if (size <= 2) {
        for (std::size_t k = first; k <= last; ++k) e_rad[kept++] = e_rad[k];
      } else if (size % 2 == 1) {
        e_rad[kept++] = e_rad[first + size / 2];
      } else {
        ++tangencies;
      }
      first = last + 1;
    }
    count = kept;
  }
};

// The root of p in [lo, hi], where p(lo) and p(hi) differ in sign (p(lo) <= 0 < p(hi) or the
// reverse): Newton's iteration, kept inside the shrinking bracket by bisection.
double polish_root(const TrigPoly& p, std::size_t degree, double curvature, double lo, double hi, double value_lo,
                   double value_hi) {
  const bool rising = value_lo <= 0.0;
  double x = std::clamp(lo - value_lo * (hi - lo) / (value_hi - value_lo), lo, hi);  // the chord's root
  for (int iteration = 0; iteration < 100 && hi - lo > 1e-15; ++iteration) {
    const ValueSlope v = evaluate(p, degree, x);
    if (v.value == 0.0) return x;
    if ((v.value < 0.0) == rising) lo = x; else hi = x;
    const double newton = x - v.value / v.slope;
    // Newton's error after this step is at most B step^2 / (2 |p'|) (B >= |p''|): below round-off,
    // the step is the last one (it may land on an end of the bracket).
    const double step = newton - x;
    if (curvature * step * step <= 2e-16 * std::abs(v.slope) || std::abs(step) <= 1e-15 * (1.0 + std::abs(x)))
      return std::clamp(newton, lo, hi);
    const bool inside = v.slope != 0.0 && newton > lo && newton < hi;
    const double next = inside ? newton : 0.5 * (lo + hi);
    if (std::abs(next - x) < 1e-15) return next;
    x = next;
  }
  return x;
}

// Every root of p in [0, 2 pi). The circle is cut into 32 intervals; an interval whose ends have
// the same sign is root-free when min(|p(u)|, |p(v)|) > B (v - u)^2 / 8 with B >= |p''| (the
// chord minus the largest sag a curvature of B allows), and is halved otherwise. An interval with
// a sign change holds a root, which is polished once p is proved monotone on it. An interval still
// unproven at 1e-10 rad is a tangency (or two roots closer than that, an eclipse too short to
// matter): no boundary.
constexpr std::size_t grid = 32;
struct GridTrig {
  std::array<double, grid + 1> cos_e{}, sin_e{};
};
// cos and sin of the grid points, computed once: sampling is most of the cost of a search.
const GridTrig& grid_trig() {
  static const GridTrig table = [] {
    GridTrig t;
    for (std::size_t k = 0; k <= grid; ++k) {
      t.cos_e[k] = std::cos(units::two_pi * static_cast<double>(k) / grid);
      t.sin_e[k] = std::sin(units::two_pi * static_cast<double>(k) / grid);
    }
    return t;
  }();
  return table;
}

// Only where the orbit can be behind the Earth: intervals on which x = r.S / a stays above x_max
// (proved as for p, with x's own curvature bound) are skipped, for no shadow reaches there.
void add_roots(const TrigPoly& p, const TrigPoly& x, double x_max, Boundaries& out) {
  constexpr double shortest = 1e-10;
  const std::size_t degree = p.degree();
  const double bound = curvature_bound(p), x_sag = curvature_bound(x) * (units::two_pi / grid) * (units::two_pi / grid) / 8.0;
  struct Interval {
    double lo, hi, value_lo, value_hi;
  };
  std::array<Interval, 128> stack;  // written before read: no zeroing on the hot path
  std::size_t top = 0;
  double last_tangency = -1.0;
  const GridTrig& trig = grid_trig();
  const auto x_at = [&](std::size_t k) { return x.c[0] + x.c[1] * trig.cos_e[k] + x.s[1] * trig.sin_e[k]; };
  bool have_lo = false;
  double value_lo = 0.0;
  for (std::size_t k = 0; k < grid; ++k) {
    if (std::min(x_at(k), x_at(k + 1)) - x_max > x_sag) {
      have_lo = false;
      continue;
    }
    const double lo = units::two_pi * static_cast<double>(k) / grid, hi = units::two_pi * static_cast<double>(k + 1) / grid;
    if (!have_lo) value_lo = evaluate(p, degree, trig.cos_e[k], trig.sin_e[k]).value;
    const double value_hi = evaluate(p, degree, trig.cos_e[k + 1], trig.sin_e[k + 1]).value;
    have_lo = true;
    stack[top++] = {lo, hi, value_lo, value_hi};
    value_lo = value_hi;
    while (top > 0) {
      const Interval iv = stack[--top];
      const double width = iv.hi - iv.lo;
      const bool unresolvable = width < shortest || top + 2 > stack.size();
      if ((iv.value_lo <= 0.0) != (iv.value_hi <= 0.0)) {
        // A sign change proves an odd number of roots, not one (a penumbra entry, an umbra entry
        // and exit can share an interval): polish only where p is monotone across the interval,
        // |p'(lo)| above the most that |p''| <= B can turn it over the width; halve otherwise.
        if (unresolvable || std::abs(evaluate(p, degree, iv.lo).slope) > bound * width) {
          const double root = polish_root(p, degree, bound, iv.lo, iv.hi, iv.value_lo, iv.value_hi);
          if (root < units::two_pi) out.add(root);
          continue;
        }
      } else {
        if (std::min(std::abs(iv.value_lo), std::abs(iv.value_hi)) > bound * width * width / 8.0) continue;
        if (unresolvable) {
          if (iv.lo - last_tangency > 1e3 * shortest) ++out.tangencies;
          last_tangency = iv.hi;
          continue;
        }
      }
      const double mid = 0.5 * (iv.lo + iv.hi), value_mid = evaluate(p, degree, mid).value;
      stack[top++] = {mid, iv.hi, value_mid, iv.value_hi};  // the left half is taken first
      stack[top++] = {iv.lo, mid, iv.value_lo, value_mid};
    }
  }
}

// The roots of c0 + A cos E + B sin E in [0, 2 pi), in closed form, where keep(E) holds.
template <class Keep>
void add_roots_degree1(const TrigPoly& p, Boundaries& out, Keep&& keep) {
  const double amplitude = std::hypot(p.c[1], p.s[1]);
  if (!(amplitude > std::abs(p.c[0]))) return;
  const double phase = std::atan2(p.s[1], p.c[1]), half_width = std::acos(-p.c[0] / amplitude);
  for (const double e : {phase - half_width, phase + half_width})
    if (keep(e)) out.add(e - units::two_pi * std::floor(e / units::two_pi));
}

EclipseGeometry lit_all_around() {
  EclipseGeometry g;
  g.arc_storage[0] = {0.0, units::two_pi, Illumination::lit};
  g.arc_count = 1;
  return g;
}

}  // namespace

EclipseGeometry locate_eclipse(const Orbit& orbit, const PerifocalFrame<double>& frame, const Eigen::Vector3d& sun,
                               const Environment& env, ShadowModel model) {
  if (model == ShadowModel::none) return lit_all_around();
  const double e = orbit.e, eta = std::sqrt(1.0 - e * e);
  static const double sin_alpha = std::sin(sun_apparent_radius_rad()), cos_alpha = std::cos(sun_apparent_radius_rad());
  // Cleared at the cost of a dot product (most dates of a high orbit): every point of the orbit is
  // at least r |S.W| from the shadow's axis (r lies in the plane whose normal is W), and the shadow
  // is no wider than R_E (cylinder) or R_E + r sin(alpha) (the penumbra cone, r <= a (1 + e)).
  // The perigee must clear the side-on boundary below (R_E / cos(alpha); R_E for the cylinder).
  const double model_cos = model == ShadowModel::cylindrical ? 1.0 : cos_alpha;
  const double perigee_m = orbit.a_m * (1.0 - e);
  const double shadow_radius_m = model == ShadowModel::cylindrical
                                     ? env.earth_radius_m
                                     : env.earth_radius_m + orbit.a_m * (1.0 + e) * sin_alpha;
  if (perigee_m * std::abs(sun.dot(frame.w)) > shadow_radius_m && perigee_m * model_cos > env.earth_radius_m)
    return lit_all_around();
  // Lengths in units of a: x = r.S / a, r2 = |r|^2 / a^2, d2 = r2 - x^2.
  TrigPoly x;
  x.c = {-e * sun.dot(frame.p), sun.dot(frame.p), 0.0, 0.0, 0.0};
  x.s = {0.0, eta * sun.dot(frame.q), 0.0, 0.0, 0.0};
  TrigPoly r2;
  r2.c = {1.0 + 0.5 * e * e, -2.0 * e, 0.5 * e * e, 0.0, 0.0};
  const TrigPoly d2 = r2 + (-1.0) * (x * x);
  const double rho = env.earth_radius_m / orbit.a_m;
  TrigPoly boundary;
  // The shadow reaches x = r.S / a < x_max: 0 for the cylinder; for the cones, whose penumbra edge
  // makes the angle alpha with the axis, x < (|r| / a) sin(alpha) <= (1 + e) sin(alpha).
  double x_max = 0.0;
  if (model == ShadowModel::cylindrical) {
    boundary = d2 + constant(-rho * rho);
  } else {
    x_max = (1.0 + e) * sin_alpha;
    const TrigPoly left = d2 + constant(rho * rho) + (-sin_alpha * sin_alpha) * r2;
    boundary = left * left + (-4.0 * rho * rho * cos_alpha * cos_alpha) * d2;
  }
  Boundaries b;
  add_roots(boundary, x, x_max, b);
  // Where r.S = 0 the shadow's edge is a boundary only for an orbit that dips into the Earth's
  // disk seen side-on (|r| < R_E / cos alpha): never for a valid orbit, but the locator does not
  // validate.
  add_roots_degree1(x, b, [&](double ecc) { return orbit.a_m * (1.0 - e * std::cos(ecc)) * model_cos < env.earth_radius_m; });
  b.tidy();
  EclipseGeometry g;
  g.tangencies = b.tangencies;

  const auto light_at = [&](double ecc) {
    const double nu = sunlit_fraction(position_at_eccentric_anomaly(orbit, frame, ecc), sun, env.earth_radius_m, model);
    return nu >= 1.0 ? Illumination::lit : nu <= 0.0 ? Illumination::umbra : Illumination::penumbra;
  };
  const auto push = [&](double lo, double hi) {
    if (hi - lo <= 0.0) return;
    const Illumination light = light_at(0.5 * (lo + hi));
    if (g.arc_count > 0 && g.arc_storage[g.arc_count - 1].light == light)
      g.arc_storage[g.arc_count - 1].end_E_rad = hi;
    else if (g.arc_count < g.arc_storage.size())
      g.arc_storage[g.arc_count++] = {lo, hi, light};
    else
      throw InternalError("eclipse: more light arcs than the boundary polynomials allow");
  };
  if (b.count == 0) {
    push(0.0, units::two_pi);
  } else {
    for (std::size_t k = 0; k + 1 < b.count; ++k) push(b.e_rad[k], b.e_rad[k + 1]);
    push(b.e_rad[b.count - 1], b.e_rad[0] + units::two_pi);
  }
  // The last arc runs into the first: one arc when both have the same light.
  if (g.arc_count > 1 && g.arc_storage[0].light == g.arc_storage[g.arc_count - 1].light) {
    g.arc_storage[0].begin_E_rad = g.arc_storage[g.arc_count - 1].begin_E_rad - units::two_pi;
    --g.arc_count;
  }

  double dark = 0.0;  // integral of (1 - sunlit fraction) dM over the revolution
  for (const LightArc& arc : g.arcs()) {
    if (arc.light == Illumination::umbra) {
      dark += arc.end_E_rad - arc.begin_E_rad - e * (std::sin(arc.end_E_rad) - std::sin(arc.begin_E_rad));
    } else if (arc.light == Illumination::penumbra) {
      for_each_penumbra_node(arc.begin_E_rad, arc.end_E_rad, [&](double ecc, double w) {
        const double nu = sunlit_fraction(position_at_eccentric_anomaly(orbit, frame, ecc), sun, env.earth_radius_m, model);
        dark += w * (1.0 - nu) * (1.0 - e * std::cos(ecc));
      });
    }
  }
  g.shadow_fraction = dark / units::two_pi;
  return g;
}

}  // namespace qbal

#pragma once
// The peak over a window of sun longitude th when the Earth's shadow is modelled. The SRP rates are
// then no longer A cos(th - phi) (peak.hpp's closed form does not apply): they are smooth in th
// except where the shadow's shape changes (an eclipse season begins or ends: the eclipse duration
// grows like the square root of the distance in th, a cusp), so the peak is a 1-D global maximum.
//
// window_peaks finds it for several functions of th at once (one evaluation serves them all):
//   1. sample the window on a grid (64 intervals per year, at least 4), the shape and the values
//      from one evaluation;
//   2. where the shape (an integer the caller derives from the geometry, e.g. the eclipse's arc
//      count) differs between neighbouring samples, have the caller bracket the change to 1e-10 rad
//      (bisect_shape_change does it for any shape) and keep both ends of the bracket (the maximum
//      of a cusp lies on its smooth side), and repeat until the shape meets the next sample's; a
//      shape that changes and changes back within one grid step is not seen (an eclipse season
//      shorter than 5.6 deg of sun longitude);
//   3. refine every sample that is not below its neighbours by Brent's method (golden section with
//      parabolic steps) inside its neighbours' bracket, cut short at a change of shape so that it
//      lies within one smooth piece, evaluating the values as those of a th in a piece of that
//      shape (which lets the caller skip what the shape already tells, e.g. that nothing is eclipsed);
//   4. the window's ends are candidates too, refined the same way toward their one neighbour;
//   5. an end of a piece (a window end, either end of a change's bracket) whose values rise into it,
//      as probes 1e-7 rad inside and halfway to its neighbour show, is its piece's top there and is
//      not refined.
// shadow_peak_charges evaluates a piece with no shadowed arc by the sunlit law: an eclipse season
// shorter than a grid step between two sunlit samples (unseen, above) is then sunlit there too.
// The grid must be finer than the functions' features: for SRP rates, whose shadow-free part has one
// maximum per half year, 64 per year leaves each smooth piece a few samples per feature. The test
// compares against 100001 samples on 500 random orbits and windows.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "qbal/environment.hpp"
#include "qbal/orbit.hpp"
#include "qbal/peak.hpp"
#include "qbal/shadow.hpp"

namespace qbal {

struct WindowPeak {
  double value = 0.0;
  double theta_rad = 0.0;
};

template <std::size_t K>
struct ShapedValues {
  int shape = 0;
  std::array<double, K> values{};
};

// [lo, hi], no wider than shape_change_bracket_rad, with shape(lo) the shape the search started from
// and shape(hi) another.
inline constexpr double shape_change_bracket_rad = 1e-10;
struct ShapeChange {
  double lo_rad, hi_rad;
};

// sample(th) returns ShapedValues<K>; change(lo, hi, shape_lo) brackets a change of shape between lo
// (of shape shape_lo) and hi (of another) as a ShapeChange; values_in(th, shape) returns the values
// at a th that lies in a piece of that shape. See the header comment.
template <std::size_t K, class Sample, class Change, class ValuesIn>
std::array<WindowPeak, K> window_peaks(Sample&& sample, Change&& change, ValuesIn&& values_in, const SunWindow& window);

// A change of shape(th) between lo (of shape shape_lo) and hi, by bisection: 30 calls of shape from a
// grid step. Knows nothing of the shape but its value; a caller that knows more can do better.
template <class Shape>
ShapeChange bisect_shape_change(Shape&& shape, double lo, double hi, int shape_lo) {
  while (hi - lo > shape_change_bracket_rad) {
    const double mid = 0.5 * (lo + hi);
    (shape(mid) == shape_lo ? lo : hi) = mid;
  }
  return {lo, hi};
}

// The peak over the window of |q_h| and |q_g|, the constant charges that balance SRP's drift of h
// and of g (|SRP rate(th)| / |Lorentz rate per unit q|, the latter independent of th), with the
// shadow model: the charge (C/kg), the th where it peaks and the shadow fraction there.
// Where a charge is unbounded (e = 0, i = 0 or 180 deg, no authority) the values are not finite,
// as for peak_charges (balance.hpp): callers classify with singular_places first. Throws
// InputError for an invalid window (validate(SunWindow)); does not validate the orbit.
struct ShadowPeak {
  double q_C_kg = 0.0;
  double theta_rad = 0.0;
  double shadow_fraction = 0.0;
};
struct ShadowPeakCharges {
  ShadowPeak q_h;
  ShadowPeak q_g;
};
ShadowPeakCharges shadow_peak_charges(const Orbit& orbit, const Environment& env, const SunWindow& window,
                                      ShadowModel shadow);

namespace shadow_peak_detail {

// Brent's method for a maximum of f on [lo, hi] starting from x (f(x) = fx known): golden-section
// steps with parabolic interpolation where it is safe (Brent 1973, ch. 5), to a bracket of about 4e-8 rad.
template <class F>
WindowPeak brent_maximum(F&& f, double lo, double hi, double x, double fx) {
  constexpr double golden = 0.3819660112501051;
  // In th: the value near a smooth top is then within f'' (1e-8)^2 / 2 of it, ~1e-14 relative.
  constexpr double tolerance = 1e-8;
  double w = x, v = x, fw = fx, fv = fx, d = 0.0, e = 0.0;
  for (int iteration = 0; iteration < 100; ++iteration) {
    const double mid = 0.5 * (lo + hi);
    if (std::abs(x - mid) <= 2.0 * tolerance - 0.5 * (hi - lo)) break;
    bool parabolic = false;
    if (std::abs(e) > tolerance) {
      // Parabola through (x, fx), (w, fw), (v, fv), for a maximum.
      double r = (x - w) * (fx - fv), q = (x - v) * (fx - fw), p = (x - v) * q - (x - w) * r;
      q = 2.0 * (q - r);
      if (q > 0.0) p = -p;
      q = std::abs(q);
      if (std::abs(p) < std::abs(0.5 * q * e) && p > q * (lo - x) && p < q * (hi - x)) {
        e = d;
        d = p / q;
        parabolic = true;
        if ((x + d) - lo < 2.0 * tolerance || hi - (x + d) < 2.0 * tolerance) d = x < mid ? tolerance : -tolerance;
      }
    }
    if (!parabolic) {
      e = (x < mid ? hi : lo) - x;
      d = golden * e;
    }
    const double u = std::abs(d) >= tolerance ? x + d : x + (d > 0.0 ? tolerance : -tolerance);
    const double fu = f(u);
    if (fu >= fx) {
      (u < x ? hi : lo) = x;
      v = w, fv = fw, w = x, fw = fx, x = u, fx = fu;
    } else {
      (u < x ? lo : hi) = u;
      if (fu >= fw || w == x) {
        v = w, fv = fw, w = u, fw = fu;
      } else if (fu >= fv || v == x || v == w) {
        v = u, fv = fu;
      }
    }
  }
  return {fx, x};
}

}  // namespace shadow_peak_detail

template <std::size_t K, class Sample, class Change, class ValuesIn>
std::array<WindowPeak, K> window_peaks(Sample&& sample_at, Change&& change, ValuesIn&& values_in, const SunWindow& window) {
  validate(window);
  struct Sampled {
    double theta;
    int shape;
    std::array<double, K> values;
  };
  const double length = window.hi_rad - window.lo_rad;
  const int intervals = std::max(4, static_cast<int>(std::ceil(64.0 * length / (2.0 * units::pi))));
  std::vector<Sampled> samples;
  samples.reserve(static_cast<std::size_t>(intervals) + 9);
  const auto sample = [&](double th) {
    ShapedValues<K> at = sample_at(th);
    return Sampled{th, at.shape, at.values};
  };
  samples.push_back(sample(window.lo_rad));
  if (length > 0.0) {
    for (int k = 1; k <= intervals; ++k) {
      const double th = k == intervals ? window.hi_rad : window.lo_rad + length * k / intervals;
      Sampled next = sample(th);
      // A change of shape: bracket it and insert both ends of the bracket; again from there while
      // the shape still differs from the next sample's (the penumbra-only phase of a conical
      // eclipse season can be shorter than a grid step).
      while (next.shape != samples.back().shape && th - samples.back().theta > shape_change_bracket_rad) {
        const ShapeChange bracket = change(samples.back().theta, th, samples.back().shape);
        if (bracket.lo_rad > samples.back().theta) samples.push_back(sample(bracket.lo_rad));
        if (bracket.hi_rad >= th) break;
        samples.push_back(sample(bracket.hi_rad));
      }
      samples.push_back(std::move(next));
    }
  }
  std::array<WindowPeak, K> best{};
  for (std::size_t j = 0; j < K; ++j) best[j] = {samples[0].values[j], samples[0].theta};
  for (std::size_t k = 0; k < samples.size(); ++k) {
    // Refine only inside one smooth piece, at a sample not below its neighbours in that piece:
    // the bracket stops at a window end or at a change of shape, next to which the sample is an
    // end of the bracket (a maximum just past a cusp lies between it and its other neighbour).
    const bool left_same = k > 0 && samples[k - 1].shape == samples[k].shape;
    const bool right_same = k + 1 < samples.size() && samples[k + 1].shape == samples[k].shape;
    const Sampled& left = samples[left_same ? k - 1 : k];
    const Sampled& right = samples[right_same ? k + 1 : k];
    const int piece = samples[k].shape;
    // At an end of its piece, a function that rises into the end has its top there (within the
    // piece, whose features are wider than the grid): probes 1e-7 rad inside and halfway to the
    // neighbour tell, where a search toward the end would take some 30 evaluations for nothing.
    // The near probe alone would not do next to a cusp, where the square root of the distance
    // dominates at 1e-7 rad and can fall before the smooth part rises above the end. A probe
    // above the end starts the search, which might otherwise shrink onto the end from a first
    // step that lands in that fall. A piece too thin for the probes (2e-7 rad) is its ends.
    std::array<bool, K> refine{};
    bool any = false;
    for (std::size_t j = 0; j < K; ++j) {
      const double here = samples[k].values[j];
      if (here > best[j].value) best[j] = {here, samples[k].theta};
      refine[j] = (left_same || right_same) && here >= left.values[j] && here >= right.values[j];
      any = any || refine[j];
    }
    if (!any) continue;
    const double toward_neighbour = left_same != right_same ? (left_same ? left : right).theta - samples[k].theta : 0.0;
    const bool piece_end = toward_neighbour != 0.0;
    if (piece_end && std::abs(toward_neighbour) <= 2e-7) continue;
    const std::array<double, 2> probe_theta{samples[k].theta + std::copysign(1e-7, toward_neighbour),
                                            samples[k].theta + 0.5 * toward_neighbour};
    std::array<std::array<double, K>, 2> probe_values{};
    if (piece_end)
      for (std::size_t p = 0; p < 2; ++p) probe_values[p] = values_in(probe_theta[p], piece);
    for (std::size_t j = 0; j < K; ++j) {
      if (!refine[j]) continue;
      WindowPeak start{samples[k].values[j], samples[k].theta};
      if (piece_end) {
        for (std::size_t p = 0; p < 2; ++p)
          if (probe_values[p][j] > start.value) start = {probe_values[p][j], probe_theta[p]};
        if (start.value > best[j].value) best[j] = start;
        if (start.theta_rad == samples[k].theta) continue;
      }
      const auto one = [&](double th) { return values_in(th, piece)[j]; };
      const WindowPeak refined = shadow_peak_detail::brent_maximum(one, left.theta, right.theta, start.theta_rad, start.value);
      if (refined.value > best[j].value) best[j] = refined;
    }
  }
  return best;
}

}  // namespace qbal

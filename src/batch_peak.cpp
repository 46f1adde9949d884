#include "qbal/batch_peak.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <fmt/format.h>

#include "qbal/errors.hpp"
#include "qbal/law_set.hpp"
#include "qbal/vector_trig.hpp"

namespace qbal {
namespace {

// Orbits per block: the angles, sines and cosines of a block (18 kB) stay in L1.
constexpr std::size_t block_size = 256;

[[noreturn]] void throw_non_finite_angle(const Orbit& o, std::size_t index) {
  const auto field = [&](std::string_view name) { return fmt::format("orbits[{}].{}", index, name); };
  const std::string allowed = "a finite angle (rad)";
  if (!std::isfinite(o.i_rad)) throw InputError(field("i_rad"), o.i_rad, allowed);
  if (!std::isfinite(o.h_rad)) throw InputError(field("h_rad"), o.h_rad, allowed);
  throw InputError(field("g_rad"), o.g_rad, allowed);
}

// The laws and the peak for one block, every input a structure of arrays. Straight-line code
// from end to end (peak_magnitude selects instead of branching), so that GCC vectorizes the
// loop: the laws are divisions and square roots, which it then does 4 or 8 at a time. One clone
// per instruction set, picked once at load time through an ifunc (as in vector_trig.cpp).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx512f", "avx2", "default")))
#endif
void peak_block(const double* a_m, const double* e, const double* sine, const double* cosine, std::size_t n,
                ObliquityTrig obliquity, Environment env, PreparedSunWindow window, PeakCharges* out) {
  // By value: out could otherwise alias the parameters, which would keep the loop scalar.
  for (std::size_t k = 0; k < n; ++k) {
    const OrbitAngles<double> trig{sine[k],     cosine[k],     sine[n + k],
                                   cosine[n + k], sine[2 * n + k], cosine[2 * n + k]};
    const Orbit orbit{a_m[k], e[k], 0.0, 0.0, 0.0};  // the angles enter through trig alone
    out[k] = peak_charges(secular_rates(orbit, trig, obliquity, env), window);
  }
}

}  // namespace

void secular_peak_charges(std::span<const Orbit> orbits, const Environment& env, const SunWindow& window,
                          std::span<PeakCharges> out) {
  if (out.size() != orbits.size())
    throw InputError("out", fmt::format("{} elements", out.size()),
                     fmt::format("as many elements as orbits ({})", orbits.size()));
  validate(window);
  const ObliquityTrig obliquity = obliquity_trig(env);
  const PreparedSunWindow prepared = prepare(window);
  // Structure of arrays: the block's i, then its h, then its g, so one sincos_many covers all three.
  std::array<double, 3 * block_size> angle, sine, cosine;
  std::array<double, block_size> a_m, e;
  for (std::size_t start = 0; start < orbits.size(); start += block_size) {
    const std::span<const Orbit> block = orbits.subspan(start, std::min(block_size, orbits.size() - start));
    const std::size_t n = block.size();
    for (std::size_t k = 0; k < n; ++k) {
      angle[k] = block[k].i_rad;
      angle[n + k] = block[k].h_rad;
      angle[2 * n + k] = block[k].g_rad;
      a_m[k] = block[k].a_m;
      e[k] = block[k].e;
    }
    const std::span<const double> angles(angle.data(), 3 * n);
    if (!std::all_of(angles.begin(), angles.end(), [](double x) { return std::isfinite(x); })) {
      const auto bad = std::find_if(block.begin(), block.end(), [](const Orbit& o) {
        return !std::isfinite(o.i_rad) || !std::isfinite(o.h_rad) || !std::isfinite(o.g_rad);
      });
      throw_non_finite_angle(*bad, start + static_cast<std::size_t>(bad - block.begin()));
    }
    sincos_many(angles, std::span(sine.data(), 3 * n), std::span(cosine.data(), 3 * n));
    peak_block(a_m.data(), e.data(), sine.data(), cosine.data(), n, obliquity, env, prepared, out.data() + start);
  }
}

}  // namespace qbal

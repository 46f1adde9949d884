// Built with -ffast-math (src/CMakeLists.txt), for this file alone: glibc's <math.h> declares the
// SIMD variants of sin and cos (_ZGV*_sin, _ZGV*_cos) only under __FAST_MATH__, and GCC vectorizes
// the loop below into calls to them. Keep this file to that loop: any other floating-point code
// here, including inline functions it instantiates from headers, would be compiled under
// fast-math's assumptions (hence no finiteness checks here: fast-math may fold them away).
#include "qbal/vector_trig.hpp"

#include <cmath>
#include <cstddef>
#include <string>

#include "qbal/errors.hpp"

namespace qbal {
namespace {

// One clone per instruction set, picked once at load time through an ifunc: the library still
// runs on any x86-64 and uses AVX2 or AVX-512 where the CPU has them.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx512f", "avx2", "default")))
#endif
void sincos_loop(const double* x, double* sin_x, double* cos_x, std::size_t count) {
  for (std::size_t k = 0; k < count; ++k) {
    sin_x[k] = std::sin(x[k]);
    cos_x[k] = std::cos(x[k]);
  }
}

}  // namespace

void sincos_many(std::span<const double> x, std::span<double> sin_x, std::span<double> cos_x) {
  if (sin_x.size() != x.size() || cos_x.size() != x.size())
    throw InputError("sin_x, cos_x", std::to_string(sin_x.size()) + ", " + std::to_string(cos_x.size()),
                     "spans of the size of x (" + std::to_string(x.size()) + ")");
  sincos_loop(x.data(), sin_x.data(), cos_x.data(), x.size());
}

}  // namespace qbal

#pragma once
// Sines and cosines of many angles at once, through glibc's vector math library (libmvec) on
// x86-64: 2, 4 or 8 angles per call (SSE2, AVX2 or AVX-512, chosen at run time for the CPU), some
// 4-13 times the throughput of std::sin and std::cos one angle at a time.
//
// Accuracy: libmvec's sin and cos are within 4 ulp of the exact result (glibc's manual, "Errors
// in Math Functions"); std::sin and std::cos are within 1 ulp. Results may therefore differ from
// std::sin/std::cos by a few ulp. Elsewhere (other CPUs, compilers or C libraries) this is the
// scalar loop over std::sin and std::cos.
//
// Inputs must be finite: the vector code is built with -ffast-math (glibc declares its SIMD
// variants only then), which assumes no NaN or infinity, so the result for one is unspecified.
// Callers check finiteness before calling (batch_peak.cpp does), outside that translation unit.
#include <span>

namespace qbal {

// sin_x[k] = sin(x[k]) and cos_x[k] = cos(x[k]) for every k; the three spans must have the same
// size (InputError otherwise), and x must not overlap the outputs.
void sincos_many(std::span<const double> x, std::span<double> sin_x, std::span<double> cos_x);

}  // namespace qbal

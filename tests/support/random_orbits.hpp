#pragma once
// Seeded random orbits for tests and benchmarks: LEO to beyond GSO (a 6700..45000 km), e in
// [1e-3, 0.8], i in [1, 179] deg, every h and g, the perigee above ground. One definition, so
// that a test and the benchmark of the same code draw the same population.
#include <cstdint>
#include <random>
#include <vector>

#include "qbal/environment.hpp"
#include "qbal/orbit.hpp"

namespace qbal::test_support {

inline Orbit random_orbit(std::mt19937_64& rng, const Environment& env = {}) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (;;) {
    const Orbit o = orbit_from_km_deg(6700.0 + 38300.0 * unit(rng), 1e-3 + 0.799 * unit(rng), 1.0 + 178.0 * unit(rng),
                                      360.0 * unit(rng), 360.0 * unit(rng));
    if (o.a_m * (1.0 - o.e) >= env.earth_radius_m) return o;
  }
}

inline std::vector<Orbit> random_orbits(std::size_t count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Orbit> out;
  while (out.size() < count) out.push_back(random_orbit(rng));
  return out;
}

}  // namespace qbal::test_support

// The shadow-aware secular SRP rates (srp_rates.hpp: the sunlit closed forms minus the umbra arcs
// in closed form, penumbra arcs by quadrature of the moment integrands) against the referee
// (quadrature_laws.hpp: Gauss-Legendre, arc by arc, of the Gauss equations driven by the force
// vector times the sunlit fraction). They share the arc locator (eclipse.hpp), which test_eclipse
// checks against brute-force sampling, and nothing else.
//
// Population, 4000 orbits with a random sun longitude each, both shadow models:
//   2500 of the seeded LEO-to-GSO population (tests/support/random_orbits.hpp, e up to 0.8),
//   1000 highly eccentric ones (e in [0.8, 0.9], perigee 200 to 3000 km up),
//   500 grazing: the Earth's radius set to the orbit's closest approach to the shadow axis on the
//   night side, so that the orbit touches the cylinder.
// Fully lit orbits occur on their own (high orbits, the sun far from the orbit plane); the test
// counts them. Errors are measured against the terms' scale (tests/support/srp_term_scales.hpp).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <random>

#include "qbal/eclipse.hpp"
#include "qbal/forces.hpp"
#include "qbal/quadrature_laws.hpp"
#include "qbal/srp_rates.hpp"
#include "qbal/units.hpp"
#include "support/random_orbits.hpp"
#include "support/shadow_axis.hpp"
#include "support/srp_term_scales.hpp"

namespace {

using qbal::Environment;
using qbal::Orbit;
using qbal::ShadowModel;
using qbal::units::two_pi;

constexpr double tolerance = 1e-9;

struct Case {
  Orbit orbit;
  double sun_longitude_rad;
  Environment env;
  bool grazing = false;
};

std::vector<Case> population() {
  const Environment env;
  std::mt19937_64 rng(0x5ad0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Case> cases;
  for (const Orbit& o : qbal::test_support::random_orbits(2500, 0x5ad1)) cases.push_back({o, two_pi * unit(rng), env});
  while (cases.size() < 3500) {
    const double e = 0.8 + 0.1 * unit(rng);
    const double perigee_m = env.earth_radius_m + 2e5 + 2.8e6 * unit(rng);
    const Orbit o = qbal::orbit_from_km_deg(perigee_m / (1.0 - e) / 1e3, e, 1.0 + 178.0 * unit(rng), 360.0 * unit(rng),
                                            360.0 * unit(rng));
    cases.push_back({o, two_pi * unit(rng), env});
  }
  while (cases.size() < 4000) {
    Case c{qbal::test_support::random_orbit(rng), two_pi * unit(rng), env, true};
    const double touch = qbal::test_support::closest_to_shadow_axis_m(
        c.orbit, qbal::perifocal_frame(c.orbit), qbal::sun_direction(c.sun_longitude_rad, env.obliquity_rad), 4000);
    if (touch >= c.orbit.a_m * (1.0 - c.orbit.e)) continue;  // the night side's closest point is the perigee
    c.env.earth_radius_m = touch;
    cases.push_back(c);
  }
  return cases;
}

TEST(ShadowVsQuadrature, AllFiveRatesAgreeOnFourThousandOrbits) {
  const auto cases = population();
  for (const ShadowModel model : {ShadowModel::cylindrical, ShadowModel::conical}) {
    double worst = 0.0, worst_fraction = 0.0, worst_grazing = 0.0, worst_high_e = 0.0;
    int fully_lit = 0, eclipsed = 0;
    for (const Case& c : cases) {
      const auto closed = qbal::secular_srp_element_rates(c.orbit, c.env, c.sun_longitude_rad, model);
      const auto numeric = qbal::quadrature_srp_element_rates(c.orbit, c.env, c.sun_longitude_rad, model);
      const double err = qbal::test_support::worst_scaled_difference(
          closed.rates, numeric.rates, qbal::test_support::srp_term_scales(c.orbit, c.env));
      worst = std::max(worst, err);
      if (c.grazing) worst_grazing = std::max(worst_grazing, err);
      if (c.orbit.e >= 0.8) worst_high_e = std::max(worst_high_e, err);
      worst_fraction = std::max(worst_fraction, std::abs(closed.shadow_fraction - numeric.shadow_fraction));
      (closed.shadow_fraction == 0.0 ? fully_lit : eclipsed) += 1;
    }
    std::printf("%s: %d eclipsed, %d fully lit; worst difference / term scale %.2e (grazing %.2e, e >= 0.8 %.2e), "
                "worst shadow-fraction difference %.2e\n",
                std::string(qbal::to_string(model)).c_str(), eclipsed, fully_lit, worst, worst_grazing, worst_high_e,
                worst_fraction);
    EXPECT_LT(worst, tolerance);
    EXPECT_LT(worst_fraction, tolerance);
    EXPECT_GT(fully_lit, 200);
    EXPECT_GT(eclipsed, 1000);
  }
}

}  // namespace

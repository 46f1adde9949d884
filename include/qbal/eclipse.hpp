#pragma once
// Where along an orbit the Earth's shadow switches SRP off, for a sun in a fixed direction S over
// one orbit (the sun moves about 0.07 deg of longitude during a LEO orbit).
//
// Shadow boundaries are located exactly, in eccentric anomaly E. With x = r.S and d^2 = |r|^2 - x^2
// (the squared distance from the shadow axis), both of which are trigonometric polynomials in E:
//   cylindrical: the boundary is d^2 - R_E^2 = 0, a trigonometric polynomial of degree 2 (four
//     roots at most: Danielson's quartic);
//   conical: the cone boundaries d = R_E cos(alpha) +- sqrt(|r|^2 - R_E^2) sin(alpha), alpha the
//     sun's apparent radius, are both roots of the degree-4 polynomial
//     (d^2 + R_E^2 - |r|^2 sin^2 alpha)^2 - 4 d^2 R_E^2 cos^2 alpha.
// Roots are bracketed by a certified search that cannot miss one (see eclipse.cpp: a bound on the
// second derivative proves an interval root-free, or it is split), then polished by safeguarded
// Newton iteration. Between consecutive roots (and the roots of x) the illumination is one of lit,
// penumbra and umbra, read at the arc's middle. Contacts shorter than about 1e-10 rad of E (an
// exact tangency: a grazing orbit) are counted as tangencies and carry no arc.
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <span>

#include "qbal/environment.hpp"
#include "qbal/orbit.hpp"
#include "qbal/shadow.hpp"

namespace qbal {

// The sun, for the conical model's penumbra: its mean distance (1 au) and radius (696000 km,
// the IAU nominal value). The apparent radius varies by +-1.7% over a year with the Earth's
// orbital eccentricity; the mean is used so that the shadow depends on the date only through the
// sun's direction, as the rest of the model does.
inline constexpr double sun_mean_distance_m = 1.495978707e11;
inline constexpr double sun_radius_m = 6.96e8;
// asin(R_sun / 1 au): 4.652e-3 rad (0.2666 deg).
double sun_apparent_radius_rad();

// Fraction of the solar disk seen from r_m (equatorial frame), the sun in the unit direction `sun`:
// 1 in sunlight, 0 in the umbra. none: 1. cylindrical: 0 where r.S < 0 and |r x S| < R_E, else 1.
// conical: 1 minus the part of the sun's disk (apparent radius sun_apparent_radius_rad()) that the
// Earth's disk (apparent radius asin(R_E / |r|)) covers, the two centres apart by the angle between
// -r and S (the sun's rays taken parallel, as in the cylindrical model). Requires |r| > R_E.
double sunlit_fraction(const Eigen::Vector3d& r_m, const Eigen::Vector3d& sun, double earth_radius_m,
                       ShadowModel model);

enum class Illumination { lit, penumbra, umbra };

// Which light reaches r_m, from the signed angles between the direction to the sun and the edge of
// the Earth's disk seen from r_m (apparent radius asin(R_E / |r|)), widened (outer) and narrowed
// (inner) by the sun's apparent radius: lit where the outer one is >= 0, umbra where the inner one
// is < 0. Both are continuous along a trajectory, so a change of the result brackets a crossing
// (the propagation referee locates its shadow boundaries this way). cylindrical: the sun's radius
// taken as 0, which is r.S < 0 and |r x S| < R_E.
Illumination illumination(const Eigen::Vector3d& r_m, const Eigen::Vector3d& sun, double earth_radius_m,
                          ShadowModel model);

// An arc of eccentric anomaly with one illumination (on a penumbra arc, sunlit_fraction varies).
struct LightArc {
  double begin_E_rad = 0.0;
  double end_E_rad = 0.0;
  Illumination light = Illumination::lit;
};

// Four umbra boundaries, four penumbra boundaries, two roots of r.S, and the arcs between them
// (with room for a short arc that round-off opens at a tangency).
inline constexpr std::size_t max_light_arcs = 16;

struct EclipseGeometry {
  std::array<LightArc, max_light_arcs> arc_storage{};
  std::size_t arc_count = 0;  // consecutive arcs covering one revolution: arcs().back().end = arcs()[0].begin + 2 pi
  int tangencies = 0;         // contacts of zero duration with a shadow boundary (grazing)
  // Fraction of the period with SRP off, by time (mean anomaly): 1 minus the time average of
  // sunlit_fraction. For cylindrical, the time spent in the umbra.
  double shadow_fraction = 0.0;

  std::span<const LightArc> arcs() const { return {arc_storage.data(), arc_count}; }
};

// The lit, penumbra and umbra arcs of `orbit` (its perifocal `frame`) for the sun direction `sun`.
// `none` gives one lit arc [0, 2 pi]. Does not validate the orbit; needs a perigee above
// env.earth_radius_m for the conical model.
EclipseGeometry locate_eclipse(const Orbit& orbit, const PerifocalFrame<double>& frame, const Eigen::Vector3d& sun,
                               const Environment& env, ShadowModel model);

// Position (m, equatorial frame) at eccentric anomaly E: a [(cos E - e) P + sqrt(1 - e^2) sin E Q].
Eigen::Vector3d position_at_eccentric_anomaly(const Orbit& orbit, const PerifocalFrame<double>& frame,
                                              double eccentric_anomaly_rad);

// Calls f(E, weight) at Gauss-Legendre nodes on a penumbra arc [lo, hi]: sum weight * g(E) is
// the integral of g over the arc. The nodes are mapped by E = lo + (hi - lo)(3 s^2 - 2 s^3), which
// makes the (distance to contact)^(3/2) behaviour of the lit fraction at both ends smooth in s.
template <class F>
void for_each_penumbra_node(double lo, double hi, F&& f);

}  // namespace qbal

#include "qbal/gauss_legendre.hpp"

template <class F>
void qbal::for_each_penumbra_node(double lo, double hi, F&& f) {
  for_each_gauss_node<32>(0.0, 1.0, 1, [&](double s, double w) {
    f(lo + (hi - lo) * s * s * (3.0 - 2.0 * s), w * (hi - lo) * 6.0 * s * (1.0 - s));
  });
}

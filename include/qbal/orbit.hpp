#pragma once
// Keplerian orbit elements (SI, radians) and their perifocal frame.
#include <Eigen/Core>
#include <cmath>

#include "qbal/environment.hpp"

namespace qbal {

// a: semi-major axis (m); e: eccentricity; i: inclination (rad); h: longitude of the ascending
// node (rad); g: argument of perigee (rad). Templated on the scalar so that the laws can be
// differentiated with Eigen's AutoDiff.
template <class T>
struct OrbitT {
  T a_m{};
  T e{};
  T i_rad{};
  T h_rad{};
  T g_rad{};
};
using Orbit = OrbitT<double>;

// Builds an orbit from the edge units (km, deg).
Orbit orbit_from_km_deg(double a_km, double e, double i_deg, double h_deg, double g_deg);

// Throws InputError (fields named in edge units: a_km, e, i_deg, h_deg, g_deg) for non-finite
// elements, a <= 0, e outside [0, 1), i outside [0, 180] deg, or a perigee radius a(1 - e)
// below env.earth_radius_m. e = 0 and i = 0 or 180 deg are valid: they are singular places of
// the balance and are reported as a ChargeStatus, not thrown.
void validate(const Orbit& orbit, const Environment& env);

// Unit vectors of the perifocal frame in the geocentric equatorial frame:
// p toward perigee, q along the velocity at perigee, w along the orbit normal.
template <class T>
struct PerifocalFrame {
  Eigen::Matrix<T, 3, 1> p, q, w;
};

// Sines and cosines of i, h and g, computed once: they make the frame and the secular laws.
template <class T>
struct OrbitAngles {
  T sin_i, cos_i, sin_h, cos_h, sin_g, cos_g;
};

template <class T>
OrbitAngles<T> orbit_angles(const OrbitT<T>& o) {
  using std::cos;
  using std::sin;
  return {sin(o.i_rad), cos(o.i_rad), sin(o.h_rad), cos(o.h_rad), sin(o.g_rad), cos(o.g_rad)};
}

template <class T>
PerifocalFrame<T> perifocal_frame(const OrbitAngles<T>& t) {
  const T &ch = t.cos_h, &sh = t.sin_h, &cg = t.cos_g, &sg = t.sin_g, &ci = t.cos_i, &si = t.sin_i;
  PerifocalFrame<T> f;
  f.p << cg * ch - sg * sh * ci, cg * sh + sg * ch * ci, sg * si;
  f.q << -sg * ch - cg * sh * ci, -sg * sh + cg * ch * ci, cg * si;
  f.w << sh * si, -ch * si, ci;
  return f;
}

template <class T>
PerifocalFrame<T> perifocal_frame(const OrbitT<T>& o) {
  return perifocal_frame(orbit_angles(o));
}

// Mean motion n = sqrt(mu / a^3) (rad/s).
template <class T>
T mean_motion(const T& a_m, double mu_m3_s2) {
  using std::sqrt;
  return sqrt(mu_m3_s2 / (a_m * a_m * a_m));
}

}  // namespace qbal

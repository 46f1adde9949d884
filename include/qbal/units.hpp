#pragma once
// Unit conversions at the edges. Inside the library everything is SI (m, s, rad, C/kg);
// km and degrees appear only where users read or type numbers.
#include <cmath>
#include <numbers>

namespace qbal::units {

inline constexpr double pi = std::numbers::pi;
inline constexpr double two_pi = 2.0 * std::numbers::pi;
inline constexpr double metres_per_km = 1000.0;

constexpr double deg_to_rad(double deg) { return deg * (pi / 180.0); }
constexpr double rad_to_deg(double rad) { return rad * (180.0 / pi); }
constexpr double km_to_m(double km) { return km * metres_per_km; }
constexpr double m_to_km(double m) { return m / metres_per_km; }

// `angle` moved by whole turns of `turn` (2 pi rad, or 360 deg) to lie within half a turn of
// `previous`: an angle sampled along a drift, continued past 0 and a full turn, reads as a line and
// not a saw.
inline double continued_angle(double angle, double previous, double turn = two_pi) {
  return angle - turn * std::round((angle - previous) / turn);
}

}  // namespace qbal::units

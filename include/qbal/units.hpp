#pragma once
// Unit conversions at the edges. Inside the library everything is SI (m, s, rad, C/kg);
// km and degrees appear only where users read or type numbers.
#include <numbers>

namespace qbal::units {

inline constexpr double pi = std::numbers::pi;
inline constexpr double two_pi = 2.0 * std::numbers::pi;
inline constexpr double metres_per_km = 1000.0;

constexpr double deg_to_rad(double deg) { return deg * (pi / 180.0); }
constexpr double rad_to_deg(double rad) { return rad * (180.0 / pi); }
constexpr double km_to_m(double km) { return km * metres_per_km; }
constexpr double m_to_km(double m) { return m / metres_per_km; }

}  // namespace qbal::units

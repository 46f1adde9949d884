#pragma once
// Physical constants and the spacecraft's SRP acceleration. Defaults are the paper's values
// (Mostafa et al. 2020, section 7); each is overridable. All fields are SI.
#include <string_view>

#include "qbal/units.hpp"

namespace qbal {

// Direction of the dipole moment m of the non-tilted, co-rotating field model.
// `earth`: m = -z, as for the real Earth (the field points north at the equator); the default.
// `paper`: m = +z, which is what the paper's eqs. (19) follow from; it flips the sign of every
// Lorentz rate and every balancing charge relative to `earth`.
enum class DipolePolarity { earth, paper };

std::string_view to_string(DipolePolarity polarity);
// Throws InputError naming `field` for anything but "earth" or "paper".
DipolePolarity parse_dipole_polarity(std::string_view text, std::string_view field = "dipole");

struct Environment {
  double mu_m3_s2 = 3.986e14;                                 // Earth's GM (paper: 398600 km^3/s^2)
  double dipole_T_m3 = 8.0e15;                                // B0 (paper: 8e6 T km^3)
  double earth_rotation_rad_s = units::pi / (12.0 * 3600.0);  // omega_E (paper: pi/12 rad/h)
  double obliquity_rad = units::deg_to_rad(23.439);           // epsilon
  double earth_radius_m = 6378137.0;                          // for perigee altitude
  double srp_accel_m_s2 = 9.2e-5;                             // R_c (paper's LEO case)
  DipolePolarity dipole = DipolePolarity::earth;

  // +1 for m = +z (paper), -1 for m = -z (earth).
  double dipole_sign() const { return dipole == DipolePolarity::paper ? 1.0 : -1.0; }
};

// R_c's domain, and what every front says of it.
inline constexpr double max_srp_accel_m_s2 = 1.0;
inline constexpr std::string_view srp_accel_allowed = "a number in [0, 1] (m/s^2)";

// Throws InputError for a non-finite or non-positive mu, B0, omega_E, Earth radius, an R_c
// outside [0, max_srp_accel_m_s2], or an obliquity outside [0, 90] deg.
void validate(const Environment& env);

}  // namespace qbal

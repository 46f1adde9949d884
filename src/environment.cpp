#include "qbal/environment.hpp"

#include <cmath>
#include <string>

#include "qbal/errors.hpp"

namespace qbal {

std::string_view to_string(DipolePolarity polarity) {
  return polarity == DipolePolarity::paper ? "paper" : "earth";
}

DipolePolarity parse_dipole_polarity(std::string_view text, std::string_view field) {
  if (text == "earth") return DipolePolarity::earth;
  if (text == "paper") return DipolePolarity::paper;
  throw InputError(std::string(field), std::string(text),
                   "\"earth\" (m = -z, the real Earth) or \"paper\" (m = +z, the paper's signs)");
}

namespace {
void require_positive(double value, const char* field, const char* unit) {
  if (!std::isfinite(value) || value <= 0.0)
    throw InputError(field, value, std::string("a finite number > 0 ") + unit);
}
}  // namespace

void validate(const Environment& env) {
  require_positive(env.mu_m3_s2, "mu", "(m^3/s^2)");
  require_positive(env.dipole_T_m3, "dipole strength B0", "(T m^3)");
  require_positive(env.earth_rotation_rad_s, "earth rotation rate", "(rad/s)");
  require_positive(env.earth_radius_m, "earth radius", "(m)");
  // A solar sail reaches about 1e-3 m/s^2; the cap keeps R_c / (Lorentz rate per q) finite.
  if (!std::isfinite(env.srp_accel_m_s2) || env.srp_accel_m_s2 < 0.0 || env.srp_accel_m_s2 > max_srp_accel_m_s2)
    throw InputError("srp acceleration R_c", env.srp_accel_m_s2, std::string(srp_accel_allowed));
  if (!std::isfinite(env.obliquity_rad) || env.obliquity_rad < 0.0 ||
      env.obliquity_rad > units::pi / 2)
    throw InputError("obliquity (deg)", units::rad_to_deg(env.obliquity_rad),
                     "a number in [0, 90] deg");
}

}  // namespace qbal

#pragma once
// What every law set returns: the orbit-averaged rates of the node h and the argument of
// perigee g, from SRP and from the Lorentz force per unit charge.
#include <cmath>

namespace qbal {

// A quantity that is linear in the direction of the sun, x(th) = c cos th + s sin th, where th
// is the sun's true longitude. SRP rates have this form because the SRP acceleration is
// -R_c S(th) with S = (cos th, cos eps sin th, sin eps sin th).
template <class T>
struct SunLinear {
  T cos_coeff{};
  T sin_coeff{};

  T at(double theta_rad) const { return cos_coeff * std::cos(theta_rad) + sin_coeff * std::sin(theta_rad); }
};

template <class T>
struct AveragedRatesT {
  SunLinear<T> srp_hdot;     // <dh/dt> from SRP, rad/s
  SunLinear<T> srp_gdot;     // <dg/dt> from SRP, rad/s
  T lorentz_hdot_per_q{};    // <dh/dt> from the Lorentz force per unit q, rad/s per C/kg
  T lorentz_gdot_per_q{};    // <dg/dt> from the Lorentz force per unit q, rad/s per C/kg
};
using AveragedRates = AveragedRatesT<double>;

}  // namespace qbal

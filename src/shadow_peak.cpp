#include "qbal/shadow_peak.hpp"

#include <cmath>

#include "qbal/eclipse.hpp"
#include "qbal/forces.hpp"
#include "qbal/lorentz_laws.hpp"
#include "qbal/srp_rates.hpp"

namespace qbal {

ShadowPeakCharges shadow_peak_charges(const Orbit& orbit, const Environment& env, const SunWindow& window,
                                      ShadowModel shadow) {
  const LorentzRatesPerCharge<double> lorentz = secular_lorentz_rates_per_charge(orbit, env);
  const double per_h = 1.0 / std::abs(lorentz.hdot), per_g = 1.0 / std::abs(lorentz.gdot);
  const auto frame = perifocal_frame(orbit);
  const auto charges = [&](double th) {
    const ElementRates r = secular_srp_element_rates(orbit, env, th, shadow).rates;
    return std::array<double, 2>{std::abs(r.h_rad_s) * per_h, std::abs(r.g_rad_s) * per_g};
  };
  // How many umbra and penumbra arcs the orbit has: the rates have a cusp where an arc opens or closes.
  const auto shape = [&](double th) {
    const EclipseGeometry g = locate_eclipse(orbit, frame, sun_direction(th, env.obliquity_rad), env, shadow);
    int code = 0;
    for (const LightArc& arc : g.arcs()) code += arc.light == Illumination::umbra ? 1 : arc.light == Illumination::penumbra ? 16 : 0;
    return code;
  };
  const auto peaks = window_peaks<2>(charges, shape, window);
  const auto at = [&](const WindowPeak& p) {
    return ShadowPeak{p.value, p.theta_rad, secular_srp_element_rates(orbit, env, p.theta_rad, shadow).shadow_fraction};
  };
  return {at(peaks[0]), at(peaks[1])};
}

}  // namespace qbal

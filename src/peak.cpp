#include "qbal/peak.hpp"

#include <algorithm>
#include <fmt/format.h>

#include "qbal/errors.hpp"

namespace qbal {

void validate(const SunWindow& w) {
  const auto shown = [&] {
    return fmt::format("[{}, {}]", units::rad_to_deg(w.lo_rad), units::rad_to_deg(w.hi_rad));
  };
  if (!std::isfinite(w.lo_rad) || !std::isfinite(w.hi_rad))
    throw InputError("sun_longitude_deg", shown(), "finite angles (deg)");
  if (w.lo_rad > w.hi_rad)
    throw InputError("sun_longitude_deg", shown(), "a window [lo, hi] with lo <= hi (deg)");
  if (w.hi_rad - w.lo_rad > units::two_pi * (1.0 + 1e-15))
    throw InputError("sun_longitude_deg", shown(), "a window of at most 360 deg");
}

double peak_magnitude(const SunLinear<double>& x, const SunWindow& w) {
  const double amplitude = std::hypot(x.cos_coeff, x.sin_coeff);
  if (w.hi_rad - w.lo_rad >= units::pi) return amplitude;
  // |x| reaches the amplitude at th = phi + k pi; is one of those inside [lo, hi]?
  const double phi = std::atan2(x.sin_coeff, x.cos_coeff);
  const double k = std::ceil((w.lo_rad - phi) / units::pi);
  if (phi + k * units::pi <= w.hi_rad) return amplitude;
  return std::max(std::abs(x.at(w.lo_rad)), std::abs(x.at(w.hi_rad)));
}

}  // namespace qbal

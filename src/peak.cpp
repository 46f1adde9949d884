#include "qbal/peak.hpp"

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

PreparedSunWindow prepare(const SunWindow& w) {
  const double length = w.hi_rad - w.lo_rad;
  PreparedSunWindow p;
  if (length >= units::pi) return p;
  p.span = length > units::pi / 2 ? PreparedSunWindow::Span::over_a_quarter
                                  : PreparedSunWindow::Span::a_quarter_or_less;
  p.cos_lo = std::cos(w.lo_rad);
  p.sin_lo = std::sin(w.lo_rad);
  p.cos_hi = std::cos(w.hi_rad);
  p.sin_hi = std::sin(w.hi_rad);
  return p;
}

}  // namespace qbal

#include "qbal/peak.hpp"

#include <cmath>
#include <fmt/format.h>

#include "qbal/errors.hpp"

namespace qbal {

namespace {
// Why [lo, hi] is no sun window, in a unit of which a full turn is `full_turn`; nullopt when it is one.
std::optional<std::string> sun_window_refusal(double lo, double hi, double full_turn) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return "finite angles (deg)";
  if (lo > hi) return "a window [lo, hi] with lo <= hi (deg)";
  if (hi - lo > full_turn * (1.0 + 1e-15)) return "a window of at most 360 deg";
  return std::nullopt;
}
}  // namespace

void validate(const SunWindow& w) {
  if (const auto why = sun_window_refusal(w.lo_rad, w.hi_rad, units::two_pi))
    throw InputError("sun_longitude_deg",
                     fmt::format("[{}, {}]", units::rad_to_deg(w.lo_rad), units::rad_to_deg(w.hi_rad)), *why);
}

std::optional<std::string> sun_window_refusal_deg(double lo_deg, double hi_deg) {
  return sun_window_refusal(lo_deg, hi_deg, 360.0);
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

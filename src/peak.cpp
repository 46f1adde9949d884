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

namespace {

// hypot guards against overflow and underflow at several times the cost of a square root; only
// sums of squares near the ends of the double range need it.
double amplitude(const SunLinear<double>& x) {
  const double sum = x.cos_coeff * x.cos_coeff + x.sin_coeff * x.sin_coeff;
  return sum > 1e-300 && sum < 1e300 ? std::sqrt(sum) : std::hypot(x.cos_coeff, x.sin_coeff);
}

// Whether x^2 strictly rises (or strictly falls) at a point where x = value and dx/dth = slope;
// signs, not the product, so that tiny rates cannot underflow to "flat".
bool rising(double value, double slope) { return (value > 0.0 && slope > 0.0) || (value < 0.0 && slope < 0.0); }
bool falling(double value, double slope) { return (value > 0.0 && slope < 0.0) || (value < 0.0 && slope > 0.0); }

}  // namespace

double peak_magnitude(const SunLinear<double>& x, const PreparedSunWindow& w) {
  if (w.span == PreparedSunWindow::Span::half_year_or_more) return amplitude(x);
  const double c = x.cos_coeff, s = x.sin_coeff;
  const double at_lo = c * w.cos_lo + s * w.sin_lo, slope_lo = s * w.cos_lo - c * w.sin_lo;
  const double at_hi = c * w.cos_hi + s * w.sin_hi, slope_hi = s * w.cos_hi - c * w.sin_hi;
  // Up to 90 deg (half a period of x^2) a maximum lies inside iff x^2 rises at lo and falls at hi.
  // Between 90 and 180 deg one lies inside unless the window sits in a single valley of x^2:
  // falling or flat at lo, rising or flat at hi. A maximum on an end is an end value.
  const bool holds_maximum = w.span == PreparedSunWindow::Span::a_quarter_or_less
                                 ? rising(at_lo, slope_lo) && falling(at_hi, slope_hi)
                                 : rising(at_lo, slope_lo) || falling(at_hi, slope_hi);
  return holds_maximum ? amplitude(x) : std::max(std::abs(at_lo), std::abs(at_hi));
}

}  // namespace qbal

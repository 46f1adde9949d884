#pragma once
// The balance: the charge per unit mass q that makes the Lorentz rate cancel the SRP rate,
// q = -<rate_SRP> / (<rate_Lorentz> / q), for the node (q_h) and the argument of perigee (q_g).
// A constant q balances one of the two, not both.
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>

#include "qbal/averaged_rates.hpp"
#include "qbal/orbit.hpp"
#include "qbal/peak.hpp"

namespace qbal {

enum class ChargeStatus {
  ok,
  circular_orbit,    // e < circular_eccentricity (e = 0 included): the argument of perigee is undefined and q_g is unbounded (~1/e)
  equatorial_orbit,  // i = 0 or 180 deg: the node is undefined and SRP's h and g rates are unbounded (~1/sin i)
  no_authority,      // the Lorentz rate per unit q vanishes: no charge can balance this element
  dependent_rates,   // a held set's rates per unit charge are linearly dependent here (charge_profile.hpp)
  uncertified,       // a charge profile's solve did not meet its certificate here (nearly dependent rates)
};

// A short token for machines ("ok", "circular_orbit", "equatorial_orbit", "no_authority", "dependent_rates").
std::string_view to_string(ChargeStatus status);
// A sentence for people, naming the element (or held set) concerned ("h", "g", "h,g").
std::string describe(ChargeStatus status, std::string_view element);

// A charge in C/kg, or the reason it cannot be defined. Never NaN.
struct Charge {
  std::optional<double> q_C_kg;
  ChargeStatus status = ChargeStatus::ok;
};

// Below this eccentricity an orbit counts as circular: g is undefined and q_g (~1/e) unbounded.
// It is a perigee 7 micrometres off a 7000 km circle; below it, down to the subnormal 5e-324, the
// laws' 1/e terms overflow (q_g would be inf or nan).
inline constexpr double circular_eccentricity = 1e-12;

// Where an orbit sits on a singular place of the balance (e < circular_eccentricity, sin i = 0).
struct SingularPlaces {
  bool circular = false;
  bool equatorial = false;
};
SingularPlaces singular_places(const Orbit& orbit);
// The same from e and sin i, for callers that have sin i already (batch_peak.hpp). sin i below
// 1e-15 is i = 0 or 180 deg up to the rounding of a degree-to-radian conversion.
inline SingularPlaces singular_places(double e, double sin_i) {
  return {e < circular_eccentricity, std::abs(sin_i) < 1e-15};
}

// |Lorentz rate per q| below this fraction of B0 / a^3 counts as no authority.
inline constexpr double no_authority_threshold = 1e-12;

// Charges of both balances at one sun longitude, with statuses; the orbit must be valid.
struct BalancingCharges {
  Charge q_h;
  Charge q_g;
};
BalancingCharges balancing_charges(const AveragedRates& rates, const Orbit& orbit, const Environment& env,
                                   double theta_rad);

// max over the window of |q_h| and |q_g|, raw: no status. Where a charge is unbounded (e = 0,
// i = 0 or 180 deg, no authority) the value is not finite: inf over a full year, and possibly NaN
// over a partial window (an infinite coefficient times a zero end cosine). Callers test
// std::isfinite, or use peak_balancing_charges for the statuses. The hot path for maps and solvers.
struct PeakCharges {
  double q_h;  // C/kg
  double q_g;  // C/kg
};
inline PeakCharges peak_charges(const AveragedRates& rates, const PreparedSunWindow& window) {
  return {peak_magnitude(rates.srp_hdot, window) / std::abs(rates.lorentz_hdot_per_q),
          peak_magnitude(rates.srp_gdot, window) / std::abs(rates.lorentz_gdot_per_q)};
}
inline PeakCharges peak_charges(const AveragedRates& rates, const SunWindow& window) {
  // The prepared path is branch-free for batches, so it also computes end values a full year
  // does not need; passed a constant full-year window, the compiler folds them away.
  const PreparedSunWindow prepared = prepare(window);
  if (prepared.span == PreparedSunWindow::Span::half_year_or_more) return peak_charges(rates, PreparedSunWindow{});
  return peak_charges(rates, prepared);
}

// Peaks with statuses (the same classification as balancing_charges).
struct PeakBalancingCharges {
  Charge q_h;
  Charge q_g;
  Charge q;  // the larger of the two; undefined when either is
};
PeakBalancingCharges peak_balancing_charges(const AveragedRates& rates, const Orbit& orbit,
                                            const Environment& env, const SunWindow& window);
// PeakBalancingCharges::q: the larger of q_h and q_g, or the status of the first undefined one.
inline Charge larger_charge(const Charge& q_h, const Charge& q_g) {
  if (!q_h.q_C_kg) return {std::nullopt, q_h.status};
  if (!q_g.q_C_kg) return {std::nullopt, q_g.status};
  return {std::max(*q_h.q_C_kg, *q_g.q_C_kg), ChargeStatus::ok};
}

}  // namespace qbal

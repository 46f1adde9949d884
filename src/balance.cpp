#include "qbal/balance.hpp"

#include <cmath>
#include <fmt/format.h>

#include "qbal/errors.hpp"

namespace qbal {

std::string_view to_string(ChargeStatus status) {
  switch (status) {
    case ChargeStatus::ok: return "ok";
    case ChargeStatus::circular_orbit: return "circular_orbit";
    case ChargeStatus::equatorial_orbit: return "equatorial_orbit";
    case ChargeStatus::no_authority: return "no_authority";
    case ChargeStatus::dependent_rates: return "dependent_rates";
    case ChargeStatus::uncertified: return "uncertified";
  }
  throw InternalError("unknown ChargeStatus value");
}

std::string describe(ChargeStatus status, std::string_view element) {
  switch (status) {
    case ChargeStatus::ok: return "defined";
    case ChargeStatus::circular_orbit:
      return fmt::format("unbounded: e < {} (circular), the argument of perigee is undefined and q_{} grows as 1/e",
                         circular_eccentricity, element);
    case ChargeStatus::equatorial_orbit:
      return fmt::format("undefined: i = 0 or 180 deg, the node is undefined and SRP drives {} as 1/sin i",
                         element);
    case ChargeStatus::no_authority:
      return fmt::format("unbalanceable: the Lorentz rate of {} per unit charge vanishes on this orbit", element);
    case ChargeStatus::dependent_rates:
      return fmt::format("unholdable: the Lorentz rates per unit charge of {} are linearly dependent on this orbit",
                         element);
    case ChargeStatus::uncertified:
      return fmt::format("uncertified: the history holding {} failed its certificate on this orbit (nearly dependent "
                         "rates)",
                         element);
  }
  throw InternalError("unknown ChargeStatus value");
}

// sin i below 1e-15 is i = 0 or 180 deg up to the rounding of a degree-to-radian conversion.
SingularPlaces singular_places(const Orbit& o) {
  return {o.e < circular_eccentricity, std::abs(std::sin(o.i_rad)) < 1e-15};
}

namespace {

// The status shared by the charge of one element at any date: singular places first, then authority.
ChargeStatus element_status(ChargeStatus structural, double lorentz_per_q, const Orbit& o, const Environment& env) {
  if (structural != ChargeStatus::ok) return structural;
  const double scale = env.dipole_T_m3 / (o.a_m * o.a_m * o.a_m);
  if (!(std::abs(lorentz_per_q) > no_authority_threshold * scale)) return ChargeStatus::no_authority;
  return ChargeStatus::ok;
}

Charge checked_charge(ChargeStatus status, double value, std::string_view what) {
  if (status != ChargeStatus::ok) return {std::nullopt, status};
  if (!std::isfinite(value))
    throw InternalError(fmt::format("{} is {} on a regular orbit; please report this input", what, value));
  return {value, ChargeStatus::ok};
}

struct Statuses {
  ChargeStatus h;
  ChargeStatus g;
};

Statuses statuses(const AveragedRates& rates, const Orbit& o, const Environment& env) {
  const SingularPlaces places = singular_places(o);
  const ChargeStatus h_structural = places.equatorial ? ChargeStatus::equatorial_orbit : ChargeStatus::ok;
  const ChargeStatus g_structural = places.equatorial ? ChargeStatus::equatorial_orbit
                                    : places.circular ? ChargeStatus::circular_orbit
                                                      : ChargeStatus::ok;
  return {element_status(h_structural, rates.lorentz_hdot_per_q, o, env),
          element_status(g_structural, rates.lorentz_gdot_per_q, o, env)};
}

}  // namespace

BalancingCharges balancing_charges(const AveragedRates& rates, const Orbit& o, const Environment& env,
                                   double theta_rad) {
  const Statuses s = statuses(rates, o, env);
  return {checked_charge(s.h, -rates.srp_hdot.at(theta_rad) / rates.lorentz_hdot_per_q, "q_h"),
          checked_charge(s.g, -rates.srp_gdot.at(theta_rad) / rates.lorentz_gdot_per_q, "q_g")};
}

PeakBalancingCharges peak_balancing_charges(const AveragedRates& rates, const Orbit& o, const Environment& env,
                                            const SunWindow& window) {
  const Statuses s = statuses(rates, o, env);
  const PeakCharges raw = peak_charges(rates, window);
  PeakBalancingCharges out;
  out.q_h = checked_charge(s.h, raw.q_h, "peak |q_h|");
  out.q_g = checked_charge(s.g, raw.q_g, "peak |q_g|");
  out.q = larger_charge(out.q_h, out.q_g);
  return out;
}

Charge larger_charge(const Charge& q_h, const Charge& q_g) {
  if (!q_h.q_C_kg) return {std::nullopt, q_h.status};
  if (!q_g.q_C_kg) return {std::nullopt, q_g.status};
  return {std::max(*q_h.q_C_kg, *q_g.q_C_kg), ChargeStatus::ok};
}

}  // namespace qbal

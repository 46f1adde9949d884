#include "qbal/evaluation.hpp"

#include <cmath>
#include <string>

#include "qbal/errors.hpp"
#include "qbal/problem.hpp"
#include "qbal/vanishing_drift.hpp"

namespace qbal {

namespace {
// Empty on a singular place (the charge statuses say which); a non-finite rate elsewhere is a bug.
std::optional<double> rate_or_empty(double value, bool singular, const char* what) {
  if (singular) return std::nullopt;
  if (!std::isfinite(value))
    throw InternalError(std::string(what) + " is not finite on a regular orbit; please report this input");
  return value;
}
}  // namespace

Evaluation evaluate(const EvaluationRequest& request) {
  validate(request.env);
  validate(request.orbit, request.env);
  validate(request.window);
  validate_q_max(request.q_max_C_kg);

  const AveragedRates rates = averaged_rates(request.law_set, request.orbit, request.env, request.quadrature);
  Evaluation out;
  out.request = request;
  out.at_lo = balancing_charges(rates, request.orbit, request.env, request.window.lo_rad);
  out.peak = peak_balancing_charges(rates, request.orbit, request.env, request.window);
  const SingularPlaces places = singular_places(request.orbit);
  const double lo = request.window.lo_rad;
  out.srp_hdot_rad_s = rate_or_empty(rates.srp_hdot.at(lo), places.equatorial, "SRP dh/dt");
  out.srp_gdot_rad_s = rate_or_empty(rates.srp_gdot.at(lo), places.equatorial || places.circular, "SRP dg/dt");
  // The Lorentz rates are empty where the element is, like the SRP ones: the closed forms stay
  // finite at i = 0, but the quadrature's Gauss equations divide by sin i and give NaN there.
  out.lorentz_hdot_rad_s_per_C_kg = rate_or_empty(rates.lorentz_hdot_per_q, places.equatorial, "Lorentz dh/dt");
  out.lorentz_gdot_rad_s_per_C_kg =
      rate_or_empty(rates.lorentz_gdot_per_q, places.equatorial || places.circular, "Lorentz dg/dt");
  out.feasible = out.peak.q.q_C_kg.has_value() && *out.peak.q.q_C_kg <= request.q_max_C_kg;
  // srp_charge_scale_C_kg of the larger single-element charge, from the rates at hand: they carry
  // the request's quadrature options, which that function, made for the objectives, does not take.
  out.srp_scale_C_kg = peak_balancing_charges(rates, request.orbit, request.env, SunWindow::full_year()).q.q_C_kg;
  out.srp_drift_vanishes = srp_drift_vanishes(out.peak.q.q_C_kg, out.srp_scale_C_kg);
  return out;
}

}  // namespace qbal

#pragma once
// One full evaluation of an orbit: validated input, the law set's rates, the balancing charges at
// the window's first date and their exact peaks over the window, with the reason wherever a
// value cannot be defined. This is what `qbal eval` prints.
#include <optional>

#include "qbal/balance.hpp"
#include "qbal/law_set.hpp"
#include "qbal/peak.hpp"

namespace qbal {

inline constexpr double technology_limit_C_kg = 0.03;  // Peck 2005, cited by the paper

struct EvaluationRequest {
  LawSet law_set = LawSet::secular;
  Orbit orbit;
  Environment env;
  SunWindow window;
  double q_max_C_kg = technology_limit_C_kg;
  QuadratureOptions quadrature;
};

struct Evaluation {
  EvaluationRequest request;
  // Rates at window.lo_rad; empty where the element is undefined (see `q_h` / `q_g` status).
  std::optional<double> srp_hdot_rad_s;
  std::optional<double> srp_gdot_rad_s;
  std::optional<double> lorentz_hdot_rad_s_per_C_kg;
  std::optional<double> lorentz_gdot_rad_s_per_C_kg;
  BalancingCharges at_lo;       // q_h, q_g at window.lo_rad
  PeakBalancingCharges peak;    // max |q| over the window
  bool feasible = false;        // peak.q defined and <= q_max
  // The SRP scale of peak.q (vanishing_drift.hpp): the larger of q_h and q_g peaked over a full
  // year, from the rates already at hand (srp_charge_scale_C_kg of larger_single_element_charge).
  std::optional<double> srp_scale_C_kg;
  // peak.q is a zero of the SRP drift (at most the scale's noise floor): the charge is zero, the
  // value shown rounding.
  bool srp_drift_vanishes = false;
};

// Validates everything (throws InputError naming the field) and evaluates.
Evaluation evaluate(const EvaluationRequest& request);

}  // namespace qbal

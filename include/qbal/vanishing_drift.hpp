#pragma once
// Where the SRP drift that a charge cancels vanishes. At one date the SRP rate of an element is a
// function of the sun's longitude with zeros, and at a zero the charge that cancels it is zero: a
// solver that minimizes over orbits at a single date finds such a zero, and the "least charge" it
// reports there (1e-11 C/kg, 1e-18 C/kg) is rounding and the solver's tolerance, not a charge.
// qbal judges a peak against the same charge's peak over a full year at the same orbit, and says
// so instead of reporting noise as an optimum; over a window of dates, the meaningful question,
// the drift does not vanish. An element whose drift vanishes at every date (h at h = 0 under the
// paper's laws) has no scale to judge against and is not flagged: its peak is its own scale.
#include <optional>
#include <string>
#include <string_view>

#include "qbal/environment.hpp"
#include "qbal/law_set.hpp"
#include "qbal/objective.hpp"
#include "qbal/orbit.hpp"
#include "qbal/shadow.hpp"

namespace qbal {

// A peak at most this fraction of its scale is a zero of the drift. Far above rounding (1e-16 of
// the scale) and the solvers' point tolerance (a relative step of 1e-8 moves a charge near a zero
// by about 1e-8 of the scale), and far below any charge that a window of dates asks for.
inline constexpr double srp_drift_vanishes_fraction = 1e-6;

// The SRP scale of an objective at an orbit (C/kg): the objective's own peak over a full year of
// sun longitudes (objective_peak over SunWindow::full_year()), the charge that SRP asks of this
// orbit at its worst date. Empty where the charge is undefined (a singular place, an unholdable set).
std::optional<double> srp_charge_scale_C_kg(const Objective& objective, LawSet law_set, ShadowModel shadow,
                                            const Orbit& orbit, const Environment& env);

// srp_drift_vanishes_fraction of the scale: at or below it a peak is a zero of the drift.
inline double srp_noise_floor_C_kg(double scale_C_kg) { return srp_drift_vanishes_fraction * scale_C_kg; }

// Whether `peak_C_kg` is a zero of the SRP drift: at most the noise floor of a positive
// `scale_C_kg`. False where either is undefined (a singular place is a status of its own, not a
// vanishing drift) and where the scale is 0 (no SRP drift at any date: R_c = 0, or h at h = 0
// under the paper's laws).
bool srp_drift_vanishes(const std::optional<double>& peak_C_kg, const std::optional<double>& scale_C_kg);

// How a window is named where the same message reaches problem files, batch rows, limits and
// Python alike (eval names its own flag, "--theta-deg LO:HI").
inline constexpr std::string_view window_in_any_front = "a range of sun longitude, not one";

// The sentence every output gives for a zero of the drift: the peak against the noise floor and
// the scale, C/kg, and why a window of dates is the question to ask. `window_spelling` is how the
// front names a window (window_in_any_front, or a front's own flag).
std::string describe_vanishing_drift(double peak_C_kg, double scale_C_kg, std::string_view window_spelling);

}  // namespace qbal

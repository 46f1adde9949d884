#pragma once
// From a Problem to what a solver sees (smooth_problem.hpp).
//
// The objective "peak charge" is a max over the sun window and over q_h / q_g, so it is not smooth.
// Two forms are built on one evaluation core (Formulation):
//  - EpigraphProblem, for gradient-based and local solvers: minimize s subject to
//    (charge_j / q_ref)^2 - s <= 0 for each peak candidate j, and the perigee constraint; at the
//    optimum s = (least peak / q_ref)^2. q_ref is the charge at the solver's start (at least
//    q_floor), so that s starts at 1 and every number the solver sees is O(1) whether charges
//    are 1e-7 or 1 C/kg.
//    Squares, not logs: a candidate's square is smooth where its rate crosses zero, where the log
//    of the charge is singular and its linearization sends steps across the zero and back (optima
//    at zero charge are common, e.g. with one sun date). s is bounded below by -1, not 0: on the
//    way to a zero charge the linearized constraints ask for s < 0, and a bound at 0 would make
//    every iterate there look equally good to the solver (s = 0), so it could not tell which
//    came closest.
//  - PenalizedPeakProblem, for global searches (most NLopt global algorithms take bounds only)
//    and for ranking start points: minimize max_j ln(charge_j) + W max(0, perigee margin),
//    nonsmooth but continuous; the log keeps decades of charge apart.
//
// Variables: the free elements only (fixed ones are constants), each scaled to [0, 1]; the
// epigraph adds s.
//
// Peak candidates. An SRP rate over the window is x(th) = A cos(th - phi). Its peak |x| is
//  - for a window of 180 deg or more: the amplitude A, one candidate (smooth);
//  - for a shorter window: the max of three candidates, each smooth on its own:
//      the value at the window's first longitude, the value at its last, and the "crest",
//      A^2 max(0, 1 - d^2) where d (rad) is the distance from the nearest crest phi + k pi to the
//      window (d = 0 inside it). Inside, the crest is the peak; outside, it is strictly below the
//      nearer end's value (cos^2 d > 1 - d^2), so no two candidates coincide and their max is the
//      exact peak everywhere. The crest candidate is C^1 (not C^2) where the crest leaves the
//      window, and has kinks only where it is far from active (at d = 1 rad and where d is
//      largest). A single date (lo == hi) has one candidate, the value at that date.
// A candidate's squared charge is v^2 / (L^2 + psi^2) for an SRP rate (or amplitude) v and a
// Lorentz rate per charge L, psi = delta B0 / a^3 with delta = no_authority_threshold: where the
// Lorentz rate vanishes (no control authority) the charge is "very large" (v a^3 / (delta B0)),
// never inf or NaN; where the authority is real psi changes it by less than 1e-20 relative. The
// log-charge of the penalized form is 0.5 ln(squared charge + q_floor^2), q_floor = 1e-12 C/kg, so
// that a zero charge is not -inf.
// At the singular places of the laws the formulation reads the laws at e = max(e, 1e-9) and with
// i kept 1e-9 rad away from 0 and 180 deg (derivative zero there): charges ~1e9 times their usual
// size, which no solver chooses unless forced to by the box; the final report uses the exact
// values (evaluation.hpp), which name the singular place instead.
//
// Gradients: exact for the secular and paper law sets (the laws are templated on the scalar and
// run on Eigen's AutoDiffScalar); central finite differences for the quadrature law set, which has
// no closed form (step 1e-5 of the unit box, one-sided second order at the box's faces; the node
// count is fixed for the whole box so that the rule does not change between nearby points).
//
// Not thread-safe: a Formulation caches its last point and counts law evaluations.
#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "qbal/problem.hpp"
#include "qbal/quadrature_laws.hpp"
#include "qbal/smooth_problem.hpp"

namespace qbal {

enum class BalancedElement {
  node,      // the constant charge q_h
  perigee,   // the constant charge q_g
  held_set,  // the objective's charge profile (objective.hpp): its peak over the window
};

enum class WindowPoint {
  amplitude,  // the window is 180 deg or longer: the peak is the amplitude
  window_lo,  // the value at the window's first longitude
  window_hi,  // the value at its last longitude
  crest,      // the amplitude, fading outside the window (see above)
  window_peak,  // a charge profile's peak over the window (charge_profile.hpp)
};

struct PeakCandidate {
  BalancedElement element = BalancedElement::perigee;
  WindowPoint where = WindowPoint::amplitude;
  // held_set: which of profile_window_parts, of how many, and that part's sun longitudes (so that
  // a Formulation reads its parts from its candidates instead of cutting the window again).
  std::size_t part = 0;
  std::size_t part_count = 0;
  SunWindow part_window{};
};
// e.g. "q_g amplitude", "q_h at window lo", "the charge profile's peak over sun longitudes 0 to
// 22.5 deg (part 1 of 4 of the window)", "the charge profile at the window's single date (sun
// longitude 30 deg)".
std::string describe(const PeakCandidate& candidate);
// The candidates whose max is the objective's exact peak (see above).
// An objective outside the balance laws (objective_on_balance_laws) is a charge profile's peak
// over the window: a max over th of t*(th), minimized where several local maxima in th tie, a kink
// no single smooth candidate can express. Its candidates are the peaks over equal parts of the
// window (of one half-turn without a shadow, where t* has period pi), each smooth where its
// maximum is unique; the epigraph then handles the ties, as it does for q_h against q_g. A
// window of a whole period starts its parts a golden-section fraction of a part past its first
// longitude (they may end past its last): a part ending where a symmetric orbit peaks (0, 45, 90,
// 135 deg) would give two candidates with one gradient at the optimum.
inline constexpr std::size_t profile_window_part_count = 4;
std::vector<SunWindow> profile_window_parts(const SunWindow& window, ShadowModel shadow);
std::vector<PeakCandidate> peak_candidates(const Objective& objective, ShadowModel shadow, const SunWindow& window);

inline constexpr double charge_floor_C_kg = 1e-12;
inline constexpr double eccentricity_floor = 1e-9;
inline constexpr double inclination_floor_rad = 1e-9;
// Weight of the perigee margin (relative perigee radius) in PenalizedPeakProblem, in e-folds of
// charge per unit of margin: a perigee 1 km too low costs as much as a charge 15% larger.
inline constexpr double perigee_penalty_weight = 1e3;
inline constexpr double finite_difference_step = 1e-5;
// The squared charge of a charge profile where it has no value (a status: no authority, dependent
// rates): (1e6 C/kg)^2, which no solver chooses unless the box leaves nothing else.
inline constexpr double unholdable_squared_charge_C2_kg2 = 1e12;

// A switched profile's peak is differentiated by the envelope theorem at its dual optimum and at
// the sun longitude of the peak (peak_charge_profiles_with_gradients; Danskin's theorem for the
// max over the window); a constant profile's by central differences.
enum class GradientSource { automatic_differentiation, central_differences, envelope_theorem };
std::string_view to_string(GradientSource source);

class Formulation {
 public:
  // Throws InputError for a problem that validate(const Problem&) refuses.
  explicit Formulation(const Problem& problem);

  const Problem& problem() const { return problem_; }
  std::size_t dimension() const { return free_.size(); }  // the free elements
  const std::vector<PeakCandidate>& candidates() const { return candidates_; }
  GradientSource gradient_source() const;
  // Whether the objective is a charge profile's window peak (one candidate), not the balance laws'.
  bool on_charge_profile() const { return candidates_.front().element == BalancedElement::held_set; }

  // All five elements (SI) at a point u of the unit box; u is clamped into [0, 1] first (interior
  // point solvers may step outside the box by their bound relaxation).
  std::array<double, element_count> elements_at(std::span<const double> u) const;
  std::vector<double> box_centre() const { return std::vector<double>(dimension(), 0.5); }

  // Squared charge ((C/kg)^2, see above) of every candidate at u; when jacobian is not empty,
  // also d/du as a row-major matrix (candidates x dimension).
  void squared_charges(std::span<const double> u, std::span<double> values, std::span<double> jacobian) const;
  // The same for candidate j alone; grad (if not empty) is its row.
  double squared_charge(std::size_t j, std::span<const double> u, std::span<double> grad) const;
  // The largest candidate's charge (C/kg): the objective's peak as the formulation sees it.
  double peak_charge(std::span<const double> u) const;
  // 1 - a(1 - e) / (R_E + perigee_altitude_min): <= 0 where the perigee limit holds.
  double perigee_margin(std::span<const double> u, std::span<double> grad) const;
  // max_j 0.5 ln(squared charge_j + q_floor^2) + perigee_penalty_weight max(0, perigee margin);
  // grad: of the active branch.
  double merit(std::span<const double> u, std::span<double> grad) const;

  // Evaluations of the law set so far (a finite-difference gradient counts each of its points).
  std::size_t law_evaluations() const { return law_evaluations_; }

 private:
  struct Cache {
    std::vector<double> u;
    std::vector<double> values;
    std::vector<double> jacobian;
    bool valid = false;
    bool has_jacobian = false;
  };
  // A charge profile's peaks over the window parts at u, at the orbit lifted above the surface
  // (lifted: whether it had to be), and, when asked, each peak's envelope gradient: nullopt where
  // it has none (a status other than ok, a lifted orbit, or one too near the domain's edge for
  // its differences).
  struct ProfilePeaks {
    Orbit orbit;
    bool lifted = false;
    std::vector<ChargeProfile> peaks;
    std::vector<std::optional<std::array<double, element_count>>> gradients;
  };
  enum class WithGradients : bool { no, yes };
  ProfilePeaks profile_peaks_at(std::span<const double> u, WithGradients with_gradients) const;
  void evaluate_at(std::span<const double> u, bool with_jacobian) const;
  void values_by_law_set(std::span<const double> u, std::span<double> values) const;
  void automatic_jacobian(std::span<const double> u) const;
  void finite_difference_jacobian(std::span<const double> u) const;
  void envelope_jacobian(std::span<const double> u) const;

  Problem problem_;
  std::vector<Element> free_;
  std::vector<PeakCandidate> candidates_;
  std::vector<SunWindow> profile_parts_;  // of the window, for a charge profile (candidate part j)
  double perigee_radius_min_m_ = 0.0;
  QuadratureOptions quadrature_;
  mutable Cache cache_;
  mutable std::size_t law_evaluations_ = 0;
};

// x = (u_1..u_n, s): minimize s s.t. (charge_j(u) / q_ref)^2 - s <= 0 for each candidate, and
// the perigee margin <= 0 (both relative, so one tolerance fits all).
class EpigraphProblem final : public SmoothProblem {
 public:
  // q_ref: the charge scale (C/kg), > 0; e.g. charge_scale_at(the start).
  EpigraphProblem(const Formulation& formulation, double q_ref_C_kg);
  // The objective's peak at u, at least q_floor: a q_ref that makes s start at 1 there.
  static double charge_scale_at(const Formulation& formulation, std::span<const double> u);

  // (u, s) with s the largest scaled squared charge at u, or 1 where that is smaller (a charge
  // below q_floor): a start that meets every peak constraint, from which a derivative-free
  // solver's first step in s (of the order of s) is not vanishingly small.
  std::vector<double> start_at(std::span<const double> u) const;

  std::size_t dimension() const override { return formulation_.dimension() + 1; }
  std::vector<double> lower_bounds() const override;
  std::vector<double> upper_bounds() const override;
  std::size_t inequality_count() const override { return formulation_.candidates().size() + 1; }
  std::string inequality_name(std::size_t j) const override;
  double objective(std::span<const double> x, std::span<double> grad) const override;
  double inequality(std::size_t j, std::span<const double> x, std::span<double> grad) const override;

 private:
  const Formulation& formulation_;
  double q_ref2_;  // q_ref^2, (C/kg)^2
};

// x = u: minimize Formulation::merit over the unit box, no inequality constraints.
class PenalizedPeakProblem final : public SmoothProblem {
 public:
  explicit PenalizedPeakProblem(const Formulation& formulation) : formulation_(formulation) {}

  std::size_t dimension() const override { return formulation_.dimension(); }
  std::vector<double> lower_bounds() const override { return std::vector<double>(dimension(), 0.0); }
  std::vector<double> upper_bounds() const override { return std::vector<double>(dimension(), 1.0); }
  std::size_t inequality_count() const override { return 0; }
  std::string inequality_name(std::size_t j) const override;
  double objective(std::span<const double> x, std::span<double> grad) const override {
    return formulation_.merit(x, grad);
  }
  double inequality(std::size_t j, std::span<const double> x, std::span<double> grad) const override;

 private:
  const Formulation& formulation_;
};

}  // namespace qbal

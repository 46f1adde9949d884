#pragma once
// The optimization pipelines: from a Problem (problem.hpp) to a Summary of the orbit in the box that
// needs the least peak charge, in the spirit of Ceres' Solver::Summary.
//
// Pipelines (Problem::solver.pipeline, or OptimizeOptions::pipeline):
//  - "auto": a seeded Sobol sample of the box (a random shift of the sequence) ranked by the exact
//    peak with the perigee penalty (Formulation::merit), the best well-separated starts polished by
//    LD_SLSQP on the epigraph form (formulation.hpp); Ipopt from the same starts if no SLSQP run is
//    usable. 4096 samples and 32 starts on the balance laws; 256 and 4 on a charge profile, whose
//    every evaluation is a convex solve per sun longitude.
//  - "ipopt": the same multi-start, polished by Ipopt.
//  - an NLopt local algorithm, LD_SLSQP or LN_COBYLA, or an augmented Lagrangian around LD_SLSQP
//    (AUGLAG, AUGLAG_EQ): the same multi-start with it. With the global ones below, these are all
//    the NLopt algorithms qbal offers (nlopt_algorithm_names()); parse_pipeline refuses others,
//    such as LD_MMA.
//  - an NLopt global algorithm (GN_DIRECT_L, GN_CRS2_LM, GN_ISRES, GN_MLSL_LDS, GN_AGS): the
//    global search on the penalized peak (bounds only, from the box centre), then LD_SLSQP from its
//    best point on the epigraph form.
//  - "GLOBAL+LOCAL", e.g. "GN_DIRECT_L+LN_COBYLA" or "GN_CRS2_LM+ipopt": the same with that polish.
// Every pipeline ends with the same re-check, with qbal's own tolerances, on the exact peak
// (qbal::evaluate at the reported orbit, not the epigraph variable) and a verification with the
// quadrature law set.
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "qbal/balance.hpp"
#include "qbal/formulation.hpp"
#include "qbal/law_set.hpp"
#include "qbal/problem.hpp"
#include "qbal/solver_result.hpp"

namespace qbal {

struct OptimizeOptions {
  std::optional<PipelinePlan> pipeline;  // overrides Problem::solver.pipeline
  std::optional<std::uint64_t> seed;    // overrides Problem::solver.seed
  // Called as each stage starts, with the stage in words and the seconds since optimize() began
  // (the CLI prints it on stderr once a run has lasted a second). Must not throw.
  std::function<void(std::string_view stage, double elapsed_s)> on_stage;
};

// The pipeline names (parse_pipeline, pipeline_names) are in problem.hpp.

// Relative tolerances of the final re-check.
// A point whose perigee is at most this fraction of the minimum perigee radius too low (0.7 m at
// LEO) is moved onto the limit (e, or else a, adjusted) and counts as meeting it. It is also
// Ipopt's constr_viol_tol in the polish: Ipopt meets its general constraints only through slacks,
// to within that tolerance, and the projection then puts the point on the limit exactly, so Ipopt
// need not iterate on to the 1e-10 that NLopt meets.
inline constexpr double perigee_tolerance = 1e-7;
// A constraint is active when its value lies within this fraction of its scale from its limit
// (scale: q_max for q_max, the minimum perigee radius for the perigee, the range's width for a
// bound), or beyond the limit.
inline constexpr double active_tolerance = 1e-6;

// What a constraint report limits: the peak charge, the perigee, or one end of a free element's range.
enum class ConstraintKind { q_max, perigee_altitude_min, element_min, element_max };

struct ConstraintReport {
  ConstraintKind kind = ConstraintKind::q_max;
  std::string name;            // "q_max", "perigee_altitude_min", "a_km_min", "a_km_max", ...
  std::string units;           // "C/kg", "km", "deg" or "" (e)
  std::optional<double> value; // at the reported orbit; empty when the objective is undefined there
  double limit = 0.0;
  bool active = false;         // binding: within active_tolerance of the limit, or beyond it
  bool satisfied = false;      // on the allowed side of the limit
  std::optional<Element> element;  // the element whose range it bounds (element_min, element_max)
};

// Summary::status of a usable result from the termination of the run that found it. A solver
// judges its own epigraph form, where an unmet bound s >= (charge / q_ref)^2 reads as infeasible;
// when the re-check at the orbit finds every constraint met, the run merely did not converge
// there: failure. Every other termination stands.
Termination usable_summary_status(Termination run_termination);

// The names of the active (binding) constraints among `constraints`, in their order: what holds an
// optimum where it is ("perigee_altitude_min", "e_max", ...).
std::vector<std::string> active_constraint_names(const std::vector<ConstraintReport>& constraints);
// Those names joined by `separator` (";" in CSV columns, ", " in text), or "none" where nothing binds.
std::string active_constraints_text(const std::vector<ConstraintReport>& constraints, std::string_view separator);

// The q_max entry of Summary::constraints for an objective peak (empty where undefined: then
// active and not satisfied); limits studies call it to judge one optimum at many q_max.
ConstraintReport charge_limit_report(const std::optional<double>& peak_C_kg, double q_max_C_kg);

// One solver run of the pipeline, in the order they ran.
struct RunReport {
  std::string stage;   // "global", "polish 3/8", ...
  std::string solver;  // as DriverResult::solver
  Termination termination = Termination::failure;
  bool usable = false;
  std::string message;
  std::size_t evaluations = 0;
  std::optional<double> objective_C_kg;  // the objective's peak at the run's point, as the formulation sees it
  bool meets_perigee = false;            // the run's point meets the perigee limit (perigee_tolerance)
};

struct Verification {
  LawSet law_set = LawSet::quadrature;
  std::optional<double> objective_C_kg;       // the objective re-evaluated with law_set
  std::optional<double> difference_C_kg;      // that - Summary::objective: meaningful where the optimum is near 0
  // |that - Summary::objective| / Summary::objective, where the objective is > 0 and not a zero of
  // the SRP drift (Summary::srp_drift_vanishes: there both values are noise, and difference_C_kg
  // against the noise floor is the comparison)
  std::optional<double> relative_difference;
  std::string skipped;  // why none ran (a charge profile is the same under every law set); empty when one did
};

// "ran", or "skipped" where no referee ran (Verification::skipped says why): every output names a
// verification's status in these words, so that an undefined relative_difference is explained.
inline std::string_view verification_status(const Verification& v) { return v.skipped.empty() ? "ran" : "skipped"; }

struct Summary {
  // How the run that gave the orbit ended; infeasible only when no usable orbit was found (the
  // perigee limit unmet, or the objective undefined), so a usable Summary is never "infeasible".
  Termination status = Termination::failure;
  bool usable = false;    // the orbit meets the perigee limit and its objective is defined: worth reporting
  bool feasible = false;  // usable, and the objective's peak is <= q_max
  std::string message;

  Orbit orbit;                                          // SI
  std::array<double, element_count> orbit_edge_units{}; // a_km, e, i_deg, h_deg, g_deg
  Objective objective;
  Charge objective_value;          // C/kg, or why it is undefined
  PeakBalancingCharges peaks;      // exact peaks of q_h, q_g and q over the window (qbal::evaluate)
  std::vector<ConstraintReport> constraints;
  // The objective's SRP scale (vanishing_drift.hpp), and whether the least charge is a zero of the SRP
  // drift: at a single date a solver can find an orbit where the drift it cancels vanishes, and
  // then the least charge is zero and objective_value is rounding and tolerance (the message says
  // so). Usable still: the orbit is real; a window of dates is the meaningful question.
  std::optional<double> srp_scale_C_kg;
  bool srp_drift_vanishes = false;

  std::string pipeline;
  std::uint64_t seed = 0;
  std::size_t evaluations = 0;     // law-set evaluations (rates of one orbit), re-check included
  GradientSource gradients = GradientSource::automatic_differentiation;  // what the local solvers were given
  double wall_time_s = 0.0;
  std::vector<RunReport> runs;
  Verification verification;
};

// How many polish runs reached the least peak reported: usable, meeting the perigee limit, and
// within run_agreement_tolerance of it on either side, relatively, or, at a zero of the SRP drift
// (Summary::srp_drift_vanishes), at or below the noise floor. Several polishes from separated
// starts meeting at one value are evidence of a global minimum; one alone is a solver's word.
inline constexpr double run_agreement_tolerance = 1e-6;
std::size_t runs_agreeing(const Summary& optimum);

// The optimum's objective peak when the optimum is worth reporting (Summary::usable), else empty.
inline std::optional<double> least_peak_C_kg(const Summary& optimum) {
  return optimum.usable ? optimum.objective_value.q_C_kg : std::nullopt;
}

// Throws InputError for a problem that validate() refuses, or an algorithm unsuitable for the
// problem (the driver's message says what would work). Solver failures are reported in the Summary.
Summary optimize(const Problem& problem, const OptimizeOptions& options = {});

}  // namespace qbal

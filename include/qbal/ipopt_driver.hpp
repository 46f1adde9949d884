#pragma once
// Runs Ipopt (interior point, coinor-libipopt 3.11) on a SmoothProblem through a TNLP adapter,
// with a limited-memory (L-BFGS) Hessian by default. Every ApplicationReturnStatus is translated to
// words. Callback exceptions are caught, Ipopt is told to stop (eval returns false), and the
// exception is rethrown after Ipopt returns. Each run builds its own IpoptApplication, reads no
// ipopt.opt file, and prints nothing at print_level 0. Bounds are not relaxed (bound_relax_factor 0)
// and an "acceptable" stop must meet constraint_tolerance too, so a converged point is feasible as
// asked rather than as relaxed by Ipopt.
#include <span>

#include "qbal/driver_support.hpp"
#include "qbal/smooth_problem.hpp"
#include "qbal/solver_result.hpp"

namespace qbal {

struct IpoptSettings {
  int max_iterations = 3000;
  double tolerance = 1e-10;            // Ipopt "tol"
  double constraint_tolerance = 1e-10; // Ipopt "constr_viol_tol"; also the largest violation of a usable result
  double max_cpu_time_s = 10.0;
  bool limited_memory_hessian = true;  // the only mode SmoothProblem supports (no second derivatives)
  int print_level = 0;                 // 0: silent
};

// An Ipopt::ApplicationReturnStatus (as an int) in words; unknown values are failures.
NativeStatus describe_ipopt_status(int status);

// Throws InputError for an x0 outside the box or invalid settings. DriverResult::evaluations counts
// the objective evaluations Ipopt asked for (values and gradients; not the driver's own at x).
DriverResult run_ipopt(const SmoothProblem& problem, std::span<const double> x0, const IpoptSettings& settings = {});

}  // namespace qbal

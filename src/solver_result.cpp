#include "qbal/solver_result.hpp"

#include "qbal/errors.hpp"

namespace qbal {

std::string_view to_string(Termination t) {
  switch (t) {
    case Termination::converged: return "converged";
    case Termination::roundoff_limited: return "roundoff_limited";
    case Termination::evaluation_limit: return "evaluation_limit";
    case Termination::time_limit: return "time_limit";
    case Termination::infeasible: return "infeasible";
    case Termination::invalid_problem: return "invalid_problem";
    case Termination::callback_error: return "callback_error";
    case Termination::failure: return "failure";
  }
  throw InternalError("unknown Termination value");
}

}  // namespace qbal

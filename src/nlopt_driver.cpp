#include "qbal/nlopt_driver.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <limits>
#include <new>
#include <nlopt.hpp>
#include <stdexcept>

#include "qbal/errors.hpp"

namespace qbal {
namespace {

enum class Scope { global, local, wrapper };

// How an algorithm treats the SmoothProblem's inequalities.
enum class Inequalities {
  native,     // takes them itself
  none,       // cannot take them: runs inside AUGLAG on a constrained problem
  penalized,  // AUGLAG: folds them into the augmented Lagrangian its subsidiary minimizes
  delegated,  // AUGLAG_EQ: penalizes only equalities and hands the inequalities to its subsidiary
};

constexpr std::size_t unlimited = std::numeric_limits<std::size_t>::max();

struct Algorithm {
  std::string_view name;
  nlopt::algorithm id;
  Scope scope;
  Inequalities inequalities;
  bool needs_local = false;  // MLSL: a local optimizer runs from each start point
  std::size_t max_dimension = unlimited;
  std::size_t max_inequalities = unlimited;
};

// NLopt 2.7.1 lets AGS take up to 10 variables and 10 constraints, but its Hilbert-curve evolvent
// loses precision above 5 variables (NLopt's documentation; later releases refuse n > 5), so qbal
// refuses AGS there rather than return a point that only looks global.
constexpr std::size_t ags_max_dimension = 5;
constexpr std::size_t ags_max_inequalities = 10;

constexpr std::array<Algorithm, 9> algorithms{{
    {"GN_DIRECT_L", nlopt::GN_DIRECT_L, Scope::global, Inequalities::none},
    {"GN_CRS2_LM", nlopt::GN_CRS2_LM, Scope::global, Inequalities::none},
    {"GN_ISRES", nlopt::GN_ISRES, Scope::global, Inequalities::native},
    {"GN_MLSL_LDS", nlopt::GN_MLSL_LDS, Scope::global, Inequalities::none, true},
    {"GN_AGS", nlopt::GN_AGS, Scope::global, Inequalities::native, false, ags_max_dimension, ags_max_inequalities},
    {"LD_SLSQP", nlopt::LD_SLSQP, Scope::local, Inequalities::native},
    {"LN_COBYLA", nlopt::LN_COBYLA, Scope::local, Inequalities::native},
    {"AUGLAG", nlopt::AUGLAG, Scope::wrapper, Inequalities::penalized},
    {"AUGLAG_EQ", nlopt::AUGLAG_EQ, Scope::wrapper, Inequalities::delegated},
}};

constexpr const Algorithm* lookup(std::string_view name) {
  for (const Algorithm& a : algorithms) {
    if (a.name == name) return &a;
  }
  return nullptr;
}

// Dereferencing a failed lookup is no constant expression, so a typo here stops the build.
constexpr const Algorithm& auglag = *lookup("AUGLAG");
// MLSL's local optimizer and AUGLAG's subsidiary when NloptSettings::local_algorithm is empty: the
// problem always offers gradients, and SLSQP is the most robust gradient-based local here.
constexpr const Algorithm& default_local = *lookup("LD_SLSQP");

std::string names_where(bool (*keep)(const Algorithm&)) {
  std::vector<std::string_view> names;
  for (const Algorithm& a : algorithms) {
    if (keep(a)) names.push_back(a.name);
  }
  return fmt::format("{}", fmt::join(names, ", "));
}
bool any(const Algorithm&) { return true; }
bool is_local(const Algorithm& a) { return a.scope == Scope::local; }
bool is_global(const Algorithm& a) { return a.scope == Scope::global; }
bool not_wrapper(const Algorithm& a) { return a.scope != Scope::wrapper; }
bool takes_subsidiary(const Algorithm& a) { return a.needs_local || a.scope == Scope::wrapper; }
bool takes_inequalities(const Algorithm& a) { return a.inequalities == Inequalities::native; }

const Algorithm& find_algorithm(std::string_view field, std::string_view name) {
  if (const Algorithm* a = lookup(name)) return *a;
  throw InputError(std::string(field), std::string(name), "one of the NLopt algorithms " + names_where(any));
}

// The algorithms NLopt runs, outermost first; each one's subsidiary (AUGLAG's subproblem solver,
// MLSL's local optimizer) is the next.
using Chain = std::vector<const Algorithm*>;

std::string chain_label(const Chain& chain) {
  std::string label;
  for (const Algorithm* a : chain) label += std::string(a->name) + "(";
  label.pop_back();
  label.append(chain.size() - 1, ')');
  return label;
}

Chain plan_chain(const NloptSettings& settings, std::size_t inequality_count) {
  const Algorithm& requested = find_algorithm("algorithm", settings.algorithm);
  const bool has_local = !settings.local_algorithm.empty();
  const Algorithm& local = has_local ? find_algorithm("local_algorithm", settings.local_algorithm) : default_local;
  Chain chain{&requested};

  if (requested.scope == Scope::wrapper) {
    if (local.scope == Scope::wrapper) {
      throw InputError("local_algorithm", std::string(local.name),
                       fmt::format("{} needs a subsidiary that is not itself an augmented Lagrangian: one of {}",
                                   requested.name, names_where(not_wrapper)));
    }
    if (requested.inequalities == Inequalities::delegated && inequality_count > 0 && !takes_inequalities(local)) {
      throw InputError("local_algorithm", std::string(local.name),
                       fmt::format("{} penalizes only equality constraints, so with {} inequalities its "
                                   "subsidiary must take them itself: one of {}; or use AUGLAG",
                                   requested.name, inequality_count, names_where(takes_inequalities)));
    }
    chain.push_back(&local);
    if (local.needs_local) chain.push_back(&default_local);
  } else if (requested.needs_local) {
    if (local.scope != Scope::local) {
      throw InputError("local_algorithm", std::string(local.name),
                       fmt::format("{} runs a local optimizer from each start point: one of {}", requested.name,
                                   names_where(is_local)));
    }
    chain.push_back(&local);
  } else if (has_local) {
    throw InputError("local_algorithm", settings.local_algorithm,
                     fmt::format("{} takes no local optimizer (only {} do): leave it empty", requested.name,
                                 names_where(takes_subsidiary)));
  }

  if (inequality_count > 0 && requested.inequalities == Inequalities::none) chain.insert(chain.begin(), &auglag);
  return chain;
}

// The algorithm that receives the inequalities itself (for AUGLAG that is AUGLAG).
const Algorithm& inequality_receiver(const Chain& chain) {
  return chain.front()->inequalities == Inequalities::delegated ? *chain[1] : *chain.front();
}

void check_capabilities(const Chain& chain, const Box& box, std::size_t dimension, std::size_t inequality_count) {
  for (const Algorithm* a : chain) {
    for (std::size_t i = 0; i < dimension && a->scope == Scope::global; ++i) {
      if (!std::isfinite(box.lower[i]) || !std::isfinite(box.upper[i])) {
        throw InputError(fmt::format("bounds[{}]", i), fmt::format("[{}, {}]", box.lower[i], box.upper[i]),
                         fmt::format("{} is a global algorithm and searches a finite box: give finite bounds, "
                                     "or use a local algorithm ({})",
                                     a->name, names_where(is_local)));
      }
    }
    if (dimension > a->max_dimension) {
      throw InputError("problem dimension", std::to_string(dimension),
                       fmt::format("{} handles at most {} variables; use another global algorithm ({})", a->name,
                                   a->max_dimension, names_where(is_global)));
    }
  }
  const Algorithm& receiver = inequality_receiver(chain);
  if (inequality_count > receiver.max_inequalities) {
    throw InputError("inequality count", std::to_string(inequality_count),
                     fmt::format("{} takes at most {} inequality constraints; use GN_ISRES, or wrap a global "
                                 "algorithm in AUGLAG",
                                 receiver.name, receiver.max_inequalities));
  }
}

void check_settings(const NloptSettings& settings) {
  if (settings.max_evaluations == 0 || settings.max_evaluations > static_cast<std::size_t>(INT_MAX)) {
    throw InputError("max_evaluations", std::to_string(settings.max_evaluations),
                     fmt::format("an evaluation budget from 1 to {}", INT_MAX));
  }
  if (settings.subproblem_evaluations > settings.max_evaluations) {
    throw InputError("subproblem_evaluations", std::to_string(settings.subproblem_evaluations),
                     "at most max_evaluations (0: max_evaluations / 10)");
  }
  require_positive("max_time_s", settings.max_time_s);
  require_non_negative("xtol_rel", settings.xtol_rel);
  require_non_negative("ftol_rel", settings.ftol_rel);
  require_non_negative("constraint_tolerance", settings.constraint_tolerance);
}

int subproblem_budget(const NloptSettings& settings) {
  if (settings.subproblem_evaluations > 0) return static_cast<int>(settings.subproblem_evaluations);
  return static_cast<int>(std::max<std::size_t>(1, settings.max_evaluations / 10));
}

struct Evaluation {
  const SmoothProblem& problem;
  CallbackGuard guard;
  std::size_t objective_evaluations = 0;
};

struct InequalityEvaluation {
  Evaluation* evaluation;
  std::size_t index;
};

std::span<double> gradient_span(double* grad, unsigned n) {
  return grad == nullptr ? std::span<double>{} : std::span<double>(grad, n);
}

// nlopt::forced_stop is NLopt's own way out of a callback: its C++ wrapper catches it and stops the
// run, so no exception crosses NLopt's C code. The user's exception waits in the guard.
double objective_callback(unsigned n, const double* x, double* grad, void* data) {
  auto& evaluation = *static_cast<Evaluation*>(data);
  double value = 0.0;
  const bool ok = evaluation.guard.run([&] {
    ++evaluation.objective_evaluations;
    value = evaluation.problem.objective(std::span<const double>(x, n), gradient_span(grad, n));
  });
  if (!ok) throw nlopt::forced_stop();
  return value;
}

double inequality_callback(unsigned n, const double* x, double* grad, void* data) {
  auto& inequality = *static_cast<InequalityEvaluation*>(data);
  Evaluation& evaluation = *inequality.evaluation;
  double value = 0.0;
  const bool ok = evaluation.guard.run([&] {
    value = evaluation.problem.inequality(inequality.index, std::span<const double>(x, n), gradient_span(grad, n));
  });
  if (!ok) throw nlopt::forced_stop();
  return value;
}

// Builds the NLopt optimizer for chain[level..]: set_local_optimizer copies each subsidiary into
// its parent, so subsidiaries are built first and handed over by value.
nlopt::opt build_optimizer(const Chain& chain, std::size_t level, unsigned n, std::size_t inequality_count,
                              const NloptSettings& settings) {
  const Algorithm& algorithm = *chain[level];
  nlopt::opt opt(algorithm.id, n);
  opt.set_xtol_rel(settings.xtol_rel);
  opt.set_ftol_rel(settings.ftol_rel);
  if (level + 1 < chain.size()) {
    opt.set_local_optimizer(build_optimizer(chain, level + 1, n, inequality_count, settings));
  }
  // A global subsidiary does not stop by itself, and AUGLAG needs several subproblems to update its
  // multipliers; without inequalities there is only one subproblem, and it gets the whole budget.
  const bool penalized_parent = level > 0 && chain[level - 1]->inequalities == Inequalities::penalized;
  if (penalized_parent && algorithm.scope == Scope::global && inequality_count > 0) {
    opt.set_maxeval(subproblem_budget(settings));
  }
  return opt;
}

}  // namespace

std::vector<std::string> nlopt_algorithm_names() {
  std::vector<std::string> names;
  for (const Algorithm& a : algorithms) names.emplace_back(a.name);
  return names;
}

bool is_nlopt_algorithm(std::string_view name) { return lookup(name) != nullptr; }

bool is_global_nlopt_algorithm(std::string_view name) {
  const Algorithm* a = lookup(name);
  return a != nullptr && is_global(*a);
}

NativeStatus describe_nlopt_result(int code) {
  switch (code) {
    case nlopt::SUCCESS: return {Termination::converged, "NLopt reported success"};
    case nlopt::STOPVAL_REACHED: return {Termination::converged, "the objective reached the stop value"};
    case nlopt::FTOL_REACHED:
      return {Termination::converged, "the objective changed by less than ftol_rel between iterations"};
    case nlopt::XTOL_REACHED:
      return {Termination::converged, "the point moved by less than xtol_rel between iterations"};
    case nlopt::MAXEVAL_REACHED:
      return {Termination::evaluation_limit, "stopped after the maximum number of evaluations"};
    case nlopt::MAXTIME_REACHED: return {Termination::time_limit, "stopped after the maximum run time (so the point depends on the machine's speed and load: the same seed may not reproduce it)"};
    case nlopt::FAILURE: return {Termination::failure, "NLopt failed (generic failure)"};
    case nlopt::INVALID_ARGS:
      return {Termination::invalid_problem, "NLopt refused the arguments (bounds, constraints or settings)"};
    case nlopt::OUT_OF_MEMORY: return {Termination::failure, "NLopt ran out of memory"};
    case nlopt::ROUNDOFF_LIMITED:
      return {Termination::roundoff_limited, "rounding errors stopped further progress; the best point may be usable"};
    case nlopt::FORCED_STOP: return {Termination::callback_error, "the run was stopped because a callback failed"};
    default: return {Termination::failure, fmt::format("unknown NLopt result code {}", code)};
  }
}

DriverResult run_nlopt(const SmoothProblem& problem, std::span<const double> x0, const NloptSettings& settings) {
  check_settings(settings);
  const Box box = checked_box(problem, x0);
  const std::size_t dimension = problem.dimension();
  const std::size_t inequality_count = problem.inequality_count();
  const Chain chain = plan_chain(settings, inequality_count);
  check_capabilities(chain, box, dimension, inequality_count);

  const auto n = static_cast<unsigned>(dimension);
  nlopt::opt opt = build_optimizer(chain, 0, n, inequality_count, settings);
  opt.set_lower_bounds(box.lower);
  opt.set_upper_bounds(box.upper);
  opt.set_maxeval(static_cast<int>(settings.max_evaluations));
  opt.set_maxtime(settings.max_time_s);

  // The callbacks keep pointers into these: they live until optimize() returns, and the objective
  // is set on `opt` where it stays (nlopt::opt remembers its own address for force_stop).
  Evaluation evaluation{problem, {}, 0};
  std::vector<InequalityEvaluation> inequalities;
  inequalities.reserve(inequality_count);
  opt.set_min_objective(objective_callback, &evaluation);
  for (std::size_t j = 0; j < inequality_count; ++j) {
    inequalities.push_back({&evaluation, j});
    opt.add_inequality_constraint(inequality_callback, &inequalities.back(), settings.constraint_tolerance);
  }

  nlopt::srand(static_cast<unsigned long>(settings.seed));
  std::vector<double> x(x0.begin(), x0.end());
  double best = 0.0;
  int code = nlopt::FAILURE;
  // NLopt's C++ API turns some results into exceptions; x and best still hold its best point.
  try {
    code = opt.optimize(x, best);
  } catch (const nlopt::roundoff_limited&) {
    code = nlopt::ROUNDOFF_LIMITED;
  } catch (const nlopt::forced_stop&) {
    code = nlopt::FORCED_STOP;
  } catch (const std::bad_alloc&) {
    code = nlopt::OUT_OF_MEMORY;
  } catch (const std::invalid_argument&) {
    code = nlopt::INVALID_ARGS;
  } catch (const std::runtime_error&) {
    code = nlopt::FAILURE;
  }
  evaluation.guard.rethrow_if_failed();

  NativeStatus status = describe_nlopt_result(code);
  DriverResult result;
  result.x = std::move(x);
  result.termination = status.termination;
  result.solver = chain_label(chain);
  result.native_code = code;
  const char* detail = code < 0 ? opt.get_errmsg() : nullptr;  // NLopt's own reason, for some failures
  result.message = detail == nullptr ? std::move(status.message) : fmt::format("{} ({})", status.message, detail);
  result.evaluations = evaluation.objective_evaluations;
  assess_returned_point(problem, box, settings.constraint_tolerance, result);
  return result;
}

}  // namespace qbal

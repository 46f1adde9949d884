#include "qbal/law_set.hpp"

#include <string>

#include "qbal/errors.hpp"
#include "qbal/paper_laws.hpp"

namespace qbal {

std::string_view to_string(LawSet law_set) {
  switch (law_set) {
    case LawSet::secular: return "secular";
    case LawSet::paper: return "paper";
    case LawSet::quadrature: return "quadrature";
  }
  throw InternalError("unknown LawSet value");
}

LawSet parse_law_set(std::string_view text, std::string_view field) {
  if (text == "secular") return LawSet::secular;
  if (text == "paper") return LawSet::paper;
  if (text == "quadrature") return LawSet::quadrature;
  throw InputError(std::string(field), std::string(text),
                   "\"secular\" (time averages, the default), \"paper\" (the printed equations) or "
                   "\"quadrature\" (numerical averages of the actual forces)");
}

AveragedRates averaged_rates(LawSet law_set, const Orbit& orbit, const Environment& env,
                             const QuadratureOptions& quadrature) {
  switch (law_set) {
    case LawSet::secular: return secular_rates(orbit, env);
    case LawSet::paper: return paper_rates(orbit, env);
    case LawSet::quadrature: return quadrature_rates(orbit, env, quadrature);
  }
  throw InternalError("unknown LawSet value");
}

}  // namespace qbal

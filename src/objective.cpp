#include "qbal/objective.hpp"

#include <algorithm>
#include <array>
#include <optional>
#include <fmt/format.h>

#include "qbal/errors.hpp"
#include "qbal/shadow_evaluation.hpp"

namespace qbal {

namespace {

bool holds_energy_momentum_triple(const HeldSet& held) {
  return held.contains(Element::a) && held.contains(Element::e) && held.contains(Element::i);
}

std::string held_words(const HeldSet& held) {
  const std::vector<Element> elements = held.elements();
  std::string out;
  for (std::size_t k = 0; k < elements.size(); ++k) {
    if (k > 0) out += k + 1 == elements.size() ? " and " : ", ";
    out += element_info(elements[k]).symbol;
  }
  return out;
}

// Why `objective` cannot hold what it holds, in the words of `spelling` (an objective key, or the
// problem file's hold and charge); nullopt when it can.
std::optional<std::string> held_set_refusal(const Objective& objective, ObjectiveSpelling spelling) {
  if (objective.larger_single_element_charge) return std::nullopt;
  constexpr ChargeFamilyWords key_words{"after \"constant:\"", "\"switched:SET\""};
  if (auto why = charge_family_refusal(objective.hold, objective.charge,
                                       spelling == ObjectiveSpelling::key ? key_words : problem_file_charge_words))
    return why;
  if (holds_energy_momentum_triple(objective.hold))
    return "a set without all of a, e and i: the co-rotating field conserves E - omega_E L_z for any charge "
           "history, so their Lorentz rates are linearly dependent";
  return std::nullopt;
}

std::string spelled(const Objective& objective, ObjectiveSpelling spelling) {
  if (spelling == ObjectiveSpelling::key) return fmt::format("\"{}\"", objective_key(objective));
  if (objective.larger_single_element_charge) return fmt::format("minimize = \"{}\"", larger_single_element_charge_key);
  std::string symbols;
  for (const Element x : objective.hold.elements())
    symbols += fmt::format("{}\"{}\"", symbols.empty() ? "" : ", ", element_info(x).symbol);
  return fmt::format("hold = [{}] with charge = \"{}\"", symbols, to_string(objective.charge));
}

}  // namespace

std::optional<std::string> former_objective_name(std::string_view text, ObjectiveSpelling spelling) {
  struct Former {
    std::string_view name;
    Objective now;
  };
  const std::array<Former, 3> formers{{{"peak_q", Objective::larger_single_element()},
                                       {"peak_q_h", Objective::constant(Element::h)},
                                       {"peak_q_g", Objective::constant(Element::g)}}};
  const auto former = std::find_if(formers.begin(), formers.end(), [&](const Former& f) { return f.name == text; });
  if (former == formers.end()) return std::nullopt;
  const std::string now = fmt::format("{}, its new {}", spelled(former->now, spelling),
                                      spelling == ObjectiveSpelling::key ? "name" : "form");
  if (!former->now.larger_single_element_charge) return now;
  // peak_q was read as if one charge held both; say which history does.
  return fmt::format("{}: no single charge holds h and g at once ({}, the default, is the history that does)", now,
                     spelled(Objective{}, spelling));
}

std::string objective_key(const Objective& objective) {
  if (objective.larger_single_element_charge) return std::string(larger_single_element_charge_key);
  // '+' between the elements: the key is a field of comma-separated files (batch cases and results).
  return fmt::format("{}:{}", to_string(objective.charge), objective.hold.to_string('+'));
}

std::string objective_keys_allowed() {
  return fmt::format(
      "\"switched:SET\" (the least-peak switched history holding SET, which joins its elements with '+' "
      "and no spaces, e.g. switched:h+g), \"constant:X\" (one "
      "constant charge holding element X, e.g. constant:h) or \"{}\" (the larger of the constant q_h and q_g, for "
      "comparison only: no single charge holds both)",
      larger_single_element_charge_key);
}

Objective parse_objective(std::string_view text, std::string_view field) {
  const std::string name(field);
  if (text == larger_single_element_charge_key) return Objective::larger_single_element();
  if (const auto former = former_objective_name(text, ObjectiveSpelling::key))
    throw InputError(name, std::string(text), *former);
  const std::size_t colon = text.find(':');
  if (colon == std::string_view::npos) throw InputError(name, std::string(text), objective_keys_allowed());
  Objective out;
  try {
    out.charge = parse_charge_family(text.substr(0, colon), field);
  } catch (const InputError&) {
    throw InputError(name, std::string(text), objective_keys_allowed());
  }
  try {
    out.hold = parse_held_set(text.substr(colon + 1), '+', field, objective_keys_allowed());
  } catch (const InputError& e) {
    throw InputError(name, std::string(text), e.allowed());  // the whole key as typed, not only its SET
  }
  if (const auto why = held_set_refusal(out, ObjectiveSpelling::key)) throw InputError(name, std::string(text), *why);
  return out;
}

std::string describe(const Objective& objective) {
  if (objective.larger_single_element_charge)
    return "the larger of the constant charges q_h and q_g, each holding one element while the other drifts "
           "(for comparison: no single charge holds both)";
  return fmt::format("the peak of the {} charge holding {}", to_string(objective.charge),
                     held_words(objective.hold));
}

std::string objective_charge_symbol(const Objective& objective) {
  if (objective.larger_single_element_charge) return "max(q_h, q_g)";
  if (objective.charge == ChargeFamily::constant) return fmt::format("q_{}", objective.hold.to_string());
  return fmt::format("q (switched {})", objective.hold.to_string());
}

void validate(const Objective& objective, LawSet law_set, ShadowModel shadow) {
  if (objective.larger_single_element_charge && shadow != ShadowModel::none)
    throw InputError("shadow", std::string(to_string(shadow)),
                     fmt::format("\"none\" with minimize \"{}\", the balance laws' comparison (with a shadow, "
                                 "compare hold = [\"h\"] and [\"g\"] with charge = \"constant\")",
                                 larger_single_element_charge_key));
  if (const auto why = held_set_refusal(objective, ObjectiveSpelling::problem_file))
    throw InputError("hold", objective.hold.to_string(), *why);
  if (law_set == LawSet::paper && !objective_on_balance_laws(objective, shadow))
    throw InputError("model", "paper",
                     fmt::format("the secular or quadrature law set for {} with shadow {}: the paper law set prints "
                                 "the constant charges of h and g only, without a shadow (with it, minimize "
                                 "\"{}\", or hold one of h, g with a constant charge)",
                                 objective_key(objective), to_string(shadow), larger_single_element_charge_key));
}

namespace {

// A constant charge holding h or g alone: the balance laws' q_h or q_g, with or without a shadow.
bool constant_node_or_perigee(const Objective& objective) {
  return objective.charge == ChargeFamily::constant &&
         (objective.hold == HeldSet{Element::h} || objective.hold == HeldSet{Element::g});
}

}  // namespace

bool objective_on_balance_laws(const Objective& objective, ShadowModel shadow) {
  if (shadow != ShadowModel::none) return false;
  return objective.larger_single_element_charge || constant_node_or_perigee(objective);
}

const Charge& objective_charge(const PeakBalancingCharges& peaks, const Objective& objective) {
  if (objective.larger_single_element_charge) return peaks.q;
  if (objective.charge == ChargeFamily::constant && objective.hold == HeldSet{Element::h}) return peaks.q_h;
  if (objective.charge == ChargeFamily::constant && objective.hold == HeldSet{Element::g}) return peaks.q_g;
  throw InternalError(fmt::format("objective {} is not one of the balance laws' charges", objective_key(objective)));
}

ChargeStatus charge_status(ProfileStatus status) {
  switch (status) {
    case ProfileStatus::ok: return ChargeStatus::ok;
    case ProfileStatus::circular_orbit: return ChargeStatus::circular_orbit;
    case ProfileStatus::equatorial_orbit: return ChargeStatus::equatorial_orbit;
    case ProfileStatus::no_authority: return ChargeStatus::no_authority;
    case ProfileStatus::dependent_rates: return ChargeStatus::dependent_rates;
    case ProfileStatus::uncertified: return ChargeStatus::uncertified;
    case ProfileStatus::energy_momentum: break;  // validate(Objective) refuses such a set
  }
  throw InternalError(fmt::format("profile status {} for a validated objective", to_string(status)));
}

ObjectivePeak objective_peak(const Objective& objective, LawSet law_set, ShadowModel shadow, const Orbit& orbit,
                             const Environment& env, const SunWindow& window) {
  validate(objective, law_set, shadow);
  if (objective_on_balance_laws(objective, shadow)) {
    const AveragedRates rates = averaged_rates(law_set, orbit, env);
    return {objective_charge(peak_balancing_charges(rates, orbit, env, window), objective), std::nullopt};
  }
  if (constant_node_or_perigee(objective)) {
    // With a shadow: the constant charge's own peak search, which locates the cusps where an
    // eclipse season begins or ends (shadow_peak.hpp), at about a third of the cost of the charge
    // profile's search over the same window; its statuses are the balance's, as without a shadow
    // (q_h is defined on a circular orbit, which the profile would call circular for any set).
    validate(env);
    validate(orbit, env);
    validate(window);
    const ShadowCharges charges = shadow_charges(orbit, env, window, shadow);
    const bool node = objective.hold == HeldSet{Element::h};
    const Charge& peak = node ? charges.peak.q_h : charges.peak.q_g;
    if (!peak.q_C_kg) return {peak, std::nullopt};
    return {peak, node ? charges.peak_at.q_h.theta_rad : charges.peak_at.q_g.theta_rad};
  }
  const ChargeProfile profile = peak_charge_profile(orbit, env, objective.hold, objective.charge, window, shadow);
  if (profile.status != ProfileStatus::ok) return {{std::nullopt, charge_status(profile.status)}, std::nullopt};
  return {{profile.peak_C_kg, ChargeStatus::ok}, profile.sun_longitude_rad};
}

}  // namespace qbal

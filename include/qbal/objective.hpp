#pragma once
// What a problem minimizes, and what maps, regions, limits studies and batches judge an orbit by:
// the peak over the sun window of the charge history that holds a set of elements
// (charge_profile.hpp), or, to compare with the publication, the larger of the two constant
// single-element charges q_h and q_g. A constant charge holds one element; holding h and g at
// once needs the switched history, so that is the default.
#include <optional>
#include <string>
#include <string_view>

#include "qbal/balance.hpp"
#include "qbal/charge_profile.hpp"
#include "qbal/environment.hpp"
#include "qbal/law_set.hpp"
#include "qbal/orbit.hpp"
#include "qbal/peak.hpp"
#include "qbal/shadow.hpp"

namespace qbal {

struct Objective {
  HeldSet hold{Element::h, Element::g};
  ChargeFamily charge = ChargeFamily::switched;
  // max(peak |q_h|, peak |q_g|): two constant charges, each holding one element and letting the
  // other drift. No single history meets it; kept to reproduce and compare with the publication
  // (its "peak_q"). hold and charge are unused then.
  bool larger_single_element_charge = false;

  static Objective switched(HeldSet held) { return {held, ChargeFamily::switched, false}; }
  static Objective constant(Element held) { return {HeldSet{held}, ChargeFamily::constant, false}; }
  // A charge profile's objective: switched for its set, or constant for its one element (a
  // constant charge holds exactly one: charge_family_refusal).
  static Objective of_profile(const HeldSet& held, ChargeFamily family) {
    return family == ChargeFamily::switched ? switched(held) : constant(held.elements().front());
  }
  static Objective larger_single_element() { return {HeldSet{Element::h, Element::g}, ChargeFamily::constant, true}; }
  // hold and charge do not matter to the comparison objective.
  bool operator==(const Objective& other) const {
    if (larger_single_element_charge || other.larger_single_element_charge)
      return larger_single_element_charge == other.larger_single_element_charge;
    return hold == other.hold && charge == other.charge;
  }
};

inline constexpr std::string_view larger_single_element_charge_key = "larger_single_element_charge";

// A token for machines and the batch column: "switched:h+g", "constant:h" or
// "larger_single_element_charge"; parse_objective reads it back. The inverse of each other.
std::string objective_key(const Objective& objective);
// Throws InputError naming `field` for anything else, and for the names of the release before
// ("peak_q", "peak_q_h", "peak_q_g") with what they became.
Objective parse_objective(std::string_view text, std::string_view field);
// What the allowed texts of parse_objective are, for messages.
std::string objective_keys_allowed();
// How an objective is written: as a key ("constant:h", parse_objective) or in a problem file's
// [objective] table (hold = ["h"] with charge = "constant").
enum class ObjectiveSpelling { key, problem_file };
// For a name of the release before ("peak_q", "peak_q_h", "peak_q_g"), what it became, spelled
// as `spelling` writes it: the allowed text of the InputError that refuses the old name. nullopt
// for any other text.
std::optional<std::string> former_objective_name(std::string_view text, ObjectiveSpelling spelling);
// For people: "the peak of the switched charge holding h and g", ...
std::string describe(const Objective& objective);
// The charge the objective's peak is of, for axis labels: "q_h", "q_g", "q (switched h,g)", ...
std::string objective_charge_symbol(const Objective& objective);

// Checks the objective against the law set and shadow model it is used with; throws InputError
// with field "hold" (constant with other than one held element; a, e and i held together, which
// E - omega_E L_z forbids for any history), or "model" (the paper law set prints constant charges
// of h and g only, without a shadow).
void validate(const Objective& objective, LawSet law_set, ShadowModel shadow);

// Whether the law set's constant charges q_h, q_g give the objective (the fast, differentiable
// path: larger_single_element_charge, or constant h or g without a shadow). Otherwise, for
// objective_peak, a constant h or g with a shadow comes from shadow_peak.hpp's search, and every
// other objective from the charge profile of charge_profile.hpp, from the Gauss rates of the
// actual force and the secular SRP rates whatever the law set (the optimizer's search takes the
// charge profile for all of them).
bool objective_on_balance_laws(const Objective& objective, ShadowModel shadow);

// The objective's peak over the window at one orbit, and the sun longitude where it is reached
// (profile path, and a constant h or g with a shadow, which shadow_peak.hpp's search gives; the
// balance path leaves it empty). Singular places and unholdable sets are a
// Charge status, never NaN. Throws InputError for an invalid orbit, environment or window.
struct ObjectivePeak {
  Charge charge;
  std::optional<double> sun_longitude_rad;
};
ObjectivePeak objective_peak(const Objective& objective, LawSet law_set, ShadowModel shadow, const Orbit& orbit,
                             const Environment& env, const SunWindow& window);
// The peak from the balance laws' peaks (objective_on_balance_laws must hold).
const Charge& objective_charge(const PeakBalancingCharges& peaks, const Objective& objective);
// The status of a charge profile as the status of a charge.
ChargeStatus charge_status(ProfileStatus status);

}  // namespace qbal

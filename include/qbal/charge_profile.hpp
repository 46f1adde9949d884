#pragma once
// Charge profiles: the charge history q(M) along the orbit that cancels the secular SRP drift of
// a held set of elements. A constant charge holds one element; holding several needs q to vary.
//
// With <.> the time average (uniform in the mean anomaly M) and Gamma_x(M) the Gauss rate of
// element x per unit charge (lorentz_gauss_rates.hpp), a history q(M) drives x at <q Gamma_x>. The
// least-peak history holding the set H solves the linear program
//     minimize max_M |q(M)|  subject to  <q Gamma_x> = b_x = -<xdot_SRP>  for x in H,
// whose dual is t* = max_u (u . b) / <|u . Gamma_H|>, attained by q(M) = t* sign(u* . Gamma_H(M)):
// the charge switches between +t* and -t* where u* . Gamma_H changes sign. The solver minimizes
// the convex phi(u) = <|u . Gamma_H|> on the plane u . b = 1 by safeguarded Newton steps, with
// |u . Gamma_H| integrated exactly across its sign changes, and certifies every solve.
//
// SI inside: m, s, rad, C/kg. Switch anomalies are radians here; outputs show degrees.
#include <array>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "qbal/elements.hpp"
#include "qbal/environment.hpp"
#include "qbal/orbit.hpp"
#include "qbal/peak.hpp"
#include "qbal/shadow.hpp"

namespace qbal {

// Which elements a profile holds: a non-empty subset of {a, e, i, h, g}.
class HeldSet {
 public:
  HeldSet() = default;
  HeldSet(std::initializer_list<Element> elements);
  HeldSet with(Element element) const;  // this set and `element`
  bool contains(Element element) const { return held_[index(element)]; }
  std::size_t size() const;
  bool empty() const { return size() == 0; }
  std::vector<Element> elements() const;  // in the order a, e, i, h, g
  std::string to_string(char separator = ',') const;  // e.g. "h,g"; "h+g" with '+' (objective keys)
  bool operator==(const HeldSet&) const = default;

 private:
  std::array<bool, element_count> held_{};
};

// The set of `items`, each exactly one element symbol among a, e, i, h, g (nothing around it), none
// twice, at least one. Every front reads a held set through this one check, whatever its syntax
// (--hold h,g; hold = ["h", "g"]; the key switched:h+g). Throws InputError naming `field`, showing
// `typed` (the input as written) and `allowed`, followed by which item is wrong and how.
HeldSet held_set_of(std::span<const std::string_view> items, std::string_view field, std::string_view typed,
                    std::string_view allowed);

// Items joined by `separator` ("h,g" with ','; "h+g" with '+'), read by held_set_of.
HeldSet parse_held_set(std::string_view text, char separator, std::string_view field, std::string_view allowed);

// Items joined by ',' (--hold), e.g. "h,g".
HeldSet parse_held_set(std::string_view text, std::string_view field = "hold");

enum class ChargeFamily {
  constant,  // one charge for the whole orbit: holds exactly one element (the balance q_h, q_g)
  switched,  // the least-peak history, switched between +t* and -t*: holds any set
};
std::string_view to_string(ChargeFamily family);
// Throws InputError naming `field` for anything but "constant" or "switched".
ChargeFamily parse_charge_family(std::string_view text, std::string_view field = "charge");

// How a front writes the charge families in a refusal: `with_constant` ends "exactly one element ..."
// (e.g. "with --charge constant"), `switched` names the family that holds several ("--charge switched").
struct ChargeFamilyWords {
  std::string_view with_constant;
  std::string_view switched;
};
inline constexpr ChargeFamilyWords problem_file_charge_words{"with charge = \"constant\"", "charge = \"switched\""};

// Why no charge of `family` can hold `held`, in `words`; nullopt when one can: a non-empty set, and
// exactly one element for a constant charge, which holds one. Every front and the solver refuse a
// family's set by this rule (an objective also refuses a, e and i together, which the solver
// reports as a status of the orbit).
std::optional<std::string> charge_family_refusal(const HeldSet& held, ChargeFamily family, ChargeFamilyWords words);

enum class ProfileStatus {
  ok,
  circular_orbit,    // e = 0: g and the mean anomaly (counted from perigee) are undefined
  equatorial_orbit,  // i = 0 or 180 deg: h is undefined and SRP's h and g rates are unbounded
  no_authority,      // constant family: the held element's Lorentz rate per unit charge averages to zero
  energy_momentum,   // a, e and i held together: E - omega_E L_z is conserved by any charge history
  dependent_rates,   // the held elements' rates per unit charge are linearly dependent at this orbit
  uncertified,       // the solve did not meet its certificate here (nearly dependent rates): no value is claimed
};
std::string_view to_string(ProfileStatus status);

// The certificate of a switched solve (zero for the constant family, which solves one equation).
struct ProfileCertificate {
  // max over held x of |<q Gamma_x> - b_x| / max(|b_x|, t* <|Gamma_x|>): the primal history meets
  // each held equation to this relative error.
  double equation_residual = 0.0;
  // |t_primal - t_dual| / t_dual: t_dual = (u*.b) / <|u*.Gamma|>, a lower bound on the peak of
  // any history that holds the set; t_primal the scale of the history sign(u*.Gamma) that best
  // meets the equations in least squares.
  double duality_gap = 0.0;
  int newton_iterations = 0;  // Newton steps; for two held elements, phi's evaluations on its line after the first
  int samples_per_orbit = 0;  // of the rate table the arcs are integrated on (adaptive)
};

struct ChargeProfile {
  ProfileStatus status = ProfileStatus::ok;
  std::string reason;  // a sentence for people when status != ok; empty when ok
  ChargeFamily family = ChargeFamily::switched;
  HeldSet held;
  double sun_longitude_rad = 0.0;
  ShadowModel shadow = ShadowModel::none;

  // The rest is set only when status == ok.
  double peak_C_kg = 0.0;  // max_M |q(M)|: t* (switched) or |q| (constant)
  // q(M) = sign_at_perigee * peak_C_kg * (-1)^(number of switches in [0, M]), C/kg.
  double sign_at_perigee = 1.0;
  std::vector<double> switch_mean_anomalies_rad;  // ascending, in [0, 2 pi); empty for a constant charge
  double fraction_positive = 0.0;                 // fraction of the period (time) spent at +peak
  ElementRates srp_rates;       // <xdot> from SRP alone, SI (secular_srp_element_rates)
  ElementRates lorentz_rates;   // <q Gamma_x> with this history, SI
  ElementRates residual_rates;  // srp + lorentz: the drift that remains (~0 for held elements), SI
  ProfileCertificate certificate;

  // The history at mean anomaly M (rad, any real). Throws InternalError when status != ok.
  double charge_C_kg(double mean_anomaly_rad) const;
};

// The profile at one sun longitude th. b comes from secular_srp_element_rates(orbit, env, th,
// shadow). Throws InputError for an invalid orbit or environment (validate), a non-finite th, an
// empty held set, or the constant family with other than one held element. Unholdable sets and
// singular places are statuses, never NaN; so is a solve that fails its certificate (uncertified).
ChargeProfile solve_charge_profile(const Orbit& orbit, const Environment& env, const HeldSet& held,
                                   ChargeFamily family, double sun_longitude_rad, ShadowModel shadow = ShadowModel::none);

// The profile at the sun longitude of the window where its peak is largest (sun_longitude_rad
// tells which). Without a shadow b(th) is linear in (cos th, sin th), so t*(th + pi) = t*(th)
// and one half-turn is searched. Two held elements without a shadow: a direct search over the
// dual direction (16 points, then Newton's method) finds the crests, the local maxima of t*(th)
// over all th, once per orbit; a window of half a year or more peaks at the highest, a shorter
// one at its ends or a crest inside it. Otherwise t* on a grid of at most pi/32 spacing over the
// window, each local maximum refined by Brent's method on th; warm-started Newton solves. A
// solve that fails its certificate anywhere the search looks makes the result uncertified.
// Throws as solve_charge_profile, and InputError for an invalid window (validate(SunWindow)).
ChargeProfile peak_charge_profile(const Orbit& orbit, const Environment& env, const HeldSet& held, ChargeFamily family,
                                  const SunWindow& window, ShadowModel shadow = ShadowModel::none);

// peak_charge_profile over each of several windows of one orbit, sharing the orbit's rate tables
// (the optimizer's candidates: the parts of one window).
std::vector<ChargeProfile> peak_charge_profiles(const Orbit& orbit, const Environment& env, const HeldSet& held,
                                                ChargeFamily family, std::span<const SunWindow> windows,
                                                ShadowModel shadow = ShadowModel::none);
// dt*/dx of the switched least peak at one sun longitude, for x = a, e, i, h, g in that order
// (C/kg per m, per unit of e, per rad), by the envelope theorem at the dual optimum u*:
//   dt*/dx = (u* . db/dx - t* <sign(u* . Gamma) u* . dGamma/dx>) / <|u* . Gamma|>,
// with db/dx and the average by central differences at fixed u* (no re-solve). The orbit must lie
// at least 1e-6 (m: 1e-6 a; rad; e) inside the domain. nullopt when the profile's status is not ok.
// Throws as solve_charge_profile.
std::optional<std::array<double, element_count>> least_peak_gradient(const Orbit& orbit, const Environment& env,
                                                                     const HeldSet& held, double sun_longitude_rad,
                                                                     ShadowModel shadow = ShadowModel::none);
// The switched peak over each window (peak_charge_profiles) with its gradient at the peak's sun
// longitude (Danskin's theorem: the gradient of a maximum over th is that at the maximizing th),
// as least_peak_gradient; the windows share the orbit's rate tables, perturbed ones included,
// and each gradient starts from its peak's own dual. Every gradient is nullopt unless every
// window's status is ok (an optimizer then differences the peaks instead).
struct ProfilePeakWithGradient {
  ChargeProfile profile;
  std::optional<std::array<double, element_count>> gradient;
};
std::vector<ProfilePeakWithGradient> peak_charge_profiles_with_gradients(const Orbit& orbit, const Environment& env,
                                                                         const HeldSet& held,
                                                                         std::span<const SunWindow> windows,
                                                                         ShadowModel shadow = ShadowModel::none);

}  // namespace qbal

#include "qbal/formulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <fmt/format.h>
#include <unsupported/Eigen/AutoDiff>

#include "qbal/balance.hpp"
#include "qbal/errors.hpp"
#include "qbal/law_set.hpp"
#include "qbal/paper_laws.hpp"

namespace qbal {

namespace {

// Derivatives with respect to all five elements; the free ones are picked out afterwards.
using Dual = Eigen::AutoDiffScalar<Eigen::Matrix<double, static_cast<int>(element_count), 1>>;

double value_of(double x) { return x; }
double value_of(const Dual& x) { return x.value(); }

template <class T>
OrbitT<T> regularized(OrbitT<T> o) {
  if (value_of(o.e) < eccentricity_floor) o.e = T(eccentricity_floor);
  const double i = value_of(o.i_rad);
  if (i < inclination_floor_rad) o.i_rad = T(inclination_floor_rad);
  if (i > units::pi - inclination_floor_rad) o.i_rad = T(units::pi - inclination_floor_rad);
  return o;
}

// A charge profile is defined only for orbits clear of the Earth (its SRP rates validate the
// orbit); solvers also visit points whose perigee is underground, which the perigee constraint
// then rejects. There the profile is read at the orbit of the same a lifted to a perigee on the
// surface: a continuous extension, so that the charge a solver sees has no jump at the surface.
Orbit above_surface(Orbit o, const Environment& env) {
  const double surface_m = env.earth_radius_m * (1.0 + 1e-9);
  if (o.a_m * (1.0 - o.e) >= surface_m) return o;
  if (o.a_m <= surface_m) {
    o.a_m = surface_m;
    o.e = 0.0;
  } else {
    o.e = 1.0 - surface_m / o.a_m;
  }
  return regularized(o);
}

// Distance (rad) from the nearest crest phi + k pi to a window shorter than pi; 0 inside it.
template <class T>
T crest_distance(const T& phi, const SunWindow& w) {
  const double length = w.hi_rad - w.lo_rad;
  const double k = std::floor((value_of(phi) - w.lo_rad) / units::pi);
  const T past_lo = phi - (w.lo_rad + k * units::pi);  // in [0, pi)
  const double offset = value_of(past_lo);
  if (offset <= length) return T(0.0);
  if (offset - length <= units::pi - offset) return T(past_lo - length);
  return T(units::pi - past_lo);
}

template <class T>
T squared_candidate(const SunLinear<T>& x, WindowPoint where, const SunWindow& w) {
  switch (where) {
    case WindowPoint::amplitude: return T(x.cos_coeff * x.cos_coeff + x.sin_coeff * x.sin_coeff);
    case WindowPoint::window_lo: {
      const T v = x.at(w.lo_rad);
      return T(v * v);
    }
    case WindowPoint::window_hi: {
      const T v = x.at(w.hi_rad);
      return T(v * v);
    }
    case WindowPoint::crest: {
      using std::atan2;
      const T amplitude2 = x.cos_coeff * x.cos_coeff + x.sin_coeff * x.sin_coeff;
      if (value_of(amplitude2) == 0.0) return T(0.0);  // no crest, and atan2 has no derivative at 0
      const T d = crest_distance(T(atan2(x.sin_coeff, x.cos_coeff)), w);
      const T fade = 1.0 - d * d;
      return value_of(fade) > 0.0 ? T(amplitude2 * fade) : T(0.0);
    }
    case WindowPoint::window_peak: break;  // a charge profile's: not a sun-linear rate
  }
  throw InternalError("unknown WindowPoint value");
}

// charge^2 = v^2 / (L^2 + psi^2), psi = delta B0 / a^3: finite for any v, L.
template <class T>
void squared_charges_of(const AveragedRatesT<T>& rates, const T& a_m, const Environment& env,
                    const std::vector<PeakCandidate>& candidates, const SunWindow& w, std::span<T> out) {
  const T authority_floor = no_authority_threshold * env.dipole_T_m3 / (a_m * a_m * a_m);
  const T authority_floor2 = authority_floor * authority_floor;
  for (std::size_t j = 0; j < candidates.size(); ++j) {
    const bool node = candidates[j].element == BalancedElement::node;
    const SunLinear<T>& x = node ? rates.srp_hdot : rates.srp_gdot;
    const T& lorentz = node ? rates.lorentz_hdot_per_q : rates.lorentz_gdot_per_q;
    out[j] = squared_candidate(x, candidates[j].where, w) / (lorentz * lorentz + authority_floor2);
  }
}

}  // namespace

std::string describe(const PeakCandidate& c) {
  if (c.element == BalancedElement::held_set) {
    const double lo_deg = units::rad_to_deg(c.part_window.lo_rad);
    if (c.part_window.hi_rad == c.part_window.lo_rad)
      return fmt::format("the charge profile at the window's single date (sun longitude {:.6g} deg)", lo_deg);
    return fmt::format("the charge profile's peak over sun longitudes {:.6g} to {:.6g} deg (part {} of {} of the window)",
                       lo_deg, units::rad_to_deg(c.part_window.hi_rad), c.part + 1, c.part_count);
  }
  const char* charge = c.element == BalancedElement::node ? "q_h" : "q_g";
  switch (c.where) {
    case WindowPoint::amplitude: return fmt::format("{} amplitude", charge);
    case WindowPoint::window_lo: return fmt::format("{} at window lo", charge);
    case WindowPoint::window_hi: return fmt::format("{} at window hi", charge);
    case WindowPoint::crest: return fmt::format("{} crest", charge);
    case WindowPoint::window_peak: return fmt::format("{} window peak", charge);
  }
  throw InternalError("unknown WindowPoint value");
}

std::vector<SunWindow> profile_window_parts(const SunWindow& window, ShadowModel shadow) {
  if (window.hi_rad == window.lo_rad) return {window};
  const double length = window.hi_rad - window.lo_rad;
  // t* has period pi without a shadow (b(th + pi) = -b(th)), 2 pi with one.
  const double period = shadow == ShadowModel::none ? units::pi : units::two_pi;
  const double span = std::min(length, period);
  // A window of a whole period may start anywhere, and its parts' ends should lie where no
  // symmetry puts a peak: an orbit symmetric about the line of the equinoxes (h = 180 deg, g =
  // 90 deg) peaks at th = 90 deg, and a part ending there makes two candidates with the same
  // gradient at the optimum, where SLSQP crept for 120 evaluations without a feasible step.
  // A golden-section fraction of a part is no such angle.
  const double part = span / static_cast<double>(profile_window_part_count);
  // A window typed in degrees, e.g. [51, 231], falls an ulp or so short of pi.
  const bool whole_period = length >= period * (1.0 - 1e-12);
  const double start = window.lo_rad + (whole_period ? 0.3819660112501051 * part : 0.0);
  std::vector<SunWindow> parts;
  for (std::size_t j = 0; j < profile_window_part_count; ++j)
    parts.push_back({start + part * static_cast<double>(j),
                     j + 1 < profile_window_part_count ? start + part * static_cast<double>(j + 1)
                     : whole_period                    ? start + span
                                                       : window.hi_rad});
  return parts;
}

std::vector<PeakCandidate> peak_candidates(const Objective& objective, ShadowModel shadow, const SunWindow& window) {
  if (!objective_on_balance_laws(objective, shadow)) {
    const std::vector<SunWindow> parts = profile_window_parts(window, shadow);
    std::vector<PeakCandidate> out;
    for (std::size_t j = 0; j < parts.size(); ++j)
      out.push_back({BalancedElement::held_set, WindowPoint::window_peak, j, parts.size(), parts[j]});
    return out;
  }
  std::vector<BalancedElement> elements;
  if (objective.larger_single_element_charge || objective.hold.contains(Element::h))
    elements.push_back(BalancedElement::node);
  if (objective.larger_single_element_charge || objective.hold.contains(Element::g))
    elements.push_back(BalancedElement::perigee);
  const double length = window.hi_rad - window.lo_rad;
  std::vector<WindowPoint> points;
  if (length >= units::pi) points = {WindowPoint::amplitude};
  else if (length == 0.0) points = {WindowPoint::window_lo};
  else points = {WindowPoint::window_lo, WindowPoint::window_hi, WindowPoint::crest};
  std::vector<PeakCandidate> out;
  for (const BalancedElement el : elements)
    for (const WindowPoint where : points) out.push_back({el, where});
  return out;
}

std::string_view to_string(GradientSource source) {
  switch (source) {
    case GradientSource::automatic_differentiation: return "automatic_differentiation";
    case GradientSource::central_differences: return "central_differences";
    case GradientSource::envelope_theorem: return "envelope_theorem";
  }
  throw InternalError("unknown GradientSource value");
}

Formulation::Formulation(const Problem& problem) : problem_(problem) {
  validate(problem_);
  perigee_radius_min_m_ = perigee_radius_min_m(problem_);
  for (std::size_t k = 0; k < element_count; ++k)
    if (!problem_.orbit[k].fixed()) free_.push_back(static_cast<Element>(k));
  candidates_ = peak_candidates(problem_.objective, problem_.shadow, problem_.window);
  if (on_charge_profile())
    for (const PeakCandidate& c : candidates_) profile_parts_.push_back(c.part_window);
  // One node count for the whole box (the most eccentric orbit's), so that the rule is the same
  // at neighbouring points and finite differences see no jumps.
  quadrature_.nodes = default_quadrature_nodes(problem_.range(Element::e).hi);
}

GradientSource Formulation::gradient_source() const {
  if (on_charge_profile())
    return problem_.objective.charge == ChargeFamily::switched ? GradientSource::envelope_theorem
                                                               : GradientSource::central_differences;
  return problem_.law_set == LawSet::quadrature ? GradientSource::central_differences
                                                : GradientSource::automatic_differentiation;
}

std::array<double, element_count> Formulation::elements_at(std::span<const double> u) const {
  if (u.size() != dimension())
    throw InternalError(fmt::format("a point of {} coordinates for {} free elements", u.size(), dimension()));
  std::array<double, element_count> x{};
  for (std::size_t k = 0; k < element_count; ++k) x[k] = problem_.orbit[k].lo;
  for (std::size_t k = 0; k < dimension(); ++k) {
    if (!std::isfinite(u[k])) throw InternalError("a solver proposed a non-finite point");
    const ElementRange& r = problem_.range(free_[k]);
    const double t = std::clamp(u[k], 0.0, 1.0);
    // Exact at both ends, so that a point on a face of the box is on the face of the range.
    x[static_cast<std::size_t>(free_[k])] = t == 1.0 ? r.hi : r.lo + t * (r.hi - r.lo);
  }
  return x;
}

void Formulation::values_by_law_set(std::span<const double> u, std::span<double> values) const {
  if (on_charge_profile()) {
    const std::vector<ChargeProfile> peaks = profile_peaks_at(u, WithGradients::no).peaks;
    for (std::size_t j = 0; j < peaks.size(); ++j)
      values[j] = peaks[j].status == ProfileStatus::ok ? peaks[j].peak_C_kg * peaks[j].peak_C_kg
                                                       : unholdable_squared_charge_C2_kg2;
    return;
  }
  const Orbit o = regularized(orbit_at(elements_at(u)));
  const AveragedRates rates = averaged_rates(problem_.law_set, o, problem_.env, quadrature_);
  ++law_evaluations_;
  squared_charges_of<double>(rates, o.a_m, problem_.env, candidates_, problem_.window, values);
}

Formulation::ProfilePeaks Formulation::profile_peaks_at(std::span<const double> u, WithGradients with_gradients) const {
  const Orbit raw = regularized(orbit_at(elements_at(u)));
  ProfilePeaks out;
  out.orbit = above_surface(raw, problem_.env);
  const Orbit& o = out.orbit;
  out.lifted = o.e != raw.e || o.a_m != raw.a_m;
  ++law_evaluations_;
  const HeldSet& held = problem_.objective.hold;
  // Lifted orbits are differentiated by differences, which see the extension's own slope.
  const double edge = 1e-6;
  const bool inside =
      !out.lifted && o.e >= edge && o.e <= 1.0 - edge && o.i_rad >= edge && o.i_rad <= units::pi - edge;
  if (with_gradients == WithGradients::yes && inside && problem_.objective.charge == ChargeFamily::switched) {
    for (ProfilePeakWithGradient& peak :
         peak_charge_profiles_with_gradients(o, problem_.env, held, profile_parts_, problem_.shadow)) {
      out.peaks.push_back(std::move(peak.profile));
      out.gradients.push_back(peak.gradient);
    }
    return out;
  }
  out.peaks = peak_charge_profiles(o, problem_.env, held, problem_.objective.charge, profile_parts_, problem_.shadow);
  out.gradients.resize(out.peaks.size());
  return out;
}

void Formulation::automatic_jacobian(std::span<const double> u) const {
  const auto x = elements_at(u);
  const int n = static_cast<int>(element_count);
  OrbitT<Dual> o{Dual(x[0], n, 0), Dual(x[1], n, 1), Dual(x[2], n, 2), Dual(x[3], n, 3), Dual(x[4], n, 4)};
  o = regularized(o);
  const AveragedRatesT<Dual> rates =
      problem_.law_set == LawSet::paper ? paper_rates(o, problem_.env) : secular_rates(o, problem_.env);
  ++law_evaluations_;
  std::vector<Dual> out(candidates_.size());
  squared_charges_of<Dual>(rates, o.a_m, problem_.env, candidates_, problem_.window, out);
  for (std::size_t j = 0; j < out.size(); ++j) {
    cache_.values[j] = out[j].value();
    for (std::size_t k = 0; k < dimension(); ++k) {
      const ElementRange& r = problem_.range(free_[k]);
      cache_.jacobian[j * dimension() + k] = out[j].derivatives()(static_cast<int>(free_[k])) * (r.hi - r.lo);
    }
  }
}

// At the peak's sun longitude, by the envelope theorem (profile_peaks_at); where a peak has no
// such gradient, by central differences.
void Formulation::envelope_jacobian(std::span<const double> u) const {
  const ProfilePeaks at = profile_peaks_at(u, WithGradients::yes);
  for (std::size_t j = 0; j < at.peaks.size(); ++j) {
    const auto& gradient = at.gradients[j];
    if (!gradient) {
      finite_difference_jacobian(u);
      return;
    }
    const double q = at.peaks[j].peak_C_kg;
    cache_.values[j] = q * q;
    for (std::size_t k = 0; k < dimension(); ++k) {
      const ElementRange& r = problem_.range(free_[k]);
      cache_.jacobian[j * dimension() + k] = 2.0 * q * (*gradient)[static_cast<std::size_t>(free_[k])] * (r.hi - r.lo);
    }
  }
}

void Formulation::finite_difference_jacobian(std::span<const double> u) const {
  const std::size_t m = candidates_.size();
  const std::size_t n = dimension();
  const double h = finite_difference_step;
  values_by_law_set(u, cache_.values);
  std::vector<double> shifted(u.begin(), u.end());
  std::vector<double> f1(m), f2(m);
  for (std::size_t k = 0; k < n; ++k) {
    const auto at = [&](double offset, std::vector<double>& f) {
      shifted[k] = u[k] + offset;
      values_by_law_set(shifted, f);
    };
    const auto store = [&](const auto& derivative) {
      for (std::size_t j = 0; j < m; ++j) cache_.jacobian[j * n + k] = derivative(j);
    };
    if (u[k] - h >= 0.0 && u[k] + h <= 1.0) {
      at(h, f1);
      at(-h, f2);
      store([&](std::size_t j) { return (f1[j] - f2[j]) / (2.0 * h); });
    } else {
      // One-sided, second order, from inside the box.
      const double s = u[k] + 2.0 * h <= 1.0 ? 1.0 : -1.0;
      at(s * h, f1);
      at(2.0 * s * h, f2);
      store([&](std::size_t j) { return s * (-3.0 * cache_.values[j] + 4.0 * f1[j] - f2[j]) / (2.0 * h); });
    }
    shifted[k] = u[k];
  }
}

void Formulation::evaluate_at(std::span<const double> u, bool with_jacobian) const {
  if (cache_.valid && (cache_.has_jacobian || !with_jacobian) && std::equal(u.begin(), u.end(), cache_.u.begin(),
                                                                            cache_.u.end()))
    return;
  cache_.valid = false;
  cache_.values.resize(candidates_.size());
  cache_.jacobian.resize(candidates_.size() * dimension());
  if (!with_jacobian) values_by_law_set(u, cache_.values);
  else if (gradient_source() == GradientSource::envelope_theorem) envelope_jacobian(u);
  else if (gradient_source() == GradientSource::central_differences) finite_difference_jacobian(u);
  else automatic_jacobian(u);
  const auto finite = [](const std::vector<double>& xs) {
    return std::all_of(xs.begin(), xs.end(), [](double x) { return std::isfinite(x); });
  };
  if (!finite(cache_.values)) throw InternalError("a squared charge is not finite; please report this problem");
  // A NaN derivative would steer a gradient solver silently.
  if (with_jacobian && !finite(cache_.jacobian))
    throw InternalError(fmt::format("a derivative of a squared charge ({}) is not finite; please report this problem",
                                    to_string(gradient_source())));
  cache_.u.assign(u.begin(), u.end());
  cache_.has_jacobian = with_jacobian;
  cache_.valid = true;
}

void Formulation::squared_charges(std::span<const double> u, std::span<double> values, std::span<double> jacobian) const {
  evaluate_at(u, !jacobian.empty());
  std::copy(cache_.values.begin(), cache_.values.end(), values.begin());
  if (!jacobian.empty()) std::copy(cache_.jacobian.begin(), cache_.jacobian.end(), jacobian.begin());
}

double Formulation::squared_charge(std::size_t j, std::span<const double> u, std::span<double> grad) const {
  evaluate_at(u, !grad.empty());
  if (!grad.empty())
    std::copy_n(cache_.jacobian.begin() + static_cast<std::ptrdiff_t>(j * dimension()), dimension(), grad.begin());
  return cache_.values[j];
}

double Formulation::peak_charge(std::span<const double> u) const {
  evaluate_at(u, false);
  return std::sqrt(*std::max_element(cache_.values.begin(), cache_.values.end()));
}

double Formulation::perigee_margin(std::span<const double> u, std::span<double> grad) const {
  const auto x = elements_at(u);
  const double a = x[static_cast<std::size_t>(Element::a)];
  const double e = x[static_cast<std::size_t>(Element::e)];
  for (std::size_t k = 0; k < grad.size(); ++k) {
    const ElementRange& r = problem_.range(free_[k]);
    const double width = r.hi - r.lo;
    grad[k] = free_[k] == Element::a   ? -(1.0 - e) / perigee_radius_min_m_ * width
              : free_[k] == Element::e ? a / perigee_radius_min_m_ * width
                                       : 0.0;
  }
  return 1.0 - a * (1.0 - e) / perigee_radius_min_m_;
}

double Formulation::merit(std::span<const double> u, std::span<double> grad) const {
  evaluate_at(u, !grad.empty());
  const auto worst = std::max_element(cache_.values.begin(), cache_.values.end());
  const std::size_t j = static_cast<std::size_t>(worst - cache_.values.begin());
  const double squared = *worst + charge_floor_C_kg * charge_floor_C_kg;
  std::vector<double> margin_grad(grad.size());
  const double margin = perigee_margin(u, margin_grad);
  const double penalty = perigee_penalty_weight * std::max(0.0, margin);
  for (std::size_t k = 0; k < grad.size(); ++k)
    grad[k] = 0.5 * cache_.jacobian[j * dimension() + k] / squared +
              (margin > 0.0 ? perigee_penalty_weight * margin_grad[k] : 0.0);
  return 0.5 * std::log(squared) + penalty;
}

namespace {
double checked_scale2(double q_ref_C_kg) {
  const double q_ref2 = q_ref_C_kg * q_ref_C_kg;
  if (!(q_ref_C_kg > 0.0) || !std::isfinite(q_ref2) || q_ref2 == 0.0)
    throw InternalError(fmt::format("charge scale {} C/kg for a smooth problem", q_ref_C_kg));
  return q_ref2;
}
constexpr std::string_view perigee_constraint_name = "perigee altitude >= limit";
}  // namespace

EpigraphProblem::EpigraphProblem(const Formulation& formulation, double q_ref_C_kg)
    : formulation_(formulation), q_ref2_(checked_scale2(q_ref_C_kg)) {}

double EpigraphProblem::charge_scale_at(const Formulation& formulation, std::span<const double> u) {
  return std::max(formulation.peak_charge(u), charge_floor_C_kg);
}

std::vector<double> EpigraphProblem::start_at(std::span<const double> u) const {
  std::vector<double> x(u.begin(), u.end());
  const double q = formulation_.peak_charge(u);
  x.push_back(std::max(q * q / q_ref2_, 1.0));
  return x;
}

std::vector<double> EpigraphProblem::lower_bounds() const {
  std::vector<double> lo(formulation_.dimension(), 0.0);
  lo.push_back(-1.0);
  return lo;
}

std::vector<double> EpigraphProblem::upper_bounds() const {
  // s has no upper bound; Ipopt reads anything above 1e19 as none.
  std::vector<double> hi(formulation_.dimension(), 1.0);
  hi.push_back(std::numeric_limits<double>::max());
  return hi;
}

std::string EpigraphProblem::inequality_name(std::size_t j) const {
  const auto& candidates = formulation_.candidates();
  if (j < candidates.size()) return fmt::format("({} / q_ref)^2 <= s", describe(candidates[j]));
  if (j == candidates.size()) return std::string(perigee_constraint_name);
  throw InternalError(fmt::format("no inequality {} in the epigraph problem", j));
}

double EpigraphProblem::objective(std::span<const double> x, std::span<double> grad) const {
  std::fill(grad.begin(), grad.end(), 0.0);
  if (!grad.empty()) grad.back() = 1.0;
  return x.back();
}

double EpigraphProblem::inequality(std::size_t j, std::span<const double> x, std::span<double> grad) const {
  const std::size_t n = formulation_.dimension();
  const auto u = x.first(n);
  const auto u_grad = grad.empty() ? grad : grad.first(n);
  const std::size_t m = formulation_.candidates().size();
  if (j < m) {
    const double value = formulation_.squared_charge(j, u, u_grad) / q_ref2_;
    for (double& g : u_grad) g /= q_ref2_;
    if (!grad.empty()) grad[n] = -1.0;
    return value - x[n];
  }
  if (j == m) {
    if (!grad.empty()) grad[n] = 0.0;
    return formulation_.perigee_margin(u, u_grad);
  }
  throw InternalError(fmt::format("no inequality {} in the epigraph problem", j));
}

std::string PenalizedPeakProblem::inequality_name(std::size_t j) const {
  throw InternalError(fmt::format("the penalized peak problem has no inequality {}", j));
}

double PenalizedPeakProblem::inequality(std::size_t j, std::span<const double>, std::span<double>) const {
  throw InternalError(fmt::format("the penalized peak problem has no inequality {}", j));
}

}  // namespace qbal

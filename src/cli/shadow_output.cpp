#include "shadow_output.hpp"

#include <fmt/format.h>

#include <cmath>
#include <optional>
#include <string>
#include <string_view>

#include "output.hpp"
#include "qbal/errors.hpp"
#include "qbal/forces.hpp"
#include "qbal/gauss_equations.hpp"
#include "qbal/law_set.hpp"

namespace qbal::cli {

namespace {

// The umbra and penumbra arcs of one revolution, each one run of the same light: the locator also
// cuts arcs at the roots of r . S and at the revolution's start, which are no shadow boundaries.
std::vector<LightArc> shadow_arcs(const EclipseGeometry& geometry) {
  std::vector<LightArc> runs;
  for (const LightArc& arc : geometry.arcs()) {
    if (!runs.empty() && runs.back().light == arc.light) runs.back().end_E_rad = arc.end_E_rad;
    else runs.push_back(arc);
  }
  // The last run ends where the first begins, one revolution on.
  if (runs.size() > 1 && runs.front().light == runs.back().light) {
    runs.front().begin_E_rad = runs.back().begin_E_rad - units::two_pi;
    runs.pop_back();
  }
  std::erase_if(runs, [](const LightArc& arc) { return arc.light == Illumination::lit; });
  return runs;
}

std::string_view light_name(Illumination light) { return light == Illumination::umbra ? "umbra" : "penumbra"; }

double wrapped_deg(double angle_rad) {
  const double wrapped = std::fmod(angle_rad, units::two_pi);
  return units::rad_to_deg(wrapped < 0.0 ? wrapped + units::two_pi : wrapped);
}

ShadowBoundary boundary(const Orbit& orbit, const Environment& env, double eccentric_anomaly_rad) {
  const double f = orbit_point_at_eccentric_anomaly(orbit, perifocal_frame(orbit), eccentric_anomaly_rad, env.mu_m3_s2)
                       .true_anomaly_rad;
  return {wrapped_deg(eccentric_anomaly_rad), wrapped_deg(f),
          wrapped_deg(eccentric_anomaly_rad - orbit.e * std::sin(eccentric_anomaly_rad))};  // Kepler's equation
}

// Where SRP's rate of an element is unbounded (the balance's singular places), or ok.
ChargeStatus rate_status(Element x, const SingularPlaces& places) {
  if (x != Element::h && x != Element::g) return ChargeStatus::ok;
  if (places.equatorial) return ChargeStatus::equatorial_orbit;
  if (x == Element::g && places.circular) return ChargeStatus::circular_orbit;
  return ChargeStatus::ok;
}

std::optional<double> rate_or_empty(const ShadowEvaluation& s, Element x) {
  if (rate_status(x, singular_places(s.orbit)) != ChargeStatus::ok) return std::nullopt;
  const double rate = s.srp.rates[x];
  if (!std::isfinite(rate))
    throw InternalError(fmt::format("SRP d{}/dt with the shadow is {} on a regular orbit; please report this input",
                                    element_info(x).symbol, rate));
  return rate;
}

}  // namespace

ShadowEvaluation evaluate_shadow(const EvaluationRequest& rq, ShadowModel model) {
  ShadowEvaluation out;
  static_cast<ShadowCharges&>(out) = shadow_charges(rq.orbit, rq.env, rq.window, model);
  out.orbit = rq.orbit;
  const EclipseGeometry geometry = locate_eclipse(rq.orbit, perifocal_frame(rq.orbit),
                                                  sun_direction(out.sun_longitude_rad, rq.env.obliquity_rad), rq.env,
                                                  model);
  for (const LightArc& arc : shadow_arcs(geometry))
    out.arcs.push_back({arc.light, boundary(rq.orbit, rq.env, arc.begin_E_rad), boundary(rq.orbit, rq.env, arc.end_E_rad)});
  out.tangencies = geometry.tangencies;
  return out;
}

void print_shadow_block(const ShadowEvaluation& s) {
  fmt::print("\nshadow: {} (secular SRP laws over the lit arcs, sun longitude {:.6g} deg)\n", to_string(s.model),
             degrees_shown(s.sun_longitude_rad));
  fmt::print("  shadow fraction         {:.6f} of the period\n", s.srp.shadow_fraction);
  if (s.arcs.empty()) fmt::print("  entry and exit          always lit\n");
  for (const ShadowArc& arc : s.arcs)
    for (const auto& [what, b] : {std::pair{"entry", arc.entry}, std::pair{"exit", arc.exit}})
      fmt::print("  {:<24}E {:.4f}, f {:.4f}, M {:.4f} deg\n", fmt::format("{} {}", light_name(arc.light), what),
                 b.eccentric_anomaly_deg, b.true_anomaly_deg, b.mean_anomaly_deg);
  if (s.tangencies > 0) fmt::print("  grazing contacts        {} (touching a shadow boundary: no arc)\n", s.tangencies);
  fmt::print("  SRP drift with the shadow:\n");
  for (const Element x : all_elements) {
    const std::optional<double> rate = rate_or_empty(s, x);
    fmt::print("    {} {}\n", element_info(x).symbol,
               rate ? drift_text(x, *rate) : std::string(to_string(rate_status(x, singular_places(s.orbit)))));
  }
  fmt::print("  balancing q (C/kg)      q_h {}, q_g {}\n", format_charge(s.at_lo.q_h), format_charge(s.at_lo.q_g));
  for (const auto& [name, peak, at] :
       {std::tuple{"q_h", s.peak.q_h, s.peak_at.q_h}, std::tuple{"q_g", s.peak.q_g, s.peak_at.q_g}}) {
    if (peak.q_C_kg)
      fmt::print("  peak |{}| over window  {:.6e} C/kg at th = {:.4f} deg (shadow fraction {:.6f})\n", name,
                 *peak.q_C_kg, degrees_shown(at.theta_rad), at.shadow_fraction);
    else fmt::print("  peak |{}| over window  {}\n", name, to_string(peak.status));
  }
}

nlohmann::json shadow_json(const ShadowEvaluation& s) {
  nlohmann::json arcs = nlohmann::json::array();
  const auto anomalies = [](const ShadowBoundary& b) {
    return nlohmann::json{{"eccentric_anomaly_deg", b.eccentric_anomaly_deg},
                          {"true_anomaly_deg", b.true_anomaly_deg},
                          {"mean_anomaly_deg", b.mean_anomaly_deg}};
  };
  for (const ShadowArc& arc : s.arcs)
    arcs.push_back({{"light", light_name(arc.light)}, {"entry", anomalies(arc.entry)}, {"exit", anomalies(arc.exit)}});
  nlohmann::json rates, rate_status_json;
  for (const Element x : all_elements) {
    const std::string key = fmt::format("{}dot", element_info(x).symbol);
    rates[key] = json_or_null(rate_or_empty(s, x));
    rate_status_json[key] = to_string(rate_status(x, singular_places(s.orbit)));
  }
  nlohmann::json peak;
  for (const auto& [name, charge, at] :
       {std::tuple{"q_h", s.peak.q_h, s.peak_at.q_h}, std::tuple{"q_g", s.peak.q_g, s.peak_at.q_g}}) {
    peak[name] = charge.q_C_kg ? nlohmann::json{{"q", *charge.q_C_kg},
                                                {"sun_longitude_deg", degrees_shown(at.theta_rad)},
                                                {"shadow_fraction", at.shadow_fraction}}
                               : nlohmann::json(nullptr);
  }
  return {{"model", to_string(s.model)},
          {"laws", "secular SRP over the lit arcs, secular Lorentz"},
          {"sun_longitude_deg", degrees_shown(s.sun_longitude_rad)},
          {"shadow_fraction", s.srp.shadow_fraction},
          {"always_lit", s.arcs.empty()},
          {"arcs", arcs},
          {"grazing_contacts", s.tangencies},
          {"srp_rates", rates},
          {"srp_rates_status", rate_status_json},
          {"q_h", json_or_null(s.at_lo.q_h.q_C_kg)},
          {"q_g", json_or_null(s.at_lo.q_g.q_C_kg)},
          {"status", {{"q_h", to_string(s.at_lo.q_h.status)}, {"q_g", to_string(s.at_lo.q_g.status)}}},
          {"peak", peak},
          {"units",
           {{"srp_rates", "adot m/s, edot 1/s, idot hdot gdot rad/s (at sun_longitude_deg)"},
            {"charges", "C/kg"},
            {"angles", "deg"}}}};
}

}  // namespace qbal::cli

#include "orbit_flags.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <map>

#include "output.hpp"
#include "paper_cases.hpp"
#include "qbal/elements.hpp"
#include "qbal/problem.hpp"
#include "typed_option.hpp"

namespace qbal::cli {

namespace {

double required(const CLI::App& cmd, const char* flag, double value, bool from_preset, const char* what) {
  if (cmd.count(flag) == 0 && !from_preset)
    throw InputError(flag, "missing", fmt::format("{}; give it, or a --preset that fills it", what));
  return value;
}

}  // namespace

void add_orbit_flags(CLI::App& cmd, OrbitFlags& flags, const std::string& theta_help) {
  cmd.add_option("--preset", flags.preset, "leo | gso: the paper's case to start from");
  cmd.add_option("--dipole", flags.dipole, "earth (m = -z, default) | paper (m = +z, the paper's signs)");
  add_number_option(cmd, "--a-km", flags.a_km, "semi-major axis (km)", element_info(Element::a).allowed);
  add_number_option(cmd, "--e", flags.e, "eccentricity, 0 <= e < 1 (below 1e-12: circular, q_g is reported unbounded)",
                    element_info(Element::e).allowed);
  add_number_option(cmd, "--i-deg", flags.i_deg, "inclination (deg, 0..180; 0 and 180: the node is undefined)",
                    element_info(Element::i).allowed);
  add_number_option(cmd, "--h-deg", flags.h_deg, "longitude (right ascension) of the ascending node, RAAN (deg)",
                    element_info(Element::h).allowed);
  add_number_option(cmd, "--g-deg", flags.g_deg, "argument of perigee (deg)", element_info(Element::g).allowed);
  add_number_option(cmd, "--srp-accel", flags.srp_accel, "SRP acceleration R_c (m/s^2), e.g. 9.2e-5", srp_accel_allowed);
  cmd.add_option("--theta-deg", flags.theta, theta_help);
}

OrbitSetting read_orbit_flags(const CLI::App& cmd, const OrbitFlags& flags) {
  const PaperCase* preset = nullptr;
  if (!flags.preset.empty()) {
    const auto it = std::find_if(paper_cases.begin(), paper_cases.end(),
                                 [&](const PaperCase& c) { return c.key == flags.preset; });
    if (it == paper_cases.end()) throw InputError("--preset", flags.preset, "\"leo\" or \"gso\"");
    preset = &*it;
  }
  const bool p = preset != nullptr;
  OrbitSetting out;
  out.env.dipole = parse_dipole_polarity(flags.dipole, "--dipole");
  const double a_km =
      cmd.count("--a-km") ? flags.a_km : required(cmd, "--a-km", p ? preset->a_km : 0, p, "semi-major axis in km");
  const double i_deg =
      cmd.count("--i-deg") ? flags.i_deg : required(cmd, "--i-deg", p ? preset->i_deg : 0, p, "inclination in deg");
  out.env.srp_accel_m_s2 = cmd.count("--srp-accel") ? flags.srp_accel
                                                    : required(cmd, "--srp-accel", p ? preset->srp_accel_m_s2 : 0, p,
                                                               "SRP acceleration R_c in m/s^2");
  const double e = required(cmd, "--e", flags.e, false, "eccentricity, 0 <= e < 1");
  const double h_deg = required(cmd, "--h-deg", flags.h_deg, false, "longitude of the ascending node in deg");
  const double g_deg = required(cmd, "--g-deg", flags.g_deg, false, "argument of perigee in deg");
  const std::array<double, element_count> edge{a_km, e, i_deg, h_deg, g_deg};
  naming_flags([&] {
    for (const Element el : all_elements) validate_element_edge(el, edge[index(el)], edge[index(el)]);
  });
  out.orbit = orbit_from_km_deg(a_km, e, i_deg, h_deg, g_deg);
  out.window = parse_sun_window_deg(
      cmd.count("--theta-deg") || !p ? flags.theta : fmt::format("{}", preset->sun_longitude_deg), "--theta-deg");
  return out;
}

HoldFlags read_hold_flags(const std::string& hold, const std::string& charge) {
  const HeldSet held = parse_held_set(hold, "--hold");
  const ChargeFamily family = parse_charge_family(charge, "--charge");
  if (const auto why = charge_family_refusal(held, family, {"with --charge constant", "--charge switched"}))
    throw InputError("--hold", hold, *why);
  return {held, family};
}

InputError with_flag_names(const InputError& error) {
  static const std::map<std::string, std::string> flag_of{
      {"a_km", "--a-km"}, {"e", "--e"}, {"i_deg", "--i-deg"}, {"h_deg", "--h-deg"}, {"g_deg", "--g-deg"},
      {"sun_longitude_deg", "--theta-deg"}, {"srp acceleration R_c", "--srp-accel"}, {"q_max_C_kg", "--q-max"},
      {"hold", "--hold"}, {"orbits", "--orbits"}, {"orbits per plan", "--orbits-per-plan"},
      {"samples per orbit", "--samples-per-orbit"}};
  const auto it = flag_of.find(error.field());
  return it == flag_of.end() ? error : InputError(it->second, error.value(), error.allowed());
}

}  // namespace qbal::cli

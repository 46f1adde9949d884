#pragma once
// One charge profile as a designer looks at it: q(M) over one orbit as CSV, and a picture of q(M)
// over the held elements' rates per unit charge Gamma_x(M), whose combination u* . Gamma sets the
// sign of q. `qbal eval --hold ... --profile FILE` and `qbal figures` (hold_profile) draw it alike.
#include <filesystem>
#include <string>
#include <vector>

#include "qbal/charge_profile.hpp"
#include "qbal/environment.hpp"
#include "qbal/orbit.hpp"
#include "qbal/peak.hpp"

namespace qbal::cli {

// What the CSV preamble and the picture's title say besides the numbers.
struct ProfileDescription {
  std::string caption;                     // the first line, e.g. "least-peak switched charge q(M) ..."
  std::vector<std::string> setting_lines;  // the orbit, the constants, the date, the model: one line each
  std::string footnote;                    // the picture's bottom line after "qbal VERSION · "
};

// The setting lines of a profile solved at `orbit` over `window`: the orbit (after "`source`: " when
// given, e.g. "optimum of problems/x.toml"), R_c and the sun longitude (where over the window the
// peak is largest), and the model with the profile's objective.
std::vector<std::string> profile_setting_lines(const ChargeProfile& profile, const Orbit& orbit,
                                               const Environment& env, const SunWindow& window,
                                               const std::string& source = "");

// The switches of q(M), in degrees of mean anomaly, ascending.
std::vector<double> switch_anomalies_deg(const ChargeProfile& profile);

// Rows: every 0.5 deg of mean anomaly from 0 to 360 deg, and each switch twice (the charge just
// before it, then just after), in order of M; columns M_deg, q_C_kg, and Gamma_x in SI per C/kg for
// each held x. The preamble (# lines) names the peak, the switches, the units and `env`. Throws
// InternalError when the profile's status is not ok (there is no q(M) to write).
std::string profile_csv(const ChargeProfile& profile, const Orbit& orbit, const Environment& env,
                        const ProfileDescription& description);

// The gnuplot script drawing `csv` (written by profile_csv for the same profile) into `png` and
// `svg`: q(M) against the left axis, each held Gamma_x divided by its largest |Gamma_x| along the
// orbit against the right one, the switches dotted, an arc too narrow to see labelled.
std::string profile_script(const ChargeProfile& profile, const Orbit& orbit, const Environment& env,
                           const ProfileDescription& description, const std::filesystem::path& csv, const std::filesystem::path& png,
                           const std::filesystem::path& svg);

}  // namespace qbal::cli

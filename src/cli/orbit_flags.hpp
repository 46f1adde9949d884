#pragma once
// The flags that name one orbit and its setting, shared by `qbal eval` and `qbal propagate`:
// --preset (the paper's LEO or GSO case), --a-km, --e, --i-deg, --h-deg, --g-deg, --srp-accel,
// --dipole and --theta-deg, read in edge units (km, deg) and checked as every front checks them;
// and --hold and --charge, the charge profile they ask for.
#include <CLI/CLI.hpp>
#include <string>

#include "qbal/charge_profile.hpp"
#include "qbal/environment.hpp"
#include "qbal/errors.hpp"
#include "qbal/orbit.hpp"
#include "qbal/peak.hpp"

namespace qbal::cli {

struct OrbitFlags {
  std::string preset;
  std::string dipole = "earth";
  double a_km = 0, e = 0, i_deg = 0, h_deg = 0, g_deg = 0, srp_accel = 0;
  std::string theta = "0";
};

// Registers the flags on `cmd`; `theta_help` says what --theta-deg means to the verb (a date, or a
// window of them).
void add_orbit_flags(CLI::App& cmd, OrbitFlags& flags, const std::string& theta_help);

struct OrbitSetting {
  Orbit orbit;
  Environment env;   // the dipole and R_c as given, the other constants their defaults
  SunWindow window;  // --theta-deg: one date (lo == hi) or a window
};

// What the flags name: a preset fills a, i, R_c and th, explicit flags override it, e, h and g are
// always needed. Throws InputError naming the flag (a missing one, an unknown preset, a value
// outside its element's domain).
OrbitSetting read_orbit_flags(const CLI::App& cmd, const OrbitFlags& flags);

// `error` with the field named as the user typed it (--a-km, --theta-deg) where the library names
// it as problem files do (a_km, sun_longitude_deg); unchanged for other fields.
InputError with_flag_names(const InputError& error);

// --hold and --charge as eval and propagate read them: the set and the family, refused together
// (naming --hold) when no charge of the family holds the set.
struct HoldFlags {
  HeldSet held;
  ChargeFamily family;
};
HoldFlags read_hold_flags(const std::string& hold, const std::string& charge);

// Runs `step`, its InputError renamed by with_flag_names.
template <class Step>
auto naming_flags(const Step& step) {
  try {
    return step();
  } catch (const InputError& e) {
    throw with_flag_names(e);
  }
}

}  // namespace qbal::cli

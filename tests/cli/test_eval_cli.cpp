// `qbal eval` as a user runs it: the binary at QBAL_CLI, its stdout, stderr and exit status.
// The numbers it prints are checked against the library's evaluate() on the same request.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "cli/workflow_cli.hpp"
#include "qbal/evaluation.hpp"

namespace {

using nlohmann::json;
using qbal::units::deg_to_rad;
using workflow_cli::CliRun;
using workflow_cli::qbal;

json qbal_json(const std::vector<std::string>& args) {
  std::vector<std::string> with_json = args;
  with_json.push_back("--json");
  const CliRun run = qbal(with_json);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.err, "");
  return json::parse(run.out);
}

void expect_close(const json& value, double expected) {
  ASSERT_TRUE(value.is_number()) << value;
  EXPECT_NEAR(value.get<double>(), expected, 1e-14 * std::abs(expected)) << value;
}

void expect_charge(const json& value, const qbal::Charge& expected) {
  if (expected.q_C_kg) expect_close(value, *expected.q_C_kg);
  else EXPECT_TRUE(value.is_null()) << value;
}

void expect_rate(const json& value, const std::optional<double>& expected) {
  if (expected) expect_close(value, *expected);
  else EXPECT_TRUE(value.is_null()) << value;
}

// Every key of the contract, with the values the library computes for the same request.
void expect_contract(const json& j, const qbal::EvaluationRequest& rq) {
  const qbal::Evaluation ev = qbal::evaluate(rq);
  EXPECT_EQ(j.at("model"), std::string(qbal::to_string(rq.law_set)));
  EXPECT_EQ(j.at("dipole"), std::string(qbal::to_string(rq.env.dipole)));
  const json& o = j.at("orbit");
  expect_close(o.at("a_km"), rq.orbit.a_m / 1e3);
  EXPECT_EQ(o.at("e").get<double>(), rq.orbit.e);
  expect_close(o.at("i_deg"), qbal::units::rad_to_deg(rq.orbit.i_rad));
  expect_close(o.at("h_deg"), qbal::units::rad_to_deg(rq.orbit.h_rad));
  expect_close(o.at("g_deg"), qbal::units::rad_to_deg(rq.orbit.g_rad));
  ASSERT_TRUE(j.at("sun_longitude_deg").is_array());
  ASSERT_EQ(j.at("sun_longitude_deg").size(), 2u);
  EXPECT_NEAR(j.at("sun_longitude_deg")[0].get<double>(), qbal::units::rad_to_deg(rq.window.lo_rad), 1e-12);
  EXPECT_NEAR(j.at("sun_longitude_deg")[1].get<double>(), qbal::units::rad_to_deg(rq.window.hi_rad), 1e-12);
  expect_rate(j.at("srp_rates").at("hdot"), ev.srp_hdot_rad_s);
  expect_rate(j.at("srp_rates").at("gdot"), ev.srp_gdot_rad_s);
  expect_rate(j.at("lorentz_rates_per_q").at("hdot"), ev.lorentz_hdot_rad_s_per_C_kg);
  expect_rate(j.at("lorentz_rates_per_q").at("gdot"), ev.lorentz_gdot_rad_s_per_C_kg);
  expect_charge(j.at("q_h"), ev.at_lo.q_h);
  expect_charge(j.at("q_g"), ev.at_lo.q_g);
  expect_charge(j.at("peak").at("q_h"), ev.peak.q_h);
  expect_charge(j.at("peak").at("q_g"), ev.peak.q_g);
  expect_charge(j.at("peak").at("q"), ev.peak.q);
  EXPECT_EQ(j.at("q_max").get<double>(), rq.q_max_C_kg);
  EXPECT_EQ(j.at("feasible").get<bool>(), ev.feasible);
  EXPECT_EQ(j.at("srp_drift").at("vanishes").get<bool>(), ev.srp_drift_vanishes);
  expect_rate(j.at("srp_drift").at("scale_C_kg"), ev.srp_scale_C_kg);
  expect_rate(j.at("srp_drift").at("noise_floor_C_kg"),
              ev.srp_scale_C_kg ? std::optional<double>(1e-6 * *ev.srp_scale_C_kg) : std::nullopt);
  EXPECT_EQ(j.at("status").at("q_h"), std::string(qbal::to_string(ev.peak.q_h.status)));
  EXPECT_EQ(j.at("status").at("q_g"), std::string(qbal::to_string(ev.peak.q_g.status)));
  EXPECT_EQ(j.at("environment").at("srp_accel_m_s2").get<double>(), rq.env.srp_accel_m_s2);
}

qbal::EvaluationRequest request(double a_km, double e, double i_deg, double h_deg, double g_deg,
                                double srp_accel = 9.2e-5, qbal::SunWindow window = qbal::SunWindow::at(0.0)) {
  qbal::EvaluationRequest rq;
  rq.orbit = qbal::orbit_from_km_deg(a_km, e, i_deg, h_deg, g_deg);
  rq.env.srp_accel_m_s2 = srp_accel;
  rq.window = window;
  return rq;
}

// ---------------------------------------------------------------------------------------------

TEST(EvalCli, JsonContractOnALeoOrbit) {
  const json j = qbal_json({"eval", "--preset", "leo", "--e", "0.05", "--h-deg", "40", "--g-deg", "63"});
  expect_contract(j, request(7100.0, 0.05, 45.0, 40.0, 63.0));
  EXPECT_TRUE(j.at("feasible").get<bool>());
  EXPECT_EQ(j.at("dipole"), "earth");
}

TEST(EvalCli, JsonContractForEveryModelAndPolarity) {
  for (const char* model : {"secular", "paper", "quadrature"}) {
    for (const char* dipole : {"earth", "paper"}) {
      SCOPED_TRACE(std::string(model) + " / " + dipole);
      const json j = qbal_json({"eval", "--preset", "leo", "--e", "0.05", "--h-deg", "40.1070456591576",
                                "--g-deg", "63.0253574036321", "--model", model, "--dipole", dipole});
      auto rq = request(7100.0, 0.05, 45.0, 40.1070456591576, 63.0253574036321);
      rq.law_set = qbal::parse_law_set(model);
      rq.env.dipole = qbal::parse_dipole_polarity(dipole);
      expect_contract(j, rq);
    }
  }
}

// The worked point of shared/physics.md (h = 0.7 rad, g = 1.1 rad), paper polarity, as printed there.
TEST(EvalCli, WorkedPointToSevenDigits) {
  const json j = qbal_json({"eval", "--preset", "leo", "--e", "0.05", "--h-deg", "40.10704565915762", "--g-deg",
                            "63.02535746439057", "--dipole", "paper"});
  const auto seven = [](const json& v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6e", v.get<double>());
    return std::string(buf);
  };
  EXPECT_EQ(seven(j.at("lorentz_rates_per_q").at("hdot")), "-2.134510e-05");
  EXPECT_EQ(seven(j.at("srp_rates").at("gdot")), "-2.209601e-08");
  EXPECT_EQ(seven(j.at("q_h")), "2.480084e-05");
  EXPECT_EQ(seven(j.at("q_g")), "4.707687e-04");
}

TEST(EvalCli, UndefinedChargesAreNullWithAStatus) {
  const json circular = qbal_json({"eval", "--preset", "leo", "--e", "0", "--h-deg", "40", "--g-deg", "63"});
  expect_contract(circular, request(7100.0, 0.0, 45.0, 40.0, 63.0));
  EXPECT_TRUE(circular.at("q_g").is_null());
  EXPECT_TRUE(circular.at("peak").at("q").is_null());
  EXPECT_TRUE(circular.at("q_h").is_number());
  EXPECT_EQ(circular.at("status").at("q_g"), "circular_orbit");
  EXPECT_FALSE(circular.at("feasible").get<bool>());

  for (const char* model : {"secular", "paper", "quadrature"}) {
    SCOPED_TRACE(model);
    const json equatorial =
        qbal_json({"eval", "--preset", "gso", "--i-deg", "0", "--e", "0.1", "--h-deg", "40", "--g-deg", "63", "--model", model});
    EXPECT_TRUE(equatorial.at("q_h").is_null());
    EXPECT_TRUE(equatorial.at("q_g").is_null());
    EXPECT_TRUE(equatorial.at("peak").at("q_h").is_null());
    EXPECT_EQ(equatorial.at("status").at("q_h"), "equatorial_orbit");
    EXPECT_EQ(equatorial.at("status").at("q_g"), "equatorial_orbit");
  }
}

TEST(EvalCli, PresetsFillThePapersCasesAndFlagsOverrideThem) {
  expect_contract(qbal_json({"eval", "--preset", "gso", "--e", "0.3", "--h-deg", "90", "--g-deg", "45"}),
                  request(42160.0, 0.3, 45.0, 90.0, 45.0, 4.2e-5));
  expect_contract(qbal_json({"eval", "--preset", "gso", "--e", "0.3", "--h-deg", "90", "--g-deg", "45", "--a-km",
                             "43000", "--i-deg", "30", "--srp-accel", "1e-5", "--theta-deg", "0:90", "--q-max", "0.5"}),
                  [] {
                    auto rq = request(43000.0, 0.3, 30.0, 90.0, 45.0, 1e-5, {0.0, deg_to_rad(90.0)});
                    rq.q_max_C_kg = 0.5;
                    return rq;
                  }());
  // Without a preset every element and R_c must be given.
  expect_contract(qbal_json({"eval", "--a-km", "8000", "--e", "0.2", "--i-deg", "100", "--h-deg", "10", "--g-deg",
                             "20", "--srp-accel", "5e-6"}),
                  request(8000.0, 0.2, 100.0, 10.0, 20.0, 5e-6));
}

TEST(EvalCli, SunLongitudeWindow) {
  const std::vector<std::string> base{"eval", "--preset", "leo", "--e", "0.05", "--h-deg", "40", "--g-deg", "63"};
  auto with = [&](std::string theta) {
    auto args = base;
    args.insert(args.end(), {"--theta-deg", theta});
    return qbal_json(args);
  };
  expect_contract(with("10:200"), request(7100.0, 0.05, 45.0, 40.0, 63.0, 9.2e-5, {deg_to_rad(10.0), deg_to_rad(200.0)}));
  expect_contract(with("350:370"), request(7100.0, 0.05, 45.0, 40.0, 63.0, 9.2e-5, {deg_to_rad(350.0), deg_to_rad(370.0)}));
  expect_contract(with("0:360"), request(7100.0, 0.05, 45.0, 40.0, 63.0, 9.2e-5, qbal::SunWindow::full_year()));
  const json date = with("75");
  expect_contract(date, request(7100.0, 0.05, 45.0, 40.0, 63.0, 9.2e-5, qbal::SunWindow::at(deg_to_rad(75.0))));
  // A single date: the peak is the charge itself.
  EXPECT_NEAR(date.at("peak").at("q_h").get<double>(), std::abs(date.at("q_h").get<double>()), 1e-20);
}

// ---------------------------------------------------------------------------------------------
// Bad input: exit 2, nothing on stdout, exactly one line on stderr with field, value and what is allowed.

// `changes` replaces the value of a flag of a valid LEO request, or adds the flag.
void expect_bad_input(const std::vector<std::pair<std::string, std::string>>& changes,
                      const std::vector<std::string>& must_mention) {
  std::vector<std::pair<std::string, std::string>> flags{
      {"--preset", "leo"}, {"--e", "0.05"}, {"--h-deg", "40"}, {"--g-deg", "63"}};
  std::string shown;
  for (const auto& [flag, value] : changes) {
    const auto it = std::find_if(flags.begin(), flags.end(), [&](const auto& f) { return f.first == flag; });
    if (it != flags.end()) it->second = value;
    else flags.emplace_back(flag, value);
    shown += flag + " " + value + " ";
  }
  std::vector<std::string> args{"eval"};
  for (const auto& [flag, value] : flags) args.insert(args.end(), {flag, value});
  const CliRun run = qbal(args);
  SCOPED_TRACE(shown + "-> " + run.err);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(run.out, "");
  ASSERT_FALSE(run.err.empty());
  EXPECT_EQ(run.err.back(), '\n');
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1);
  for (const auto& part : must_mention) EXPECT_NE(run.err.find(part), std::string::npos) << "missing: " << part;
}

TEST(EvalCli, BadInputNamesFieldValueAndWhatIsAllowed) {
  expect_bad_input({{"--e", "abc"}}, {"--e", "abc", "a number"});
  expect_bad_input({{"--a-km", "7100km"}}, {"--a-km", "7100km", "a number"});
  expect_bad_input({{"--e", "1.2"}}, {"--e", "1.2", "[0, 1)"});
  expect_bad_input({{"--e", "1"}}, {"--e", "1", "[0, 1)"});
  expect_bad_input({{"--e", "-0.1"}}, {"--e", "-0.1", "[0, 1)"});
  expect_bad_input({{"--e", "nan"}}, {"--e", "nan", "[0, 1)"});
  expect_bad_input({{"--h-deg", "inf"}}, {"--h-deg", "inf", "finite"});
  expect_bad_input({{"--i-deg", "190"}}, {"--i-deg", "190", "[0, 180] deg"});
  expect_bad_input({{"--model", "exact"}}, {"--model", "exact", "\"secular\"", "\"paper\"", "\"quadrature\""});
  expect_bad_input({{"--dipole", "south"}}, {"--dipole", "south", "\"earth\"", "\"paper\""});
  expect_bad_input({{"--preset", "meo"}}, {"--preset", "meo", "\"leo\"", "\"gso\""});
  expect_bad_input({{"--theta-deg", "10:5"}}, {"--theta-deg", "10:5", "lo <= hi"});
  expect_bad_input({{"--theta-deg", "0:400"}}, {"--theta-deg", "0:400", "at most 360"});
  expect_bad_input({{"--theta-deg", "north"}}, {"--theta-deg", "north", "LO:HI"});
  expect_bad_input({{"--a-km", "6000"}}, {"--a-km", "6000", "Earth's radius"});
  expect_bad_input({{"--e", "0.2"}}, {"--a-km", "7100", "Earth's radius", "5680"});  // perigee 5680 km
  expect_bad_input({{"--q-max", "0"}}, {"--q-max", "0", "> 0"});
  expect_bad_input({{"--srp-accel", "-1"}}, {"--srp-accel", "-1", "[0, 1]"});
  expect_bad_input({{"--model", "quadrature"}, {"--quadrature-average", "median"}},
                   {"--quadrature-average", "median", "\"mean\""});
  // Was silently ignored with the other law sets.
  expect_bad_input({{"--quadrature-average", "true"}}, {"--quadrature-average", "true", "only with --model quadrature"});
  expect_bad_input({{"--model", "paper"}, {"--quadrature-average", "mean"}},
                   {"--quadrature-average", "mean", "--model paper"});
}

TEST(EvalCli, MissingElementNamesTheFlag) {
  const CliRun run = qbal({"eval", "--preset", "leo", "--h-deg", "40", "--g-deg", "63"});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(run.out, "");
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1);
  EXPECT_NE(run.err.find("--e"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("missing"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("0 <= e < 1"), std::string::npos) << run.err;
  const CliRun no_preset = qbal({"eval", "--e", "0.1", "--h-deg", "40", "--g-deg", "63", "--i-deg", "45"});
  EXPECT_EQ(no_preset.exit_code, 2);
  EXPECT_NE(no_preset.err.find("--a-km"), std::string::npos) << no_preset.err;
}

// ---------------------------------------------------------------------------------------------

TEST(EvalCli, TableNamesUnitsAndPolarity) {
  const CliRun earth = qbal({"eval", "--preset", "leo", "--e", "0.05", "--h-deg", "40", "--g-deg", "63", "--theta-deg", "0:360"});
  ASSERT_EQ(earth.exit_code, 0) << earth.err;
  EXPECT_EQ(earth.err, "");
  // The header names the model as every other output does (describe_model).
  const std::string header = earth.out.substr(0, earth.out.find('\n'));
  const std::string model = " eval · model: secular; dipole: earth (m = -z); shadow: none; objective: "
                            "larger_single_element_charge";
  EXPECT_TRUE(header.starts_with("qbal ") && header.ends_with(model)) << header;
  for (const char* part : {"km", "deg", "m/s^2", "rad/s", "C/kg", "[0, 360] deg", "FEASIBLE"})
    EXPECT_NE(earth.out.find(part), std::string::npos) << "missing \"" << part << "\" in\n" << earth.out;
  const CliRun paper = qbal({"eval", "--preset", "leo", "--e", "0", "--h-deg", "40", "--g-deg", "63", "--dipole", "paper"});
  ASSERT_EQ(paper.exit_code, 0) << paper.err;
  for (const char* part : {"dipole: paper (m = +z)", "circular_orbit", "NOT FEASIBLE"})
    EXPECT_NE(paper.out.find(part), std::string::npos) << "missing \"" << part << "\" in\n" << paper.out;
}

// The drift a designer reads beside the SI one: deg/yr, the rad/s row converted with a Julian year.
TEST(EvalCli, TheTableGivesTheSrpDriftInDegreesPerYearToo) {
  const CliRun run = qbal({"eval", "--preset", "leo", "--e", "0.05", "--h-deg", "40", "--g-deg", "63"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto row = [&](const std::string& label) {
    const std::size_t at = run.out.find(label);
    EXPECT_NE(at, std::string::npos) << label << " in\n" << run.out;
    std::istringstream values(run.out.substr(at + label.size(), run.out.find('\n', at) - at - label.size()));
    double h = 0.0, g = 0.0;
    values >> h >> g;
    return std::pair{h, g};
  };
  const auto [h_rad_s, g_rad_s] = row("SRP rate (rad/s, at lo)");
  const auto [h_deg_yr, g_deg_yr] = row("SRP rate (deg/yr, at lo)");
  constexpr double seconds_per_julian_year = 365.25 * 86400.0;
  EXPECT_NEAR(h_deg_yr, h_rad_s * 180.0 / M_PI * seconds_per_julian_year, 1e-5 * std::abs(h_deg_yr));
  EXPECT_NEAR(g_deg_yr, g_rad_s * 180.0 / M_PI * seconds_per_julian_year, 1e-5 * std::abs(g_deg_yr));
  EXPECT_NE(h_deg_yr, 0.0);
}

// e typed as -0 is the circular orbit it means, shown as 0 in the table and the JSON alike.
TEST(EvalCli, AnEccentricityTypedAsMinusZeroIsShownAsZero) {
  const std::vector<std::string> args = {"eval", "--preset", "leo", "--e", "-0", "--h-deg", "40", "--g-deg", "63"};
  const CliRun table = qbal(args);
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("e = 0, "), std::string::npos) << table.out;
  // No token of the text is a negative zero: "-0", "-0.000000e+00" (tokens end at spaces and = , ( ) [ ]).
  std::string token;
  for (const char c : table.out + "\n") {
    if (std::string_view(" \n=,()[]").find(c) == std::string_view::npos) {
      token += c;
      continue;
    }
    EXPECT_FALSE(token.starts_with("-0") && token.find_first_not_of("-0.e+") == std::string::npos) << token;
    token.clear();
  }
  std::vector<std::string> with_json = args;
  with_json.push_back("--json");
  const json record = qbal_json(with_json);
  EXPECT_FALSE(std::signbit(record.at("orbit").at("e").get<double>())) << record.at("orbit").dump();
}

// The README's second example: g's SRP drift vanishes at that orbit and date, and its 4.3e-18 C/kg
// is rounding. The table says so beside FEASIBLE, the JSON flags it, and a window does not.
TEST(EvalCli, AZeroOfTheSrpDriftIsNamedNotReportedAsACharge) {
  const std::vector<std::string> args = {"eval", "--preset", "gso", "--e", "0.3", "--h-deg", "90", "--g-deg", "0",
                                         "--model", "paper", "--dipole", "paper"};
  const CliRun table = qbal(args);
  ASSERT_EQ(table.exit_code, 0) << table.err;
  for (const char* part : {"FEASIBLE\nnote: the SRP drift vanishes here: ", "at or below the noise floor",
                           "a window of dates (--theta-deg LO:HI)"})
    EXPECT_NE(table.out.find(part), std::string::npos) << "missing \"" << part << "\" in\n" << table.out;
  const json j = qbal_json(args);
  EXPECT_TRUE(j.at("srp_drift").at("vanishes").get<bool>());
  EXPECT_LE(j.at("peak").at("q").get<double>(), j.at("srp_drift").at("noise_floor_C_kg").get<double>());
  std::vector<std::string> windowed = args;
  windowed.insert(windowed.end(), {"--theta-deg", "0:30"});
  EXPECT_FALSE(qbal_json(windowed).at("srp_drift").at("vanishes").get<bool>());
  EXPECT_EQ(qbal(windowed).out.find("vanishes"), std::string::npos);
}

// With --shadow the JSON keeps the lit peak's srp_drift (its "peak" block is the lit one), the
// same as without the shadow, and adds the shadow block beside it.
TEST(EvalCli, TheSrpDriftFlagWithAShadowIsTheLitPeaksOne) {
  const std::vector<std::string> args = {"eval", "--preset", "leo", "--e", "0.05", "--h-deg", "40", "--g-deg", "63"};
  std::vector<std::string> shadowed = args;
  shadowed.insert(shadowed.end(), {"--shadow", "cylindrical"});
  const json lit = qbal_json(args), dark = qbal_json(shadowed);
  EXPECT_EQ(dark.at("srp_drift"), lit.at("srp_drift"));
  EXPECT_EQ(dark.at("shadow").at("model"), "cylindrical");
}

}  // namespace

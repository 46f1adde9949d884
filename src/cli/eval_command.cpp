// qbal eval: one orbit, one law set, the balancing charges and their exact seasonal peaks.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>
#include <tuple>
#include <vector>

#include "commands.hpp"
#include "typed_option.hpp"
#include "hold_output.hpp"
#include "orbit_flags.hpp"
#include "output.hpp"
#include "profile_picture.hpp"
#include "shadow_output.hpp"
#include "summary_json.hpp"
#include "workflow_outputs.hpp"
#include "qbal/errors.hpp"
#include "qbal/evaluation.hpp"
#include "qbal/objective.hpp"
#include "qbal/problem.hpp"
#include "qbal/vanishing_drift.hpp"

namespace qbal::cli {

namespace {

struct EvalOptions {
  OrbitFlags orbit;
  std::string model = "secular";
  std::string quadrature_average = "mean";
  double q_max = technology_limit_C_kg;
  bool json = false;
  std::string hold;  // with --hold: the charge profile holding these elements
  std::string charge = "switched";
  std::string shadow = "none";
  std::string profile_file;  // with --hold: q(M) as CSV here, its picture beside it
};

// --profile's FILE: a CSV name, so that the picture's names beside it (.png, .svg) follow from it.
// ".csv" alone is a name with no extension, as for any dot file.
std::filesystem::path profile_csv_path(const std::string& typed) {
  const std::filesystem::path path(typed);
  if (path.extension() != ".csv")
    throw InputError("--profile", typed, "a file name NAME.csv (the picture goes beside it, as NAME.png and NAME.svg)");
  for (const char* extension : {".csv", ".png", ".svg"}) {
    const std::filesystem::path file = std::filesystem::path(path).replace_extension(extension);
    if (std::filesystem::is_directory(file))
      throw InputError("--profile", typed, fmt::format("a name whose files are free to write ({} is a directory)",
                                                       file.string()));
  }
  return path;
}

// q(M) as CSV at `csv_path`, its picture beside it; all three written or none. Returns their paths.
std::vector<std::filesystem::path> write_profile(const std::filesystem::path& csv_path, const ChargeProfile& p,
                                                 const EvaluationRequest& rq) {
  const ProfileDescription description{
      fmt::format("least-peak {} charge q(M) holding {}, along one orbit", to_string(p.family), p.held.to_string()),
      profile_setting_lines(p, rq.orbit, rq.env, rq.window), fmt::format("data in {}", csv_path.filename().string())};
  const std::filesystem::path directory = csv_path.has_parent_path() ? csv_path.parent_path() : ".";
  // The directory is checked here, so that a refusal shows the name as typed.
  std::optional<StagedOutputs> staged;
  try {
    staged.emplace(directory, "--profile");
  } catch (const InputError& e) {
    throw InputError("--profile", csv_path.string(), fmt::format("a file in {}", e.allowed()));
  }
  StagedOutputs& outputs = *staged;
  const std::string name = csv_path.filename().string(), stem = csv_path.stem().string();
  const std::string csv = profile_csv(p, rq.orbit, rq.env, description);
  outputs.add(name, csv);
  outputs.render(profile_script(p, rq.orbit, rq.env, description, outputs.scratch_file(name, csv),
                                outputs.picture(stem + ".png"), outputs.picture(stem + ".svg")));
  return outputs.commit();
}

nlohmann::json charge_json(const Charge& c) { return json_or_null(c.q_C_kg); }

void print_json(const Evaluation& ev, const std::optional<ShadowEvaluation>& shadow) {
  const auto& rq = ev.request;
  nlohmann::json status{{"q_h", to_string(ev.peak.q_h.status)}, {"q_g", to_string(ev.peak.q_g.status)}};
  std::string message;
  for (const auto& [name, element, st] : {std::tuple{"q_h", "h", ev.peak.q_h.status}, std::tuple{"q_g", "g", ev.peak.q_g.status}})
    if (st != ChargeStatus::ok) message += fmt::format("{}{}: {}", message.empty() ? "" : "; ", name, describe(st, element));
  status["message"] = message.empty() ? "all charges defined" : message;
  nlohmann::json out{
      {"qbal_version", QBAL_VERSION},
      {"model", to_string(rq.law_set)},
      {"dipole", to_string(rq.env.dipole)},
      {"orbit", orbit_json(rq.orbit)},
      {"sun_longitude_deg", {degrees_shown(rq.window.lo_rad), degrees_shown(rq.window.hi_rad)}},
      {"srp_rates", {{"hdot", json_or_null(ev.srp_hdot_rad_s)}, {"gdot", json_or_null(ev.srp_gdot_rad_s)}}},
      {"lorentz_rates_per_q",
       {{"hdot", json_or_null(ev.lorentz_hdot_rad_s_per_C_kg)}, {"gdot", json_or_null(ev.lorentz_gdot_rad_s_per_C_kg)}}},
      {"q_h", charge_json(ev.at_lo.q_h)},
      {"q_g", charge_json(ev.at_lo.q_g)},
      {"peak", {{"q_h", charge_json(ev.peak.q_h)}, {"q_g", charge_json(ev.peak.q_g)}, {"q", charge_json(ev.peak.q)}}},
      {"q_max", rq.q_max_C_kg},
      {"feasible", ev.feasible},
      {"srp_drift", srp_drift_json(ev.srp_drift_vanishes, ev.srp_scale_C_kg)},
      {"status", status},
      {"units",
       {{"srp_rates", "rad/s (at the window's first longitude)"},
        {"lorentz_rates_per_q", "rad/s per C/kg"},
        {"charges", "C/kg"},
        {"angles", "deg"},
        {"lengths", "km"}}},
      {"environment", environment_json(rq.env)}};
  if (rq.law_set == LawSet::quadrature)
    out["quadrature_average"] = rq.quadrature.over == AnomalyAverage::mean ? "mean_anomaly" : "true_anomaly";
  // Named even when off: every output says which shadow model its numbers assume.
  out["shadow"] = shadow ? shadow_json(*shadow) : nlohmann::json{{"model", to_string(ShadowModel::none)}};
  fmt::print("{}\n", json_text(out, 2));
}

void print_table(const Evaluation& ev, const std::optional<ShadowEvaluation>& shadow) {
  const auto& rq = ev.request;
  const auto& o = rq.orbit;
  // The table judges feasibility by the larger of the constant charges q_h and q_g: that is its objective.
  fmt::print("qbal {} eval · {}\n", QBAL_VERSION,
             describe_model(rq.law_set, rq.env.dipole, shadow ? shadow->model : ShadowModel::none,
                            larger_single_element_charge_key));
  fmt::print("orbit: {}\n", orbit_text(o));
  fmt::print("sun longitude window: [{}, {}] deg · R_c = {} m/s^2\n\n", degrees_shown(rq.window.lo_rad),
             degrees_shown(rq.window.hi_rad), rq.env.srp_accel_m_s2);
  constexpr auto row = "{:<34}{:>20}{:>20}\n";
  fmt::print(row, "quantity", "node h", "perigee g");
  fmt::print(row, "SRP rate (rad/s, at lo)", format_optional(ev.srp_hdot_rad_s),
             format_optional(ev.srp_gdot_rad_s));
  const auto in_deg_per_year = [](const std::optional<double>& rate) {
    return rate ? fmt::format("{:.6g}", deg_per_year(*rate)) : std::string("undefined");
  };
  fmt::print(row, "SRP rate (deg/yr, at lo)", in_deg_per_year(ev.srp_hdot_rad_s), in_deg_per_year(ev.srp_gdot_rad_s));
  fmt::print(row, "Lorentz rate per q (rad/s/(C/kg))", format_optional(ev.lorentz_hdot_rad_s_per_C_kg),
             format_optional(ev.lorentz_gdot_rad_s_per_C_kg));
  fmt::print(row, "balancing q (C/kg, at lo)", format_charge(ev.at_lo.q_h), format_charge(ev.at_lo.q_g));
  fmt::print(row, "peak |q| over window (C/kg)", format_charge(ev.peak.q_h), format_charge(ev.peak.q_g));
  fmt::print("\npeak q = {}{} · limit q_max = {} C/kg · {}\n", format_charge(ev.peak.q), ev.peak.q.q_C_kg ? " C/kg" : "",
             rq.q_max_C_kg,
             ev.feasible ? "FEASIBLE" : "NOT FEASIBLE");
  if (ev.srp_drift_vanishes)
    fmt::print("note: {}\n", describe_vanishing_drift(*ev.peak.q.q_C_kg, *ev.srp_scale_C_kg, "--theta-deg LO:HI"));
  for (const auto& [element, st] : {std::pair{"h", ev.peak.q_h.status}, std::pair{"g", ev.peak.q_g.status}})
    if (st != ChargeStatus::ok) fmt::print("note: q_{} {}\n", element, describe(st, element));
  if (shadow) print_shadow_block(*shadow);
}

void run_eval(const CLI::App& cmd, const EvalOptions& opt) {
  EvaluationRequest rq;
  rq.law_set = parse_law_set(opt.model, "--model");
  if (opt.quadrature_average == "true") rq.quadrature.over = AnomalyAverage::true_anomaly;
  else if (opt.quadrature_average != "mean")
    throw InputError("--quadrature-average", opt.quadrature_average, "\"mean\" (time average) or \"true\" (true anomaly)");
  // The other law sets are time averages by construction: the flag would change nothing, silently.
  if (cmd.count("--quadrature-average") > 0 && rq.law_set != LawSet::quadrature)
    throw InputError("--quadrature-average", opt.quadrature_average,
                     fmt::format("only with --model quadrature (--model {} is a time average by construction)",
                                 to_string(rq.law_set)));
  const OrbitSetting setting = read_orbit_flags(cmd, opt.orbit);
  rq.orbit = setting.orbit;
  rq.env = setting.env;
  rq.window = setting.window;
  rq.q_max_C_kg = opt.q_max;
  const ShadowModel shadow_model = parse_shadow_model(opt.shadow, "--shadow");
  if (const auto why = shadow_charges_refusal(rq.law_set, shadow_model, "--shadow {}"))
    throw InputError("--model", opt.model, *why);
  const Evaluation ev = naming_flags([&] { return evaluate(rq); });
  // Solved before anything is printed: a refused --hold leaves no half-written output.
  std::optional<ShadowEvaluation> shadow;
  if (shadow_model != ShadowModel::none) shadow = evaluate_shadow(rq, shadow_model);
  std::optional<ChargeProfile> profile;
  if (cmd.count("--hold") > 0) {  // given, even empty: an empty --hold is refused, not ignored
    if (opt.json) throw InputError("--hold", opt.hold, "text output only for now: drop --json");
    const auto [held, family] = read_hold_flags(opt.hold, opt.charge);
    profile = peak_charge_profile(rq.orbit, rq.env, held, family, rq.window, shadow_model);
  }
  std::vector<std::filesystem::path> written;
  if (cmd.count("--profile") > 0) {
    const std::filesystem::path csv_path = profile_csv_path(opt.profile_file);
    if (!profile)
      throw InputError("--profile", opt.profile_file, "with --hold, which names the elements the profile holds");
    if (profile->status != ProfileStatus::ok)
      throw InputError("--hold", opt.hold,
                       fmt::format("a set with a history to write to --profile {} (here it is {}: {})", opt.profile_file,
                                   to_string(profile->status), profile->reason));
    written = write_profile(csv_path, *profile, rq);
  }
  if (opt.json) print_json(ev, shadow);
  else print_table(ev, shadow);
  if (profile) print_hold_profile(*profile);
  if (!written.empty()) {
    std::vector<std::string> names;
    for (const auto& path : written) names.push_back(path.string());
    fmt::print("  wrote {}: q(M) (C/kg) with the held rates per unit charge\n",
               fmt::join(names, ", "));
  }
}

}  // namespace

void register_eval_command(CLI::App& app) {
  auto opt = std::make_shared<EvalOptions>();
  CLI::App* cmd = app.add_subcommand(
      "eval",
      "Evaluate one orbit: SRP and Lorentz rates of h and g, the balancing charges q_h and q_g (C/kg) at the\n"
      "sun's longitude, and their exact peaks over a window of longitude. Example:\n"
      "  qbal eval --preset leo --e 0.05 --h-deg 40 --g-deg 63 --theta-deg 0:360\n"
      "Presets fill the paper's cases (leo: a 7100 km, R_c 9.2e-5 m/s^2; gso: a 42160 km, R_c 4.2e-5 m/s^2;\n"
      "both i 45 deg, th 0 deg); explicit flags override them.");
  add_orbit_flags(*cmd, opt->orbit, "sun true longitude T, or a window LO:HI (deg); default 0");
  cmd->add_option("--model", opt->model, "secular (time averages, default) | paper (as printed) | quadrature (numerical)");
  cmd->add_option("--quadrature-average", opt->quadrature_average,
                  "with --model quadrature: mean (time average, default) | true (uniform in true anomaly)");
  add_number_option(*cmd, "--q-max", opt->q_max, "technology limit on |q| (C/kg), default 0.03",
                    q_max_allowed);
  cmd->add_flag("--json", opt->json, "print one JSON object instead of the table");
  cmd->add_option("--hold", opt->hold,
                  "elements to hold, e.g. h,g: prints the least-peak charge profile (at the window's peak)");
  cmd->add_option("--charge", opt->charge, "with --hold: switched (default, any set) | constant (one element)");
  cmd->add_option("--profile", opt->profile_file,
                  "with --hold: write q(M) over one orbit to FILE (CSV: M_deg, q_C_kg and each held element's\n"
                  "rate per unit charge Gamma_x in SI per C/kg) and draw it beside FILE as .png and .svg: q(M)\n"
                  "over the held rates, each scaled to its largest |Gamma_x|, the switches dotted")
      ->type_name("FILE.csv");
  cmd->add_option("--shadow", opt->shadow,
                  "the Earth's shadow: none (default for now: lit all orbit, the paper's model) | cylindrical (SRP\n"
                  "off in the umbra, r . S < 0 and |r x S| < R_E) | conical (umbra and penumbra: SRP scaled by the\n"
                  "visible part of the solar disk). Not none: adds a block with the shadow fraction, the entry and\n"
                  "exit anomalies, SRP's drift of a, e, i, h, g, the balancing charges and their peaks with the\n"
                  "shadow (secular laws: with another --model it is refused); with --hold, the profile is solved\n"
                  "with the shadow");
  cmd->callback([cmd, opt] { run_eval(*cmd, *opt); });
}

}  // namespace qbal::cli

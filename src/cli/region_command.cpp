// qbal region: the intervals of one orbit element in which a problem is feasible, the other
// elements held; boundaries root-found (feasible_region.hpp).
#include <fmt/format.h>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "typed_option.hpp"
#include "qbal/errors.hpp"
#include "qbal/feasible_region.hpp"
#include "output.hpp"
#include "workflow_outputs.hpp"

namespace qbal::cli {

namespace {

// One law evaluation a point; past this the scan is a typo, and its allocation one too.
constexpr std::uint64_t max_scan_points = 10'000'000;

struct RegionCommandOptions {
  std::string file;
  std::string vary;
  std::string range;
  int scan = static_cast<int>(RegionOptions{}.scan_points);
  bool json = false;
};

std::string describe_boundary(const RegionBoundary& b) {
  switch (b.kind) {
    case BoundaryKind::range_end: return "end of the range";
    case BoundaryKind::charge_limit: return "peak charge = q_max";
    case BoundaryKind::perigee_limit: return "perigee at its minimum altitude";
    case BoundaryKind::undefined: return "a place where the charge is undefined";
  }
  throw InternalError("unknown BoundaryKind value");
}

// The objective's peak at a boundary, for the record; empty where undefined.
std::optional<double> peak_at(const Problem& problem, const FeasibleRegion& region, double value) {
  auto x = region.reference;
  x[static_cast<std::size_t>(region.element)] = value;
  return point_feasibility(problem, orbit_at(x)).objective_peak_C_kg;
}

nlohmann::json boundary_json(const Problem& problem, const FeasibleRegion& region, const RegionBoundary& b) {
  const std::optional<double> peak = peak_at(problem, region, b.value);
  return {{"value", to_edge_units(region.element, b.value)},
          {"kind", to_string(b.kind)},
          {"peak_C_kg", json_or_null(peak)}};
}

void print_json(const Problem& problem, const FeasibleRegion& region, const RegionOptions& options) {
  nlohmann::json out = problem_record(problem);
  out["command"] = "region";
  out["vary"] = element_key(region.element);
  out["range"] = {to_edge_units(region.element, region.range.lo), to_edge_units(region.element, region.range.hi)};
  out["held"] = held_elements_json(problem, region.reference, {region.element});
  out["scan_points"] = options.scan_points;
  out["relative_tolerance"] = options.relative_tolerance;
  out["intervals"] = nlohmann::json::array();
  for (const auto& interval : region.intervals)
    out["intervals"].push_back(
        {{"lo", boundary_json(problem, region, interval.lo)}, {"hi", boundary_json(problem, region, interval.hi)}});
  out["units"] = {{"values", element_label(region.element)}, {"peak_C_kg", "C/kg (the objective's peak charge)"}};
  fmt::print("{}\n", json_text(out, 2));
}

void print_text(const Problem& problem, const FeasibleRegion& region, const RegionOptions& options) {
  const Element el = region.element;
  const auto shown = [&](double si) { return fmt::format("{:.12g}", to_edge_units(el, si)); };
  fmt::print("qbal {} region of {} · problem: {} ({})\n", QBAL_VERSION, element_key(el), problem.name, problem.source);
  fmt::print("{} <= q_max = {} C/kg · {}\n", describe_model(problem), problem.constraints.q_max_C_kg,
             describe_window(problem.window));
  fmt::print("held: {}\n", describe_held_elements(problem, region.reference, {el}));
  fmt::print("scanned {} over [{}, {}] with {} points; boundaries root-found to {} relative\n\n", element_label(el),
             shown(region.range.lo), shown(region.range.hi), options.scan_points, options.relative_tolerance);
  if (region.intervals.empty()) {
    fmt::print("feasible nowhere in the range (at the scan's resolution)\n");
    return;
  }
  fmt::print("feasible intervals of {}:\n", element_label(el));
  for (const auto& interval : region.intervals) {
    fmt::print("  [{}, {}]\n", shown(interval.lo.value), shown(interval.hi.value));
    for (const auto& [side, b] : {std::pair{"from", interval.lo}, std::pair{"to", interval.hi}}) {
      const std::optional<double> peak = peak_at(problem, region, b.value);
      fmt::print("      {:<5}{} = {}: {}{}\n", side, element_key(el), shown(b.value), describe_boundary(b),
                 peak ? fmt::format(" (peak {:.9e} C/kg)", *peak) : std::string());
    }
  }
}

void run_region(const RegionCommandOptions& opt) {
  const Problem problem = load_problem(opt.file);
  const Element element = parse_element(opt.vary, "--vary");
  if (opt.scan < 2) throw InputError("--scan", std::to_string(opt.scan), "at least 2 scan points");
  const ElementRange range = varied_range(problem, element, opt.vary, "--vary", opt.range, "--range");
  RegionOptions options;
  options.scan_points = static_cast<std::size_t>(opt.scan);
  const FeasibleRegion region = feasible_region(problem, element, range, options);
  if (opt.json) print_json(problem, region, options);
  else print_text(problem, region, options);
}

}  // namespace

void register_region_command(CLI::App& app) {
  auto opt = std::make_shared<RegionCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "region",
      "The feasible intervals of one orbit element. Within the element's range in the\n"
      "problem, they are where the objective's peak charge is within q_max (and the perigee above its\n"
      "limit), the other elements held: fixed ones at their value, free ones at the midpoint of their\n"
      "range. Boundaries are bracketed on a scan and root-found (TOMS 748) to 1e-12 relative; places\n"
      "where the charge is undefined (e = 0, i = 0 or 180 deg) count as infeasible. A feasible stretch\n"
      "narrower than the scan spacing can be missed.\n"
      "Example:  qbal region problems/leo_paper.toml --vary e");
  add_problem_file(*cmd, opt->file);
  cmd->add_option("--vary", opt->vary, "the element: a_km | e | i_deg | h_deg | g_deg")->required();
  cmd->add_option("--range", opt->range,
                  "LO:HI in the element's units: overrides the problem's range; needed when the element is\n"
                  "fixed in the problem (write --range=-10:10 for a negative LO)");
  add_integer_option(*cmd, "--scan", opt->scan, fmt::format("scan points, ends included (default {})", opt->scan), 2,
                     max_scan_points);
  cmd->add_flag("--json", opt->json, "print one JSON object instead of the text");
  cmd->callback([opt] { run_region(*opt); });
}

}  // namespace qbal::cli

// Every numeric column of a `qbal batch` cases file across the edges of its domain and of the
// doubles (the values of cli/edge_values.hpp), one row per column and value, in evaluate mode and,
// for a box of leo_least_peak.toml solved for the larger single-element charge, in --optimize mode.
// The batch exits 0; each row is good with finite numbers (no inf, no nan in its results.csv
// line), or bad with an error "COLUMN = VALUE is not allowed: ..." naming the column swept and the
// value as typed. Never exit 3 ("please report") or a crash.
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <cstdint>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli/edge_values.hpp"
#include "cli/workflow_cli.hpp"

namespace {

using namespace workflow_cli;
using edge_values::edge_values;
using edge_values::names_a_non_finite;

struct Column {
  std::string name;
  std::vector<double> bounds;  // of the documented domain, each also swept one ulp either side
  bool takes_range = false;    // LO:HI (the window always; the elements with --optimize)
  std::string range_lo = "", range_hi = "";
};

constexpr double earth_radius_km = 6378.137;

struct Row {
  std::string name;  // "COLUMN=VALUE": the column swept and the value as typed
  std::map<std::string, std::string> fields;
};

// The rows of a sweep of `columns` over `base`.
std::vector<Row> sweep_rows(const std::map<std::string, std::string>& base, const std::vector<Column>& columns,
                            const std::vector<std::string>& extra_values = {}) {
  std::vector<Row> rows;
  for (const Column& c : columns) {
    std::vector<std::string> values = edge_values(c.bounds);
    values.insert(values.end(), extra_values.begin(), extra_values.end());
    for (const std::string& v : values) {
      std::vector<std::string> texts{v};
      if (c.takes_range) texts.insert(texts.end(), {c.range_lo + ":" + v, v + ":" + c.range_hi});
      for (const std::string& text : texts) {
        Row row{c.name + "=" + text, base};
        row.fields[c.name] = text;
        rows.push_back(std::move(row));
      }
    }
  }
  return rows;
}

struct Tally {
  std::size_t good = 0, bad = 0;
};

// One line of results.csv, its RFC 4180 quoting undone (error and the solver's message hold commas).
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t k = 0; k < line.size(); ++k) {
    const char c = line[k];
    if (quoted && c == '"' && k + 1 < line.size() && line[k + 1] == '"') fields.back() += c, ++k;
    else if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) fields.emplace_back();
    else fields.back() += c;
  }
  return fields;
}

// Writes the rows, runs the batch and checks every row of results.csv.
Tally run_sweep(const std::vector<Row>& rows, const std::vector<std::string>& flags) {
  ScratchDir dir;
  std::vector<std::string> columns;
  for (const auto& [name, value] : rows.front().fields) columns.push_back(name);
  std::string text = "name";
  for (const std::string& c : columns) text += "," + c;
  text += "\n";
  for (const Row& row : rows) {
    text += row.name;
    for (const std::string& c : columns) text += "," + row.fields.at(c);
    text += "\n";
  }
  write(dir / "cases.csv", text);
  std::vector<std::string> args{"batch", (dir / "cases.csv").string(), "--out", (dir / "out").string(), "--no-json"};
  args.insert(args.end(), flags.begin(), flags.end());
  const CliRun run = qbal(args);
  Tally tally;
  EXPECT_EQ(run.exit_code, 0) << run.err;
  if (run.exit_code != 0) return tally;
  std::istringstream in(slurp(dir / "out" / "results.csv"));
  std::vector<std::string> header;
  std::size_t seen = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    if (header.empty()) {
      header = split(line);
      EXPECT_EQ(header.back(), "error");
      continue;
    }
    const std::vector<std::string> fields = csv_fields(line);
    EXPECT_EQ(fields.size(), header.size()) << line;
    if (fields.size() != header.size()) continue;
    const std::string& error = fields.back();
    const std::string& name = fields.at(column_index(header, "name"));
    const std::string column = name.substr(0, name.find('=')), value = name.substr(name.find('=') + 1);
    ++seen;
    if (error.empty()) {
      ++tally.good;
      EXPECT_FALSE(names_a_non_finite(line)) << name << "\n" << line;
      continue;
    }
    ++tally.bad;
    // The window's two columns report together; e against a is the perigee limit, named a_km.
    const std::string& named_column = column;
    bool named = error.starts_with(named_column + " = " + value + " is not allowed: ");
    if (column.starts_with("theta_"))
      named = error.starts_with("theta_lo_deg, theta_hi_deg = ") && error.find(value) != std::string::npos;
    if (column == "e") named = named || error.starts_with("a_km = ");
    if (column == "a_km" || column == "e") named = named || error.starts_with("perigee_altitude_min_km = ");
    EXPECT_TRUE(named) << name << "\n" << error;
    EXPECT_FALSE(names_a_non_finite(error)) << name << "\n" << error;
  }
  EXPECT_EQ(seen, rows.size());
  return tally;
}

const std::map<std::string, std::string> evaluate_base{{"a_km", "7100"},           {"e", "0.05"},
                                                       {"i_deg", "45"},            {"h_deg", "40"},
                                                       {"g_deg", "63"},            {"srp_accel_m_s2", "9.2e-5"},
                                                       {"q_max_C_kg", "0.03"}};

const std::vector<Column> orbit_and_option_columns{
    {"a_km", {0.0, 1e9, earth_radius_km / (1.0 - 0.05)}},
    {"e", {0.0, 1.0, 1e-12, 1.0 - earth_radius_km / 7100.0}},
    {"i_deg", {0.0, 90.0, 180.0}},
    {"h_deg", {360.0}},
    {"g_deg", {360.0}},
    {"srp_accel_m_s2", {0.0, 1.0}},
    {"q_max_C_kg", {0.0}},
};

TEST(EdgeSweepBatchCli, EveryNumericColumnAtEveryEdgeIsAGoodRowOrABadRowNamingIt) {
  std::map<std::string, std::string> base = evaluate_base;
  base["sun_longitude_deg"] = "0";
  std::vector<Column> columns = orbit_and_option_columns;
  columns.push_back({"sun_longitude_deg", {0.0, 360.0}, true, "0", "360"});
  for (const std::vector<std::string>& flags : std::vector<std::vector<std::string>>{{}, {"--model", "paper"}, {"--model", "quadrature"}}) {
    const Tally tally = run_sweep(sweep_rows(base, columns), flags);
    EXPECT_GT(tally.good, 60u);
    EXPECT_GT(tally.bad, 40u);
  }
}

TEST(EdgeSweepBatchCli, TheWindowsTwoColumnsAtEveryEdgeAreAGoodRowOrABadRowNamingTheWindow) {
  std::map<std::string, std::string> base = evaluate_base;
  base["theta_lo_deg"] = "0";
  base["theta_hi_deg"] = "360";
  const Tally tally = run_sweep(sweep_rows(base, {{"theta_lo_deg", {0.0, 360.0}}, {"theta_hi_deg", {0.0, 360.0}}}), {});
  EXPECT_GE(tally.good, 20u);
  EXPECT_GE(tally.bad, 10u);
}

// A few rows a problem each: leo_least_peak.toml's box, the elements at either end of a range,
// the perigee limit, the seed and the options, for the larger single-element charge (milliseconds a row).
TEST(EdgeSweepBatchCli, OptimizeRowsAtEveryEdgeAreAGoodRowOrABadRowNamingTheColumn) {
  const std::map<std::string, std::string> base{
      {"a_km", "6878:7378"},   {"e", "0.001:0.1"},   {"i_deg", "45"},  {"h_deg", "0:360"},
      {"g_deg", "0:360"},      {"srp_accel_m_s2", "9.2e-5"},           {"q_max_C_kg", "0.03"},
      {"sun_longitude_deg", "0:360"},                {"perigee_altitude_min_km", "300"}, {"seed", "1"}};
  const std::vector<Column> columns{
      {"a_km", {0.0, 1e9, (earth_radius_km + 300.0) / (1.0 - 0.001)}, true, "6878", "7378"},
      {"e", {0.0, 1.0, 1.0 - (earth_radius_km + 300.0) / 7378.0}, true, "0.001", "0.1"},
      {"i_deg", {0.0, 180.0}, true, "0", "180"},
      {"srp_accel_m_s2", {0.0, 1.0}},
      {"q_max_C_kg", {0.0}},
      {"perigee_altitude_min_km", {0.0, 7378.0 * (1.0 - 0.001) - earth_radius_km}},
  };
  std::vector<Row> rows = sweep_rows(base, columns);
  constexpr auto max = std::numeric_limits<std::int64_t>::max();
  for (const Row& seed : sweep_rows(base, {{"seed", {}}}, {"-1", fmt::format("{}", max), "9223372036854775808", "1.0"}))
    rows.push_back(seed);
  const Tally tally =
      run_sweep(rows, {"--optimize", "--objective", "larger_single_element_charge", "--workers", "1"});
  EXPECT_GT(tally.good, 30u);
  EXPECT_GT(tally.bad, 30u);
}

}  // namespace

// Every numeric key of a problem file across the edges of its domain and of the doubles (the
// values of cli/edge_values.hpp), each written into a copy of a bundled problem: as a single value
// and, for the keys that take one, as either end of a range. `qbal optimize` runs each copy of
// leo_least_peak.toml (the balance laws, 50 ms a run), and `qbal map` on a 3 x 3 grid each copy of
// leo_hold_node_perigee.toml (the switched charge profile, whose optimize takes seconds). Each run
// ends in exit 0 with finite numbers or named statuses, or in exit 2 with "FILE:LINE: KEY = VALUE"
// naming the key swept, its line and the value as typed; never exit 3 ("please report") or a crash.
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "cli/edge_values.hpp"
#include "cli/workflow_cli.hpp"

namespace {

using namespace workflow_cli;
using edge_values::edge_values;
using edge_values::names_a_non_finite;

enum class Form { single, range_lo, range_hi };

struct Key {
  std::string table;  // "" for the top level
  std::string name;
  std::vector<double> bounds;  // of the documented domain, each also swept one ulp either side
  bool takes_range = false;
  std::string range_lo = "", range_hi = "";  // the other end when one end is swept
};

constexpr double earth_radius_km = 6378.137;

const std::vector<Key> numeric_keys{
    {"environment", "srp_accel_m_s2", {0.0, 1.0}},
    {"environment", "sun_longitude_deg", {0.0, 360.0}, true, "0", "360"},
    {"environment", "mu_km3_s2", {1e-20, 1e20}},
    {"environment", "dipole_T_km3", {1e-20, 1e20}},
    {"environment", "earth_rotation_rad_s", {0.0, 1e20}},
    {"environment", "obliquity_deg", {0.0, 90.0}},
    // The perigee limit of leo_least_peak.toml (300 km) against the box's highest perigee.
    {"environment", "earth_radius_km", {0.0, 1e9, 7378.0 * (1.0 - 0.001) - 300.0}},
    // a: > 0, at most 1e9 km; the perigee radius a(1 - e) against R_E and R_E + 300 km at e = 0.001.
    {"orbit", "a_km", {0.0, 1e9, earth_radius_km / (1.0 - 0.001), (earth_radius_km + 300.0) / (1.0 - 0.001)}, true,
     "6878", "7378"},
    {"orbit", "e", {0.0, 1.0, 1e-12, 1.0 - (earth_radius_km + 300.0) / 7378.0}, true, "0.001", "0.1"},
    {"orbit", "i_deg", {0.0, 90.0, 180.0}, true, "0", "180"},
    {"orbit", "h_deg", {0.0, 360.0}, true, "0", "360"},
    {"orbit", "g_deg", {0.0, 360.0}, true, "0", "360"},
    {"constraints", "q_max_C_kg", {0.0}},
    {"constraints", "perigee_altitude_min_km", {0.0, 7378.0 * (1.0 - 0.001) - earth_radius_km}},
};

std::string dotted(const Key& key) { return key.table.empty() ? key.name : key.table + "." + key.name; }

// What the file says for `key`: the value alone, or a range with the other end as given.
std::string written(const Key& key, Form form, const std::string& value) {
  if (form == Form::single) return value;
  return form == Form::range_lo ? fmt::format("[{}, {}]", value, key.range_hi) : fmt::format("[{}, {}]", key.range_lo, value);
}

// `base` with `key = text` in place of the key's line, or as the first line of its table when
// the base has none; the line it stands on (1-based) goes to `line`.
std::string with_key(const std::string& base, const Key& key, const std::string& text, std::size_t& line) {
  std::istringstream in(base);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  const std::string assignment = key.name + " = " + text;
  std::string table;
  std::size_t header = 0;
  line = 0;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    if (lines[k].starts_with("[")) table = lines[k].substr(1, lines[k].find(']') - 1);
    if (table == key.table && lines[k].starts_with("[")) header = k + 1;
    if (table == key.table && (lines[k].starts_with(key.name + " ") || lines[k].starts_with(key.name + "="))) {
      lines[k] = assignment;
      line = k + 1;
    }
  }
  if (line == 0) {
    EXPECT_GT(header, 0u) << "no table [" << key.table << "] in the base problem";
    lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(header), assignment);
    line = header + 1;
  }
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  return out;
}

// The keys the perigee limit a(1 - e) >= R_E + perigee_altitude_min_km joins: a refusal of one of
// them may name another (the box's a, or the limit), at that one's line.
bool in_perigee_relation(const std::string& dotted_key) {
  for (const char* k : {"orbit.a_km", "orbit.e", "environment.earth_radius_km", "constraints.perigee_altitude_min_km"})
    if (dotted_key == k) return true;
  return false;
}

// TOML reads the integer -0 as 0, and the reader echoes it so.
std::string echoed_as(const std::string& value) { return value == "-0" ? "0" : value; }

struct Tally {
  std::size_t results = 0, refusals = 0;
};

// One run's verdict against the contract of the file's header comment.
void check(const CliRun& run, const std::string& file, const Key& key, std::size_t line, const std::string& text,
           const std::string& echoed, const std::string& what, Tally& tally) {
  if (run.exit_code == 0) {
    ++tally.results;
    EXPECT_FALSE(names_a_non_finite(run.out)) << what << "\n" << run.out;
    return;
  }
  ++tally.refusals;
  ASSERT_EQ(run.exit_code, 2) << what << "\n" << run.err;
  const std::string own = fmt::format("qbal: error: {}:{}: {} = {} is not allowed: ", file, line, dotted(key), echoed);
  bool named = run.err.starts_with(own);
  if (!named && in_perigee_relation(dotted(key)))
    for (const char* other : {"orbit.a_km", "constraints.perigee_altitude_min_km"})
      named = named || (run.err.starts_with("qbal: error: " + file + ":") && run.err.find(": " + std::string(other) + " = ") != std::string::npos);
  // An integer TOML cannot hold (a seed past 2^63) is a syntax error at the key's line, quoting it.
  if (!named)
    named = run.err.starts_with(fmt::format("qbal: error: {}:{}: syntax = \"{} = {}\" is not allowed: valid TOML", file,
                                            line, key.name, text));
  EXPECT_TRUE(named) << what << "\n" << run.err;
  EXPECT_FALSE(names_a_non_finite(run.err)) << what << "\n" << run.err;
}

void sweep(const std::string& problem, const std::vector<Key>& keys, const std::vector<std::string>& command_after,
           const std::string& command, Tally& tally) {
  ScratchDir dir;
  const std::string base = slurp(fs::path(QBAL_SOURCE_DIR) / "problems" / problem);
  const std::string file = (dir / "edge.toml").string();
  for (const Key& key : keys)
    for (const Form form : {Form::single, Form::range_lo, Form::range_hi}) {
      if (form != Form::single && !key.takes_range) continue;
      for (const std::string& value : edge_values(key.bounds)) {
        const std::string text = written(key, form, value);
        std::size_t line = 0;
        write(file, with_key(base, key, text, line));
        std::vector<std::string> args{command, file};
        args.insert(args.end(), command_after.begin(), command_after.end());
        if (command == "map") args.insert(args.end(), {"--out", (dir / "map").string()});
        const std::string what = fmt::format("{} {}: {} = {}", command, problem, dotted(key), text);
        check(qbal(args), file, key, line, text, written(key, form, echoed_as(value)), what, tally);
      }
    }
}

TEST(EdgeSweepProblemCli, EveryNumericKeyAtEveryEdgeEndsInAResultOrARefusalAtItsLine) {
  Tally tally;
  sweep("leo_least_peak.toml", numeric_keys, {}, "optimize", tally);
  EXPECT_GT(tally.results, 100u);
  EXPECT_GT(tally.refusals, 100u);
}

// The switched charge profile of the default objective, on a map of the node against the perigee
// (so h_deg and g_deg, the axes, are left out).
TEST(EdgeSweepProblemCli, EveryNumericKeyOffTheAxesEndsInAMapOrARefusalAtItsLine) {
  std::vector<Key> keys;
  for (const Key& key : numeric_keys)
    if (key.name != "h_deg" && key.name != "g_deg") keys.push_back(key);
  Tally tally;
  sweep("leo_hold_node_perigee.toml", keys, {"--x", "h_deg", "--y", "g_deg", "--nx", "3", "--ny", "3", "--no-picture"}, "map",
        tally);
  EXPECT_GT(tally.results, 50u);
  EXPECT_GT(tally.refusals, 50u);
}

// The seed, the one integer key: the integer edges, and the floats of the sweep (all refused, a
// float seed such as 1.0 included).
TEST(EdgeSweepProblemCli, TheSeedAtEveryEdgeEndsInAResultOrARefusalAtItsLine) {
  ScratchDir dir;
  const std::string base = slurp(fs::path(QBAL_SOURCE_DIR) / "problems" / "leo_least_peak.toml");
  const std::string file = (dir / "edge.toml").string();
  const Key seed{"solver", "seed", {}};
  std::vector<std::string> values = edge_values({});
  constexpr auto max = std::numeric_limits<std::int64_t>::max();
  values.insert(values.end(), {"1", "-1", fmt::format("{}", max), fmt::format("{}", max - 1),
                               fmt::format("{}", std::numeric_limits<std::int64_t>::min()), "9223372036854775808", "1.0"});
  Tally tally;
  for (const std::string& value : values) {
    std::size_t line = 0;
    write(file, with_key(base, seed, value, line));
    check(qbal({"optimize", file}), file, seed, line, value, echoed_as(value), "seed = " + value, tally);
  }
  EXPECT_GE(tally.results, 4u);  // 0, -0 (TOML's 0), 1, and the largest seeds
  EXPECT_GE(tally.refusals, 8u);
}

}  // namespace

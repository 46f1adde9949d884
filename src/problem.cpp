#include "qbal/problem.hpp"

#include "qbal/nlopt_driver.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <sstream>
#include <system_error>
#include <toml++/toml.h>
#include <vector>

namespace qbal {

namespace {
constexpr std::string_view ipopt_name = "ipopt";
constexpr std::string_view default_polish = "LD_SLSQP";

std::string accepted_pipelines() {
  return fmt::format(
      "auto, ipopt, an NLopt algorithm ({}), or GLOBAL+LOCAL: an NLopt global algorithm followed by an NLopt local "
      "one or ipopt, e.g. GN_DIRECT_L+LD_SLSQP or GN_CRS2_LM+ipopt",
      fmt::join(nlopt_algorithm_names(), ", "));
}
}  // namespace

PipelinePlan parse_pipeline(std::string_view text) {
  const auto refuse = [&](std::string_view why) {
    throw InputError(std::string(problem_keys::pipeline), std::string(text),
                     fmt::format("{}; accepted: {}", why, accepted_pipelines()));
  };
  const std::string shown(text);
  if (text == "auto") return {shown, "", std::string(default_polish), true};
  if (text == ipopt_name) return {shown, "", std::string(ipopt_name), false};
  const auto plus = text.find('+');
  if (plus == std::string_view::npos) {
    if (!is_nlopt_algorithm(text)) refuse("not a pipeline name");
    if (is_global_nlopt_algorithm(text)) return {shown, shown, std::string(default_polish), false};
    return {shown, "", shown, false};
  }
  const std::string_view global = text.substr(0, plus);
  const std::string_view local = text.substr(plus + 1);
  if (!is_nlopt_algorithm(global) || !is_global_nlopt_algorithm(global))
    refuse(fmt::format("\"{}\" before the + is not an NLopt global algorithm", global));
  if (local != ipopt_name && (!is_nlopt_algorithm(local) || is_global_nlopt_algorithm(local)))
    refuse(fmt::format("\"{}\" after the + is neither an NLopt local algorithm nor ipopt", local));
  return {shown, std::string(global), std::string(local), false};
}

std::vector<std::string> pipeline_names() {
  std::vector<std::string> names{"auto", std::string(ipopt_name)};
  for (std::string& name : nlopt_algorithm_names()) names.push_back(std::move(name));
  return names;
}

void validate_q_max(double q_max_C_kg) {
  if (!std::isfinite(q_max_C_kg) || q_max_C_kg <= 0.0)
    throw InputError(std::string(problem_keys::q_max), q_max_C_kg, std::string(q_max_allowed));
}

void validate_perigee_altitude_min(double altitude_min_m) {
  if (!std::isfinite(altitude_min_m) || altitude_min_m < 0.0)
    throw InputError(std::string(problem_keys::perigee_altitude_min), units::m_to_km(altitude_min_m),
                     std::string(perigee_altitude_min_allowed));
}

void validate(const Problem& problem) {
  validate(problem.env);
  validate(problem.objective, problem.law_set, problem.shadow);
  validate(problem.window);
  for (const Element element : all_elements)
    validate_element(element, problem.range(element).lo, problem.range(element).hi);
  validate_q_max(problem.constraints.q_max_C_kg);
  validate_perigee_altitude_min(problem.constraints.perigee_altitude_min_m);
  const double altitude_min_km = units::m_to_km(problem.constraints.perigee_altitude_min_m);
  // The highest perigee a(1 - e) of the box sits at the largest a and the smallest e.
  const double a_km = units::m_to_km(problem.range(Element::a).hi);
  const double e = problem.range(Element::e).lo;
  const double highest_altitude_km = units::m_to_km(highest_perigee_radius_m(problem) - problem.env.earth_radius_m);
  const std::string where = fmt::format("a = {} km, e = {}", format_number(a_km), format_number(e));
  if (highest_altitude_km < 0.0)
    throw InputError(std::string(element_key(Element::a)), a_km,
                     fmt::format("a box holding an orbit whose perigee radius a(1 - e) is at least the Earth's "
                                 "radius {} km; the highest in this box is {:.3f} km ({})",
                                 format_number(units::m_to_km(problem.env.earth_radius_m)),
                                 units::m_to_km(highest_perigee_radius_m(problem)), where));
  if (!box_reaches_perigee_limit(problem))
    throw InputError(std::string(problem_keys::perigee_altitude_min), altitude_min_km,
                     fmt::format("at most {:.3f} km, the highest perigee altitude a(1 - e) - R_E in the orbit box ({})",
                                 highest_altitude_km, where));
}

ProblemFileError::ProblemFileError(std::string file, std::size_t line, std::string key, std::string value,
                                   std::string allowed)
    : InputError(std::move(key), std::move(value), std::move(allowed)),
      file_(std::move(file)),
      line_(line),
      message_(line_ > 0 ? fmt::format("{}:{}: {}", file_, line_, InputError::what())
                         : fmt::format("{}: {}", file_, InputError::what())) {}

namespace {

constexpr double km3_to_m3 = 1e9;

// A value as the user wrote it, for messages: numbers in qbal's shortest form, strings in double
// quotes, dates and times as TOML.
std::string render(const toml::node& node) {
  if (const auto* integer = node.as_integer()) return std::to_string(integer->get());
  if (const auto* floating = node.as_floating_point()) {
    // A float with an integral value keeps its point, as typed: "seed = 1.0 is not allowed: a
    // non-negative integer" would otherwise read "seed = 1".
    std::string text = format_number(floating->get());
    if (text.find_first_not_of("-0123456789") == std::string::npos) text += ".0";
    return text;
  }
  if (const auto* text = node.as_string()) return fmt::format("{:?}", text->get());
  if (const auto* array = node.as_array()) {
    std::vector<std::string> items;
    for (const auto& item : *array) items.push_back(render(item));
    return fmt::format("[{}]", fmt::join(items, ", "));
  }
  if (const auto* table = node.as_table()) {
    std::vector<std::string> items;
    for (const auto& [key, value] : *table) items.push_back(fmt::format("{} = {}", key.str(), render(value)));
    return fmt::format("{{{}}}", fmt::join(items, ", "));
  }
  std::ostringstream out;
  node.visit([&](const auto& value) { out << value; });
  return out.str();
}

// Where a value sits: its dotted key and the line of that key, which every message names.
struct Entry {
  const toml::node* node;
  std::string key;
  std::size_t line;
};

// The file being read; turns a bad entry into a ProblemFileError that names the file.
class Document {
 public:
  explicit Document(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void reject(const Entry& entry, std::string allowed) const {
    throw ProblemFileError(source_, entry.line, entry.key, render(*entry.node), std::move(allowed));
  }
  [[noreturn]] void reject_missing(std::size_t line, std::string key, std::string_view allowed) const {
    throw ProblemFileError(source_, line, std::move(key), "missing", fmt::format("a required key: {}", allowed));
  }

 private:
  std::string source_;
};

// One table of the file. Its keys are checked against the known ones on construction, before any
// value is read, so that a misspelt key is reported as unknown rather than as a missing one.
class Table {
 public:
  Table(const Document& doc, const toml::table& table, std::string path, std::size_t line,
        std::span<const std::string_view> known)
      : doc_(doc), table_(table), path_(std::move(path)), line_(line) {
    std::optional<Entry> first_unknown;
    for (const auto& [key, node] : table_) {
      if (std::find(known.begin(), known.end(), key.str()) != known.end()) continue;
      Entry entry = make_entry(key, node);
      if (!first_unknown || entry.line < first_unknown->line) first_unknown = std::move(entry);
    }
    if (first_unknown) {
      const std::string kind = path_.empty() ? "a top-level key" : fmt::format("a key of [{}]", path_);
      doc_.reject(*first_unknown, fmt::format("{}: {}", kind, fmt::join(known, ", ")));
    }
  }

  std::optional<Entry> find(std::string_view key) const {
    const auto it = table_.find(key);
    if (it == table_.end()) return std::nullopt;
    return make_entry(it->first, it->second);
  }

  Entry require(std::string_view key, std::string_view allowed) const {
    if (auto entry = find(key)) return *std::move(entry);
    doc_.reject_missing(line_, dotted(key), allowed);
  }

  // A nested table such as [orbit]; nullopt when an optional one is absent.
  std::optional<Table> table(std::string_view key, std::span<const std::string_view> known, bool required) const {
    const std::string allowed = fmt::format("a table [{}] of {}", dotted(key), fmt::join(known, ", "));
    const auto entry = required ? std::optional<Entry>(require(key, allowed)) : find(key);
    if (!entry) return std::nullopt;
    const auto* nested = entry->node->as_table();
    if (nested == nullptr) doc_.reject(*entry, allowed);
    return Table(doc_, *nested, entry->key, entry->line, known);
  }

  const Document& document() const { return doc_; }

 private:
  std::string dotted(std::string_view key) const {
    return path_.empty() ? std::string(key) : fmt::format("{}.{}", path_, key);
  }
  Entry make_entry(const toml::key& key, const toml::node& node) const {
    return {&node, dotted(key.str()), key.source().begin.line};
  }

  const Document& doc_;
  const toml::table& table_;
  std::string path_;
  std::size_t line_;  // of the table's header; 0 for the top level
};

// The numbers a key accepts.
struct Domain {
  ElementDomain values;
  std::string_view unit{};

  bool contains(double x) const { return values.contains(x); }
  std::string describe() const {
    std::string text = "a finite number";
    if (std::isfinite(values.min) && std::isfinite(values.max))
      text = fmt::format("a number in {}{}, {}{}", values.min_open ? '(' : '[', format_number(values.min), format_number(values.max),
                         values.max_open ? ')' : ']');
    else if (std::isfinite(values.min))
      text = fmt::format("a number {} {}", values.min_open ? ">" : ">=", format_number(values.min));
    return unit.empty() ? text : fmt::format("{} ({})", text, unit);
  }
};

// A planet's mu and dipole strength within 20 decades of 1 in the file's units (the Earth's are
// 398600 km^3/s^2 and 8e6 T km^3): their SI values stay finite, and so do the squared charges the
// solvers minimize (mu or B0 near 1e-100 overflowed them, 1e300 km^3 overflowed the conversion).
constexpr Domain planet_constant(std::string_view unit) { return {{.min = 1e-20, .max = 1e20}, unit}; }

struct Interval {
  double lo;
  double hi;
};

std::optional<double> number_value(const toml::node& node) {
  if (const auto* integer = node.as_integer()) return static_cast<double>(integer->get());
  if (const auto* floating = node.as_floating_point()) return floating->get();
  return std::nullopt;
}

// Any number, for the keys validate() judges.
double read_any_number(const Document& doc, const Entry& entry, std::string_view allowed) {
  const auto x = number_value(*entry.node);
  if (!x) doc.reject(entry, std::string(allowed));
  return *x;
}

// A number fixes the value; a pair [lo, hi] is a range. Only the shape is read here: validate()
// judges the values.
Interval read_number_or_range(const Document& doc, const Entry& entry, std::string_view allowed) {
  const std::string shape = fmt::format("{}, or a range [lo, hi] of two such numbers", allowed);
  const auto* array = entry.node->as_array();
  if (array == nullptr) {
    const double x = read_any_number(doc, entry, shape);
    return {x, x};
  }
  if (array->size() != 2) doc.reject(entry, shape);
  const auto lo = number_value(*array->get(0)), hi = number_value(*array->get(1));
  if (!lo || !hi) doc.reject(entry, shape);
  return {*lo, *hi};
}

std::string read_text(const Document& doc, const Entry& entry, std::string_view allowed) {
  const auto* text = entry.node->as_string();
  const bool blank = text != nullptr && std::all_of(text->get().begin(), text->get().end(),
                                                    [](char c) { return c == ' ' || c == '\t'; });
  if (text == nullptr || blank) doc.reject(entry, std::string(allowed));
  return text->get();
}

// Names out of a fixed list are parsed by the library's own parsers (parse_law_set, ...), so that
// each list of what is allowed is written once, there; this asks a parser for its list.
template <class Parse>
std::string allowed_names(Parse parse) {
  try {
    parse(std::string_view{});
  } catch (const InputError& error) {
    return error.allowed();
  }
  throw InternalError("a name parser accepted the empty name");
}

template <class Parse>
auto read_choice(const Document& doc, const Entry& entry, Parse parse) -> decltype(parse(std::string_view{})) {
  const auto* text = entry.node->as_string();
  if (text == nullptr) doc.reject(entry, allowed_names(parse));
  try {
    return parse(std::string_view(text->get()));
  } catch (const InputError& error) {
    doc.reject(entry, error.allowed());
  }
}

std::uint64_t read_seed(const Document& doc, const Entry& entry) {
  const auto* integer = entry.node->as_integer();
  if (integer == nullptr || integer->get() < 0) doc.reject(entry, "a non-negative integer");
  return static_cast<std::uint64_t>(integer->get());
}

struct EnvironmentKey {
  std::string_view key;
  bool required;
  Domain domain;
  double to_si;
  double Environment::*field;
};

// R_c depends on the spacecraft, so a problem must state it; the rest default to the paper's values.
constexpr std::array<EnvironmentKey, 6> environment_keys{{
    {"srp_accel_m_s2", true, {{.min = 0.0, .max = max_srp_accel_m_s2}, "m/s^2"}, 1.0, &Environment::srp_accel_m_s2},
    {"mu_km3_s2", false, planet_constant("km^3/s^2"), km3_to_m3, &Environment::mu_m3_s2},
    {"dipole_T_km3", false, planet_constant("T km^3"), km3_to_m3, &Environment::dipole_T_m3},
    // Rates near 1e200 rad/s overflowed the derivatives of the squared charges.
    {"earth_rotation_rad_s", false, {{.min = 0.0, .min_open = true, .max = 1e20}, "rad/s"}, 1.0,
     &Environment::earth_rotation_rad_s},
    {"obliquity_deg", false, {{.min = 0.0, .max = 90.0}, "deg"}, units::deg_to_rad(1.0),
     &Environment::obliquity_rad},
    // At most a_km's 1e9 km: the largest double in km overflowed the conversion to m.
    {"earth_radius_km", false, {{.min = 0.0, .min_open = true, .max = 1e9}, "km"}, units::metres_per_km,
     &Environment::earth_radius_m},
}};
constexpr std::string_view sun_longitude_key = problem_keys::sun_longitude;

// The entries of the keys validate() may name, by the key it names them with.
using ValidatedEntries = std::map<std::string, Entry, std::less<>>;

void read_environment(const Table& parent, Problem& problem, ValidatedEntries& entries) {
  std::vector<std::string_view> known{sun_longitude_key, problem_keys::shadow};
  for (const auto& spec : environment_keys) known.push_back(spec.key);
  const Table table = *parent.table("environment", known, true);
  const Document& doc = table.document();
  for (const auto& spec : environment_keys) {
    const auto entry = spec.required ? std::optional<Entry>(table.require(spec.key, spec.domain.describe()))
                                     : table.find(spec.key);
    if (!entry) continue;
    try {
      set_environment_constant(problem.env, spec.key, read_any_number(doc, *entry, spec.domain.describe()));
    } catch (const InputError& error) {
      doc.reject(*entry, error.allowed());
    }
  }
  if (const auto entry = table.find(sun_longitude_key)) {
    const Interval deg = read_number_or_range(doc, *entry, "a finite sun longitude (deg)");
    problem.window = {units::deg_to_rad(deg.lo), units::deg_to_rad(deg.hi)};
    entries.emplace(problem_keys::sun_longitude, *entry);
  }
  if (const auto entry = table.find(problem_keys::shadow)) {
    problem.shadow = read_choice(doc, *entry, [](std::string_view text) { return parse_shadow_model(text, "shadow"); });
    entries.emplace(problem_keys::shadow, *entry);
  }
}

void read_orbit(const Table& parent, Problem& problem, ValidatedEntries& entries) {
  std::array<std::string_view, element_count> keys;
  for (const ElementInfo& info : element_table) keys[index(info.element)] = info.key;
  const Table table = *parent.table("orbit", keys, true);
  for (const ElementInfo& info : element_table) {
    const std::string shape = fmt::format("{}, or a range [lo, hi] of two such numbers", info.allowed);
    const Entry entry = table.require(info.key, shape);
    const Interval edge = read_number_or_range(table.document(), entry, info.allowed);
    problem.range(info.element) = {info.to_si(edge.lo), info.to_si(edge.hi)};
    entries.emplace(info.key, entry);
  }
}

// [objective] is optional: without it the switched history holding h and g is minimized.
void read_objective(const Table& parent, Problem& problem, ValidatedEntries& entries) {
  constexpr std::array<std::string_view, 3> known{"minimize", problem_keys::hold, problem_keys::charge};
  const auto table = parent.table("objective", known, false);
  if (!table) return;
  const Document& doc = table->document();
  const auto minimize = table->find("minimize");
  if (minimize) {
    const auto parse = [](std::string_view text) {
      if (text == "least_peak") return false;
      if (text == larger_single_element_charge_key) return true;
      const auto former = former_objective_name(text, ObjectiveSpelling::problem_file);
      throw InputError("objective.minimize", std::string(text),
                       former ? *former
                              : fmt::format("\"least_peak\" (the default: the least peak of the charge that holds "
                                            "`hold`) or \"{}\" (the larger of the constant q_h and q_g, for "
                                            "comparison only)",
                                            larger_single_element_charge_key));
    };
    problem.objective.larger_single_element_charge = read_choice(doc, *minimize, parse);
  }
  const auto hold = table->find(problem_keys::hold);
  const auto charge = table->find(problem_keys::charge);
  if (problem.objective.larger_single_element_charge && (hold || charge))
    doc.reject(hold ? *hold : *charge,
               fmt::format("no hold or charge with minimize = \"{}\", which compares the two constant charges",
                           larger_single_element_charge_key));
  if (hold) {
    const std::string allowed =
        "a non-empty array of distinct element symbols, one element per item (\"a\", \"e\", \"i\", \"h\", "
        "\"g\"), e.g. [\"h\", \"g\"]";
    const auto* array = hold->node->as_array();
    if (array == nullptr || array->empty()) doc.reject(*hold, allowed);
    std::vector<std::string_view> symbols;
    for (const auto& item : *array) {
      const auto* symbol = item.as_string();
      if (symbol == nullptr) doc.reject(*hold, allowed);
      symbols.push_back(symbol->get());
    }
    try {
      problem.objective.hold = held_set_of(symbols, "objective.hold", "", allowed);
    } catch (const InputError& e) {
      doc.reject(*hold, e.allowed());
    }
    entries.emplace(problem_keys::hold, *hold);
  }
  if (charge) {
    const auto parse = [](std::string_view text) { return parse_charge_family(text, "objective.charge"); };
    problem.objective.charge = read_choice(doc, *charge, parse);
    entries.emplace(problem_keys::charge, *charge);
    // The default set is refused for this family where the family was chosen, saying that hold
    // was left at its default.
    if (!hold && problem.objective.charge == ChargeFamily::constant && problem.objective.hold.size() != 1)
      doc.reject(*charge, "without hold, which defaults to [\"h\", \"g\"]: a constant charge holds one element, so "
                          "write hold = [\"h\"] or [\"g\"] (or another single element) with it, or charge = "
                          "\"switched\" to hold h and g");
  }
}

void read_constraints(const Table& parent, Problem& problem, ValidatedEntries& entries) {
  constexpr std::array<std::string_view, 2> known{problem_keys::q_max, problem_keys::perigee_altitude_min};
  const auto table = parent.table("constraints", known, false);
  if (!table) return;
  const Document& doc = table->document();
  if (const auto entry = table->find(problem_keys::q_max)) {
    problem.constraints.q_max_C_kg = read_any_number(doc, *entry, q_max_allowed);
    entries.emplace(problem_keys::q_max, *entry);
  }
  if (const auto entry = table->find(problem_keys::perigee_altitude_min)) {
    problem.constraints.perigee_altitude_min_m = units::km_to_m(read_any_number(doc, *entry, perigee_altitude_min_allowed));
    entries.emplace(problem_keys::perigee_altitude_min, *entry);
  }
}

void read_solver(const Table& parent, Problem& problem) {
  constexpr std::array<std::string_view, 2> known{problem_keys::pipeline, "seed"};
  const auto table = parent.table("solver", known, false);
  if (!table) return;
  if (const auto entry = table->find(problem_keys::pipeline))
    problem.solver.pipeline = read_choice(table->document(), *entry, parse_pipeline);
  if (const auto entry = table->find("seed")) problem.solver.seed = read_seed(table->document(), *entry);
}

// The text of line `number` (1-based), which a syntax error quotes.
std::string line_of(std::string_view text, std::size_t number) {
  std::istringstream in{std::string(text)};
  std::string line;
  for (std::size_t k = 0; k < number; ++k)
    if (!std::getline(in, line)) return {};
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return line;
}

}  // namespace

void set_environment_constant(Environment& env, std::string_view key, double value) {
  const auto spec = std::find_if(environment_keys.begin(), environment_keys.end(),
                                 [&](const EnvironmentKey& k) { return k.key == key; });
  if (spec == environment_keys.end()) throw InternalError(fmt::format("no environment key {}", key));
  if (!spec->domain.contains(value)) throw InputError(std::string(key), value, spec->domain.describe());
  env.*spec->field = value * spec->to_si;
}

Problem parse_problem(std::string_view toml_text, std::string source) {
  toml::table root;
  try {
    root = toml::parse(toml_text, std::string_view(source));
  } catch (const toml::parse_error& error) {
    const std::size_t line = error.source().begin.line;
    throw ProblemFileError(source, line, "syntax", fmt::format("{:?}", line_of(toml_text, line)),
                           fmt::format("valid TOML ({})", error.description()));
  }
  const Document doc{source};
  constexpr std::array<std::string_view, 8> top_level{"name",  "model",     "dipole",      "environment",
                                                      "orbit", "objective", "constraints", "solver"};
  const Table top(doc, root, "", 0, top_level);

  Problem problem;
  problem.source = source;
  ValidatedEntries entries;
  problem.name = read_text(doc, top.require("name", "a non-empty string naming the problem"),
                           "a non-empty string naming the problem");
  if (const auto entry = top.find("model")) {
    problem.law_set = read_choice(doc, *entry, [](std::string_view text) { return parse_law_set(text, "model"); });
    entries.emplace(problem_keys::model, *entry);
  }
  if (const auto entry = top.find("dipole"))
    problem.env.dipole =
        read_choice(doc, *entry, [](std::string_view text) { return parse_dipole_polarity(text, "dipole"); });
  read_environment(top, problem, entries);
  read_orbit(top, problem, entries);
  read_objective(top, problem, entries);
  read_constraints(top, problem, entries);
  read_solver(top, problem);
  try {
    validate(problem);
  } catch (const InputError& error) {
    // Point at the line where the user wrote what validate() refused, with the value as typed.
    const auto entry = entries.find(error.field());
    if (entry == entries.end()) throw ProblemFileError(source, 0, error.field(), error.value(), error.allowed());
    doc.reject(entry->second, error.allowed());
  }
  return problem;
}

Problem load_problem(const std::filesystem::path& path) {
  const std::string shown = path.string();
  const auto reject = [&](std::string_view why) {
    throw ProblemFileError(shown, 0, "problem file", fmt::format("{:?}", shown),
                           fmt::format("a readable TOML file ({})", why));
  };
  std::error_code status;
  if (std::filesystem::is_directory(path, status)) reject("this is a directory");
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) reject(errno != 0 ? std::generic_category().message(errno) : "it cannot be opened");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) reject("reading it failed");
  return parse_problem(text.str(), shown);
}

}  // namespace qbal

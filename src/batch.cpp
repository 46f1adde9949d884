#include "qbal/batch.hpp"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <exception>
#include <fmt/compile.h>
#include <fmt/format.h>
#include <mutex>
#include <thread>
#include <tuple>
#include <type_traits>

#include "qbal/errors.hpp"
#include "qbal/number_text.hpp"

namespace qbal {

namespace {

struct ColumnSpec {
  CaseColumn column;
  std::string_view key;
  std::string_view allowed;  // what a field of this column may hold, for error messages
  bool optimize_only = false;
};

// Indexed by CaseColumn. The orbit elements' texts are the ones validate(Orbit) uses.
constexpr std::array<ColumnSpec, case_column_count> column_specs{{
    {CaseColumn::name, "name", "any text without commas"},
    {CaseColumn::a_km, "a_km", "a finite number > 0 (km)"},
    {CaseColumn::e, "e", "a number in [0, 1)"},
    {CaseColumn::i_deg, "i_deg", "a number in [0, 180] deg"},
    {CaseColumn::h_deg, "h_deg", "a finite angle (deg)"},
    {CaseColumn::g_deg, "g_deg", "a finite angle (deg)"},
    {CaseColumn::srp_accel_m_s2, "srp_accel_m_s2", "a finite number >= 0 (m/s^2)"},
    {CaseColumn::theta_lo_deg, "theta_lo_deg", "a finite angle (deg)"},
    {CaseColumn::theta_hi_deg, "theta_hi_deg", "a finite angle (deg)"},
    {CaseColumn::sun_longitude_deg, "sun_longitude_deg",
     "a sun longitude T or a window LO:HI in degrees, e.g. 0 or 0:360"},
    {CaseColumn::q_max_C_kg, "q_max_C_kg", "a finite charge > 0 (C/kg)"},
    {CaseColumn::model, "model", "\"secular\", \"paper\" or \"quadrature\""},
    {CaseColumn::dipole, "dipole", "\"earth\" or \"paper\""},
    {CaseColumn::objective, "objective", "\"peak_q\", \"peak_q_h\" or \"peak_q_g\"", true},
    {CaseColumn::perigee_altitude_min_km, "perigee_altitude_min_km", "a finite number >= 0 (km)", true},
    {CaseColumn::pipeline, "pipeline", "\"auto\", \"ipopt\", an NLopt algorithm or GLOBAL+LOCAL", true},
    {CaseColumn::seed, "seed", "an integer in [0, 2^63)", true},
}};

constexpr std::array required_columns{CaseColumn::a_km, CaseColumn::e, CaseColumn::i_deg, CaseColumn::h_deg,
                                      CaseColumn::g_deg};

constexpr std::array<Element, element_count> elements{Element::a, Element::e, Element::i, Element::h, Element::g};

const ColumnSpec& spec(CaseColumn column) { return column_specs[static_cast<std::size_t>(column)]; }

// Splits at commas into `fields`; returns the number of fields, which may exceed fields.size()
// (then only the first fields.size() are stored).
std::size_t split_fields(std::string_view text, std::span<std::string_view> fields) {
  std::size_t count = 0;
  while (true) {
    const auto comma = text.find(',');
    if (count < fields.size()) fields[count] = trim(text.substr(0, comma));
    ++count;
    if (comma == std::string_view::npos) return count;
    text.remove_prefix(comma + 1);
  }
}

std::string join_keys(std::span<const CaseColumn> columns) {
  std::string out;
  for (const CaseColumn c : columns) out += fmt::format("{}{}", out.empty() ? "" : ",", spec(c).key);
  return out;
}

InputError field_error(CaseColumn column, std::string_view field, std::string_view allowed) {
  return InputError(std::string(spec(column).key), field.empty() ? "(empty)" : std::string(field), std::string(allowed));
}

double parse_number(std::string_view field, CaseColumn column, std::string_view allowed) {
  if (const std::optional<double> value = parse_finite_number(field)) return *value;
  throw field_error(column, field, allowed);
}

double parse_number(std::string_view field, CaseColumn column) { return parse_number(field, column, spec(column).allowed); }

// For the columns whose range evaluate() or the problem reader would report under another name
// (q_max, R_c, ...): checked here so that the message names the column.
double parse_number(std::string_view field, CaseColumn column, bool (*in_range)(double)) {
  const double value = parse_number(field, column);
  if (!in_range(value)) throw field_error(column, field, spec(column).allowed);
  return value;
}

// "X" (lo = hi = X) or "LO:HI"; a failing end names the whole field, as the user typed it.
std::pair<double, double> parse_span(std::string_view field, CaseColumn column, std::string_view allowed) {
  if (const auto span = parse_number_or_range(field)) return *span;
  throw field_error(column, field, allowed);
}

std::uint64_t parse_seed(std::string_view field) {
  std::uint64_t value = 0;
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, value);
  if (field.empty() || ec != std::errc() || ptr != end) throw field_error(CaseColumn::seed, field, spec(CaseColumn::seed).allowed);
  return value;
}

// A row's settings, parsed; the orbit elements are in BatchRow::values.
struct ParsedCase {
  EvaluationRequest request;  // everything but the orbit
  OptimizeDefaults optimize;
  bool window_given = false;
};

void parse_fields(const CaseLayout& layout, BatchMode mode, std::span<const std::string_view> fields,
                  ParsedCase& parsed, CaseValues& v) {
  for (std::size_t k = 0; k < fields.size(); ++k) {
    const std::string_view f = fields[k];
    const CaseColumn column = layout.columns[k];
    switch (column) {
      case CaseColumn::name: break;
      case CaseColumn::a_km:
      case CaseColumn::e:
      case CaseColumn::i_deg:
      case CaseColumn::h_deg:
      case CaseColumn::g_deg: {
        // The columns a_km..g_deg follow Element's order.
        const auto el = static_cast<std::size_t>(column) - static_cast<std::size_t>(CaseColumn::a_km);
        if (mode == BatchMode::evaluate) {
          v.lo[el] = v.hi[el] = parse_number(f, column);
        } else {
          const std::string allowed = fmt::format("{}, or a free range LO:HI", spec(column).allowed);
          std::tie(v.lo[el], v.hi[el]) = parse_span(f, column, allowed);
        }
        break;
      }
      case CaseColumn::theta_lo_deg: v.theta_lo_deg = parse_number(f, column); break;
      case CaseColumn::theta_hi_deg: v.theta_hi_deg = parse_number(f, column); break;
      case CaseColumn::sun_longitude_deg:
        std::tie(v.theta_lo_deg, v.theta_hi_deg) = parse_span(f, column, spec(column).allowed);
        break;
      case CaseColumn::srp_accel_m_s2:
        parsed.request.env.srp_accel_m_s2 = parse_number(f, column, [](double x) { return x >= 0.0; });
        break;
      case CaseColumn::q_max_C_kg:
        parsed.request.q_max_C_kg = parse_number(f, column, [](double x) { return x > 0.0; });
        break;
      case CaseColumn::model: parsed.request.law_set = parse_law_set(f, "model"); break;
      case CaseColumn::dipole: parsed.request.env.dipole = parse_dipole_polarity(f, "dipole"); break;
      case CaseColumn::objective: parsed.optimize.objective = parse_objective(f, "objective"); break;
      case CaseColumn::perigee_altitude_min_km:
        parsed.optimize.perigee_altitude_min_km = parse_number(f, column, [](double x) { return x >= 0.0; });
        break;
      case CaseColumn::pipeline:
        validate_pipeline(f);
        parsed.optimize.pipeline = f;
        break;
      case CaseColumn::seed: parsed.optimize.seed = parse_seed(f); break;
    }
  }
}

// Splits and parses `row`, then calls finish(parsed, out); InputError from either becomes the
// row's error.
template <class Finish>
BatchRow process_case(const CaseLayout& layout, BatchMode mode, const CaseLine& row, const BatchOptions& options,
                      Finish finish) {
  BatchRow out;
  out.line = row.line;
  std::array<std::string_view, case_column_count> fields;
  const std::size_t count = split_fields(row.text, fields);
  if (count != layout.columns.size()) {
    out.error = fmt::format("wrong number of fields: {} found, the header has {} ({})", count,
                            layout.columns.size(), join_keys(layout.columns));
    return out;
  }
  const auto name_at = std::find(layout.columns.begin(), layout.columns.end(), CaseColumn::name);
  if (name_at != layout.columns.end()) out.name = fields[static_cast<std::size_t>(name_at - layout.columns.begin())];
  ParsedCase parsed{options.defaults, options.optimize, false};
  out.values.theta_lo_deg = units::rad_to_deg(options.defaults.window.lo_rad);
  out.values.theta_hi_deg = units::rad_to_deg(options.defaults.window.hi_rad);
  parsed.window_given = layout.has(CaseColumn::sun_longitude_deg) || layout.has(CaseColumn::theta_lo_deg);
  try {
    parse_fields(layout, mode, std::span(fields).first(count), parsed, out.values);
    // Without window columns the defaults stand as they are, not through a degree round trip.
    if (parsed.window_given)
      parsed.request.window = {units::deg_to_rad(out.values.theta_lo_deg), units::deg_to_rad(out.values.theta_hi_deg)};
    finish(parsed, out);
  } catch (const InputError& e) {
    out.error = e.what();
  }
  return out;
}

// The row as a problem file (docs/problems.md), so that parse_problem applies every check a
// problem file gets. Numbers in shortest round-trip form; every string has been validated.
std::string problem_toml(const ParsedCase& parsed, const CaseValues& v, std::size_t line) {
  const EvaluationRequest& rq = parsed.request;
  std::string toml = fmt::format(
      "name = \"line {}\"\nmodel = \"{}\"\ndipole = \"{}\"\n"
      "[environment]\nsrp_accel_m_s2 = {}\nsun_longitude_deg = [{}, {}]\n[orbit]\n",
      line, to_string(rq.law_set), to_string(rq.env.dipole), rq.env.srp_accel_m_s2,
      units::rad_to_deg(rq.window.lo_rad), units::rad_to_deg(rq.window.hi_rad));
  for (const Element el : elements) {
    const auto k = static_cast<std::size_t>(el);
    if (v.lo[k] == v.hi[k]) toml += fmt::format("{} = {}\n", element_key(el), v.lo[k]);
    else toml += fmt::format("{} = [{}, {}]\n", element_key(el), v.lo[k], v.hi[k]);
  }
  toml += fmt::format(
      "[objective]\nminimize = \"{}\"\n[constraints]\nq_max_C_kg = {}\nperigee_altitude_min_km = {}\n"
      "[solver]\npipeline = \"{}\"\nseed = {}\n",
      to_string(parsed.optimize.objective), rq.q_max_C_kg, parsed.optimize.perigee_altitude_min_km,
      parsed.optimize.pipeline, parsed.optimize.seed);
  return toml;
}

// "orbit.e" -> "e", "objective.minimize" -> "objective": the column the user wrote.
std::string column_of_problem_key(std::string_view key) {
  const auto dot = key.rfind('.');
  const std::string_view last = dot == std::string_view::npos ? key : key.substr(dot + 1);
  return last == "minimize" ? "objective" : std::string(last);
}

using CsvBuffer = fmt::memory_buffer;

void append_text(CsvBuffer& out, std::string_view text) { out.append(text.data(), text.data() + text.size()); }

// Shortest round-trip form, so that results.csv holds exactly the doubles the library returned.
void append_number(CsvBuffer& out, double value) { fmt::format_to(fmt::appender(out), FMT_COMPILE("{}"), value); }

void append_optional(CsvBuffer& out, const std::optional<double>& value) {
  if (value) append_number(out, *value);
}

// RFC 4180: a field with a comma, a quote or a line break is quoted, quotes doubled.
void append_csv_text(CsvBuffer& out, std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) {
    append_text(out, text);
    return;
  }
  out.push_back('"');
  for (const char c : text) {
    if (c == '"') out.push_back('"');
    out.push_back(c);
  }
  out.push_back('"');
}

// Each item followed by a comma.
template <class... Items>
void append_fields(CsvBuffer& out, const Items&... items) {
  const auto one = [&](const auto& item) {
    using T = std::decay_t<decltype(item)>;
    if constexpr (std::is_same_v<T, double>) append_number(out, item);
    else if constexpr (std::is_same_v<T, std::optional<double>>) append_optional(out, item);
    else append_csv_text(out, item);
    out.push_back(',');
  };
  (one(items), ...);
}

// results.csv columns after line (and name), up to the error.
constexpr std::string_view evaluate_columns =
    "a_km,e,i_deg,h_deg,g_deg,model,dipole,srp_accel_m_s2,theta_lo_deg,theta_hi_deg,q_max_C_kg,"
    "srp_hdot_rad_s,srp_gdot_rad_s,lorentz_hdot_rad_s_per_C_kg,lorentz_gdot_rad_s_per_C_kg,"
    "q_h_C_kg,q_g_C_kg,peak_q_h_C_kg,peak_q_g_C_kg,peak_q_C_kg,feasible,margin_C_kg,margin_rel,"
    "q_h_status,q_g_status,";
constexpr std::string_view optimize_columns =
    "a_km,e,i_deg,h_deg,g_deg,model,dipole,srp_accel_m_s2,theta_lo_deg,theta_hi_deg,q_max_C_kg,"
    "objective,perigee_altitude_min_km,pipeline,seed,"
    "opt_a_km,opt_e,opt_i_deg,opt_h_deg,opt_g_deg,peak_q_h_C_kg,peak_q_g_C_kg,peak_q_C_kg,objective_C_kg,"
    "feasible,usable,margin_C_kg,margin_rel,status,evaluations,quadrature_relative_difference,message,";

void append_margin(CsvBuffer& out, const BatchRow& row) {
  const auto m = margin(row);
  append_fields(out, m ? std::optional(m->C_kg) : std::nullopt, m ? std::optional(m->relative) : std::nullopt);
}

void append_evaluated(CsvBuffer& out, const BatchRow& row) {
  const Evaluation& ev = *row.evaluation;
  const EvaluationRequest& rq = ev.request;
  const CaseValues& v = row.values;
  for (const double x : v.lo) append_fields(out, x);
  append_fields(out, to_string(rq.law_set), to_string(rq.env.dipole), rq.env.srp_accel_m_s2, v.theta_lo_deg,
                v.theta_hi_deg, rq.q_max_C_kg, ev.srp_hdot_rad_s, ev.srp_gdot_rad_s, ev.lorentz_hdot_rad_s_per_C_kg,
                ev.lorentz_gdot_rad_s_per_C_kg, ev.at_lo.q_h.q_C_kg, ev.at_lo.q_g.q_C_kg, ev.peak.q_h.q_C_kg,
                ev.peak.q_g.q_C_kg, ev.peak.q.q_C_kg, ev.feasible ? "true" : "false");
  append_margin(out, row);
  append_fields(out, to_string(ev.peak.q_h.status), to_string(ev.peak.q_g.status));
}

void append_optimized(CsvBuffer& out, const BatchRow& row) {
  const Problem& p = row.optimum->problem;
  const Summary& s = row.optimum->summary;
  const CaseValues& v = row.values;
  for (std::size_t k = 0; k < element_count; ++k) {
    if (v.lo[k] == v.hi[k]) append_fields(out, v.lo[k]);
    else fmt::format_to(fmt::appender(out), FMT_COMPILE("{}:{},"), v.lo[k], v.hi[k]);
  }
  append_fields(out, to_string(p.law_set), to_string(p.env.dipole), p.env.srp_accel_m_s2, v.theta_lo_deg,
                v.theta_hi_deg, p.constraints.q_max_C_kg, to_string(p.objective),
                units::m_to_km(p.constraints.perigee_altitude_min_m), p.solver.pipeline);
  fmt::format_to(fmt::appender(out), FMT_COMPILE("{},"), s.seed);
  for (const double x : s.orbit_edge_units) append_fields(out, x);
  append_fields(out, s.peaks.q_h.q_C_kg, s.peaks.q_g.q_C_kg, s.peaks.q.q_C_kg, s.objective_value.q_C_kg,
                s.feasible ? "true" : "false", s.usable ? "true" : "false");
  append_margin(out, row);
  append_fields(out, to_string(s.status));
  fmt::format_to(fmt::appender(out), FMT_COMPILE("{},"), s.evaluations);
  append_fields(out, s.verification.relative_difference, s.message);
}

void append_results_csv_line(CsvBuffer& out, const BatchRow& row, BatchMode mode, bool with_name) {
  fmt::format_to(fmt::appender(out), FMT_COMPILE("{},"), row.line);
  if (with_name) append_fields(out, row.name);
  if (!row.good()) {
    const std::string_view columns = mode == BatchMode::evaluate ? evaluate_columns : optimize_columns;
    for (std::size_t k = std::count(columns.begin(), columns.end(), ','); k > 0; --k) out.push_back(',');
  } else if (row.evaluation) {
    append_evaluated(out, row);
  } else {
    append_optimized(out, row);
  }
  append_csv_text(out, row.error);
  out.push_back('\n');
}

// The rows of one block and their results.csv text, filled chunk by chunk by whichever thread
// takes the chunk.
struct Block {
  std::size_t begin = 0;
  std::size_t chunk_rows = 1;
  std::size_t chunks = 0;
  std::vector<BatchRow> rows;
  std::vector<std::string> csv;
  std::atomic<std::size_t> next_chunk{0};
  std::atomic<std::size_t> finished_chunks{0};

  void reset(std::size_t first_row, std::size_t count, std::size_t rows_per_chunk) {
    begin = first_row;
    chunk_rows = rows_per_chunk;
    chunks = (count + rows_per_chunk - 1) / rows_per_chunk;
    rows.resize(count);
    csv.resize(chunks);
    next_chunk = 0;
    finished_chunks = 0;
  }
};

}  // namespace

std::string_view column_key(CaseColumn column) { return spec(column).key; }

bool CaseLayout::has(CaseColumn column) const {
  return std::find(columns.begin(), columns.end(), column) != columns.end();
}

CasesFile read_cases(std::string_view text, std::string source, BatchMode mode) {
  CasesFile out;
  out.source = std::move(source);
  out.mode = mode;
  constexpr std::string_view utf8_bom = "\xEF\xBB\xBF";
  if (text.starts_with(utf8_bom)) text.remove_prefix(utf8_bom.size());
  bool have_header = false;
  std::string_view header;
  for (std::size_t line = 1; !text.empty(); ++line) {
    const auto newline = text.find('\n');
    std::string_view content = text.substr(0, newline);
    text.remove_prefix(newline == std::string_view::npos ? text.size() : newline + 1);
    if (content.ends_with('\r')) content.remove_suffix(1);
    const std::string_view trimmed = trim(content);
    if (trimmed.empty() || trimmed.starts_with('#')) continue;
    if (!have_header) {
      have_header = true;
      header = content;
      out.header_line = line;
    } else {
      out.rows.push_back({line, content});
    }
  }
  if (!have_header)
    throw InputError(out.source, "a file without a header line",
                     "a CSV file whose first line names the columns, e.g. a_km,e,i_deg,h_deg,g_deg (docs/batch.md)");

  const std::string field = fmt::format("{}:{} header", out.source, out.header_line);
  const auto refuse = [&](const std::string& allowed) { throw InputError(field, std::string(header), allowed); };
  std::vector<std::string_view> unknown;
  std::vector<CaseColumn> repeated, optimize_only;
  std::string_view rest = header;
  while (true) {
    const auto comma = rest.find(',');
    const std::string_view key = trim(rest.substr(0, comma));
    const auto it = std::find_if(column_specs.begin(), column_specs.end(), [&](const ColumnSpec& s) { return s.key == key; });
    if (it == column_specs.end()) unknown.push_back(key);
    else if (out.layout.has(it->column)) repeated.push_back(it->column);
    else out.layout.columns.push_back(it->column);
    if (it != column_specs.end() && it->optimize_only && mode == BatchMode::evaluate) optimize_only.push_back(it->column);
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  if (!unknown.empty()) {
    std::string names;
    for (const auto key : unknown) names += fmt::format("{}\"{}\"", names.empty() ? "" : ", ", key);
    std::vector<CaseColumn> all;
    for (const ColumnSpec& s : column_specs) all.push_back(s.column);
    refuse(fmt::format("known columns only, and {} is not one: the columns are {} (docs/batch.md)", names,
                       join_keys(all)));
  }
  if (!repeated.empty()) refuse(fmt::format("each column once; repeated: {}", join_keys(repeated)));
  if (!optimize_only.empty())
    refuse(fmt::format("{} only with --optimize (each row a problem to solve)", join_keys(optimize_only)));
  std::vector<CaseColumn> missing;
  for (const CaseColumn c : required_columns)
    if (!out.layout.has(c)) missing.push_back(c);
  if (!missing.empty())
    refuse(fmt::format("the required columns {} in any order; missing: {}", join_keys(required_columns),
                       join_keys(missing)));
  if (out.layout.has(CaseColumn::theta_lo_deg) != out.layout.has(CaseColumn::theta_hi_deg))
    refuse("theta_lo_deg and theta_hi_deg together (the window's ends), or neither");
  if (out.layout.has(CaseColumn::sun_longitude_deg) && out.layout.has(CaseColumn::theta_lo_deg))
    refuse("one form of the sun-longitude window: sun_longitude_deg or theta_lo_deg + theta_hi_deg");
  return out;
}

BatchRow evaluate_case(const CaseLayout& layout, const CaseLine& row, const BatchOptions& options) {
  return process_case(layout, BatchMode::evaluate, row, options, [](ParsedCase& parsed, BatchRow& out) {
    const CaseValues& v = out.values;
    parsed.request.orbit = orbit_from_km_deg(v.lo[0], v.lo[1], v.lo[2], v.lo[3], v.lo[4]);
    out.evaluation = evaluate(parsed.request);
  });
}

BatchRow optimize_case(const CaseLayout& layout, const CaseLine& row, const BatchOptions& options) {
  return process_case(layout, BatchMode::optimize, row, options, [&](const ParsedCase& parsed, BatchRow& out) {
    Problem problem;
    try {
      problem = parse_problem(problem_toml(parsed, out.values, row.line), fmt::format("line {}", row.line));
    } catch (const ProblemFileError& e) {
      throw InputError(column_of_problem_key(e.key()), e.value(), e.allowed());
    }
    Summary summary = optimize(problem);
    out.optimum = std::make_shared<const OptimizedCase>(OptimizedCase{std::move(problem), std::move(summary)});
  });
}

std::optional<double> BatchRow::judged_peak_C_kg() const {
  if (evaluation) return evaluation->peak.q.q_C_kg;
  if (optimum) return least_peak_C_kg(optimum->summary);
  return std::nullopt;
}

double BatchRow::q_max_C_kg() const {
  if (evaluation) return evaluation->request.q_max_C_kg;
  if (optimum) return optimum->problem.constraints.q_max_C_kg;
  throw InternalError("q_max of a bad batch row");
}

bool BatchRow::feasible() const {
  if (evaluation) return evaluation->feasible;
  return optimum && optimum->summary.feasible;
}

std::optional<double> peak_to_limit(const BatchRow& row) {
  const std::optional<double> peak = row.judged_peak_C_kg();
  if (!peak) return std::nullopt;
  return *peak / row.q_max_C_kg();
}

std::optional<Margin> margin(const BatchRow& row) {
  const std::optional<double> peak = row.judged_peak_C_kg();
  if (!peak) return std::nullopt;
  const double q_max = row.q_max_C_kg();
  const double m = q_max - *peak;
  return Margin{m, m / q_max};
}

std::string results_csv_header(const CasesFile& cases) {
  return fmt::format("line,{}{}error\n", cases.layout.has(CaseColumn::name) ? "name," : "",
                     cases.mode == BatchMode::evaluate ? evaluate_columns : optimize_columns);
}

void run_batch(const CasesFile& cases, const BatchOptions& options,
               const std::function<void(const BatchBlock&)>& consume,
               const std::function<void(std::size_t)>& on_progress) {
  const bool optimizing = cases.mode == BatchMode::optimize;
  const unsigned threads = optimizing           ? 1u
                           : options.threads != 0 ? options.threads
                                                  : std::max(1u, std::thread::hardware_concurrency());
  // An optimization takes milliseconds to seconds: one row a chunk keeps the progress moving.
  const std::size_t rows_per_chunk = optimizing ? 1 : 512;
  const std::size_t block_rows = std::max<std::size_t>(options.block_rows, 1);
  const std::size_t block_count = (cases.rows.size() + block_rows - 1) / block_rows;
  const bool with_name = cases.layout.has(CaseColumn::name);
  const auto process = optimizing ? &optimize_case : &evaluate_case;

  std::atomic<bool> stop{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  // Takes chunks of `block` until none is left (or the run stops); any thread may call it.
  const auto work_on = [&](Block& block) {
    CsvBuffer text;
    for (std::size_t c = block.next_chunk++; c < block.chunks && !stop; c = block.next_chunk++) {
      try {
        const std::size_t first = c * block.chunk_rows;
        const std::size_t last = std::min(first + block.chunk_rows, block.rows.size());
        text.clear();
        for (std::size_t k = first; k < last; ++k) {
          block.rows[k] = process(cases.layout, cases.rows[block.begin + k], options);
          append_results_csv_line(text, block.rows[k], cases.mode, with_name);
        }
        block.csv[c].assign(text.data(), text.size());
        if (on_progress) on_progress(last - first);
      } catch (...) {
        std::lock_guard lock(error_mutex);
        if (!error) error = std::current_exception();
        stop = true;
      }
      ++block.finished_chunks;
      block.finished_chunks.notify_all();
    }
  };

  // Two blocks in flight: while the calling thread consumes one (writing it out, typically), the
  // helpers evaluate the next, so that the output never leaves a core idle.
  std::array<Block, 2> blocks;
  if (block_count > 0) blocks[0].reset(0, std::min(block_rows, cases.rows.size()), rows_per_chunk);
  for (std::size_t k = 0; k < block_count && !stop; ++k) {
    Block& now = blocks[k % 2];
    Block* ahead = nullptr;
    if (k + 1 < block_count) {
      ahead = &blocks[(k + 1) % 2];
      const std::size_t first = (k + 1) * block_rows;
      ahead->reset(first, std::min(block_rows, cases.rows.size() - first), rows_per_chunk);
    }
    std::vector<std::jthread> helpers;
    helpers.reserve(threads - 1);
    for (unsigned t = 1; t < threads; ++t)
      helpers.emplace_back([&] {
        work_on(now);
        if (ahead) work_on(*ahead);
      });
    work_on(now);
    for (std::size_t done = now.finished_chunks; done < now.chunks && !stop; done = now.finished_chunks)
      now.finished_chunks.wait(done);
    if (stop) break;
    try {
      consume({now.rows, now.csv});
    } catch (...) {
      stop = true;  // the helpers leave at their next chunk; their threads join on the way out
      throw;
    }
    if (ahead) work_on(*ahead);
  }
  if (error) std::rethrow_exception(error);
}

std::vector<BatchRow> run_batch(const CasesFile& cases, const BatchOptions& options) {
  std::vector<BatchRow> all;
  all.reserve(cases.rows.size());
  run_batch(cases, options, [&](const BatchBlock& block) { all.insert(all.end(), block.rows.begin(), block.rows.end()); });
  return all;
}

BatchSummary::BatchSummary(std::size_t worst_count, std::size_t error_count)
    : worst_count_(worst_count), error_count_(error_count) {}

void BatchSummary::add(std::span<const BatchRow> rows) {
  const auto worse = [](const BatchRow& a, const BatchRow& b) { return *peak_to_limit(a) > *peak_to_limit(b); };
  for (const BatchRow& row : rows) {
    ++rows_;
    if (!row.good()) {
      ++bad_rows_;
      if (first_errors_.size() < error_count_) first_errors_.push_back(row);
      continue;
    }
    const std::optional<double> peak = row.judged_peak_C_kg();
    if (!peak) {
      ++undefined_peak_;
      continue;
    }
    min_peak_ = std::min(min_peak_.value_or(*peak), *peak);
    max_peak_ = std::max(max_peak_.value_or(*peak), *peak);
    const bool feasible = row.feasible();
    ++(feasible ? feasible_ : infeasible_);
    if (*peak == 0.0) {
      ++zero_peak_;
    } else {
      Bin& bin = histogram_[static_cast<int>(std::floor(std::log10(*peak) * bins_per_decade))];
      ++(feasible ? bin.feasible : bin.infeasible);
    }
    // Rows come in line order, so a tie never displaces the earlier row.
    if (worst_count_ == 0 || (worst_.size() == worst_count_ && !worse(row, worst_.back()))) continue;
    worst_.insert(std::upper_bound(worst_.begin(), worst_.end(), row, worse), row);
    if (worst_.size() > worst_count_) worst_.pop_back();
  }
}

}  // namespace qbal

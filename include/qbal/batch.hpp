#pragma once
// Many orbits at once: a cases file (CSV, one orbit per row, schema in docs/batch.md) evaluated
// row by row with qbal::evaluate on worker threads, or, in optimize mode, each row solved as a
// problem by qbal::optimize; results in input order. A bad row gets the reason it was refused
// (field, value, what is allowed) and never stops or spoils the others. The file is processed in
// blocks, so memory stays bounded however many rows it has.
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "qbal/evaluation.hpp"
#include "qbal/optimizer.hpp"
#include "qbal/problem.hpp"

namespace qbal {

// evaluate: each row is one orbit, evaluated as `qbal eval` does.
// optimize: each row is a problem (problem.hpp): an element may be a free range "LO:HI", and
// qbal::optimize finds the orbit in that box that needs the least peak charge.
enum class BatchMode { evaluate, optimize };

// The columns a cases file may have: a_km, e, i_deg, h_deg, g_deg are required; the others
// override, row by row, the defaults of the batch (BatchOptions).
enum class CaseColumn {
  name,               // a label, passed through to the results
  a_km,
  e,
  i_deg,
  h_deg,
  g_deg,
  srp_accel_m_s2,     // R_c
  theta_lo_deg,       // sun-longitude window, with theta_hi_deg
  theta_hi_deg,
  sun_longitude_deg,  // "T" or "LO:HI", instead of theta_lo_deg / theta_hi_deg
  q_max_C_kg,
  model,              // secular | paper | quadrature
  dipole,             // earth | paper
  // Optimize mode only:
  objective,                // peak_q | peak_q_h | peak_q_g
  perigee_altitude_min_km,
  pipeline,                 // as Problem::solver.pipeline
  seed,
};
inline constexpr std::size_t case_column_count = 17;
std::string_view column_key(CaseColumn column);

// The header of a cases file: which column holds what.
struct CaseLayout {
  std::vector<CaseColumn> columns;  // in file order
  bool has(CaseColumn column) const;
};

// One row of the file: its line number (1-based, counting every line) and its text.
struct CaseLine {
  std::size_t line = 0;
  std::string_view text;
};

// A cases file split into its header and its rows. Views into the text, which must outlive it.
// Blank lines and lines starting with '#' are skipped; their numbers still count.
struct CasesFile {
  std::string source;  // the file name, for messages
  BatchMode mode = BatchMode::evaluate;
  std::size_t header_line = 0;
  CaseLayout layout;
  std::vector<CaseLine> rows;
};

// Throws InputError naming the source and the header line when the file is unusable: no header,
// an unknown or repeated column (or an optimize-only column in evaluate mode), a required column
// missing, theta_lo_deg without theta_hi_deg, or both window forms at once. Never throws for a
// bad row: run_batch reports those.
CasesFile read_cases(std::string_view text, std::string source, BatchMode mode = BatchMode::evaluate);

// The values of one row in the units of the file (km, deg), as given or defaulted.
struct CaseValues {
  // Indexed by Element (problem.hpp): the value, lo == hi; in optimize mode possibly a free range.
  std::array<double, element_count> lo{}, hi{};
  double theta_lo_deg = 0.0, theta_hi_deg = 0.0;
  double element(Element el) const { return lo[static_cast<std::size_t>(el)]; }
};

// An optimize-mode row: the problem it stood for and what the optimizer made of it.
struct OptimizedCase {
  Problem problem;
  Summary summary;
};

struct BatchRow {
  std::size_t line = 0;
  std::string name;
  CaseValues values;                              // meaningful when the row is good
  std::optional<Evaluation> evaluation;           // evaluate mode: exactly what qbal::evaluate returns
  std::shared_ptr<const OptimizedCase> optimum;   // optimize mode
  std::string error;                              // a bad row's reason; empty for a good row

  bool good() const { return evaluation.has_value() || optimum != nullptr; }
  // The charge the row is judged by (C/kg): the peak |q| over the window (evaluate mode), or the
  // objective's peak at the optimum (optimize mode). Empty for a bad row, a singular orbit or an
  // optimization without a usable orbit.
  std::optional<double> judged_peak_C_kg() const;
  double q_max_C_kg() const;  // the row's limit; a good row only
  bool feasible() const;      // judged peak defined and <= q_max
};

// judged_peak / q_max, the measure "worst" sorts by; empty when the peak is undefined.
std::optional<double> peak_to_limit(const BatchRow& row);
// Safety margin to the limit, q_max - judged peak (C/kg), and the same relative to q_max.
struct Margin {
  double C_kg;
  double relative;
};
std::optional<Margin> margin(const BatchRow& row);

// Defaults of the optimize-mode columns (problem.hpp's defaults).
struct OptimizeDefaults {
  ObjectiveKind objective = ObjectiveKind::peak_q;
  double perigee_altitude_min_km = 0.0;
  std::string pipeline = "auto";
  std::uint64_t seed = 1;
};

struct BatchOptions {
  EvaluationRequest defaults;   // law set, environment, window, q_max of rows without those columns
  OptimizeDefaults optimize;
  // 0: one per hardware thread. Optimize mode always runs one row at a time: Ipopt 3.11's linear
  // solver (MUMPS) is not thread-safe, and a solver's seeded random state must not be shared.
  unsigned threads = 0;
  std::size_t block_rows = 1u << 15;
};

// Parses and evaluates (or optimizes) one row. InputError from the row, from qbal::evaluate or
// from qbal::optimize becomes the row's error; InternalError (a bug, not a bad row) propagates.
BatchRow evaluate_case(const CaseLayout& layout, const CaseLine& row, const BatchOptions& options);
BatchRow optimize_case(const CaseLayout& layout, const CaseLine& row, const BatchOptions& options);

// results.csv: one line per input row, in input order (docs/batch.md lists the columns of both
// modes); the lines themselves come from run_batch.
std::string results_csv_header(const CasesFile& cases);

// Consecutive rows of the file, in input order, and their results.csv lines.
struct BatchBlock {
  std::span<const BatchRow> rows;
  std::span<const std::string> csv;  // concatenated, the lines of `rows`
};

// Runs every row on `threads` workers, block by block; `consume` sees the blocks in input order
// on the calling thread, `on_progress` (optional) the number of rows just finished, from the
// workers. Results do not depend on the thread count. An exception from `consume` or from a
// worker stops the run and propagates.
void run_batch(const CasesFile& cases, const BatchOptions& options,
               const std::function<void(const BatchBlock&)>& consume,
               const std::function<void(std::size_t)>& on_progress = {});

// All rows at once (for tests and small files).
std::vector<BatchRow> run_batch(const CasesFile& cases, const BatchOptions& options);

// What a batch report shows, accumulated block by block.
class BatchSummary {
 public:
  // Histogram bins are a quarter of a decade of the judged peak: bin k holds [10^(k/4), 10^((k+1)/4)).
  static constexpr int bins_per_decade = 4;
  struct Bin {
    std::size_t feasible = 0;
    std::size_t infeasible = 0;
  };

  BatchSummary(std::size_t worst_count, std::size_t error_count);
  void add(std::span<const BatchRow> rows);

  std::size_t rows() const { return rows_; }
  std::size_t bad_rows() const { return bad_rows_; }
  std::size_t good_rows() const { return rows_ - bad_rows_; }
  std::size_t feasible() const { return feasible_; }
  std::size_t infeasible() const { return infeasible_; }          // judged peak defined and above q_max
  std::size_t undefined_peak() const { return undefined_peak_; }  // singular orbit, or no usable optimum
  std::size_t zero_peak() const { return zero_peak_; }            // feasible with peak 0 (R_c = 0): off a log axis
  const std::map<int, Bin>& histogram() const { return histogram_; }
  // Smallest and largest defined judged peak (C/kg); empty while there is none.
  const std::optional<double>& min_peak() const { return min_peak_; }
  const std::optional<double>& max_peak() const { return max_peak_; }
  // The good rows with the largest peak / q_max, largest first (ties: earlier line first).
  const std::vector<BatchRow>& worst() const { return worst_; }
  // The first bad rows, in input order.
  const std::vector<BatchRow>& first_errors() const { return first_errors_; }

 private:
  std::size_t worst_count_;
  std::size_t error_count_;
  std::size_t rows_ = 0, bad_rows_ = 0, feasible_ = 0, infeasible_ = 0, undefined_peak_ = 0, zero_peak_ = 0;
  std::map<int, Bin> histogram_;
  std::optional<double> min_peak_, max_peak_;
  std::vector<BatchRow> worst_;
  std::vector<BatchRow> first_errors_;
};

}  // namespace qbal

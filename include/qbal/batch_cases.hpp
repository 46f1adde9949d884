#pragma once
// The cases-file front end of batch (schema in docs/batch.md): the header read into a layout, and
// each row read straight into what it stands for, an EvaluationRequest (evaluate mode) or a
// Problem checked by validate() (optimize mode); no problem-file text in between. A bad row gets
// the reason it was refused, naming its column.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "qbal/evaluation.hpp"
#include "qbal/problem.hpp"
#include "qbal/shadow.hpp"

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
  shadow,             // none | cylindrical | conical
  // Optimize mode only:
  objective,                // an objective key (objective.hpp): switched:h+g | constant:h | ...
  perigee_altitude_min_km,
  pipeline,                 // as Problem::solver.pipeline
  seed,
};
inline constexpr std::size_t case_column_count = 18;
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

// Defaults of the optimize-mode columns (problem.hpp's defaults).
struct OptimizeDefaults {
  Objective objective;
  double perigee_altitude_min_km = 0.0;
  PipelinePlan pipeline = parse_pipeline("auto");
  std::uint64_t seed = 1;
};

// One row, read: its name, its values, and what it stands for; or why it was refused.
struct CaseRead {
  std::string name;
  CaseValues values;
  EvaluationRequest request;       // evaluate mode: the row's orbit and settings
  ShadowModel shadow = ShadowModel::none;  // evaluate mode; in optimize mode it is the problem's
  std::optional<Problem> problem;  // optimize mode: the row's problem, validated
  std::string error;               // a bad row's reason, naming the column; empty for a good row
};

// Reads one row against `layout`; columns the row lacks take `defaults` and `optimize`.
CaseRead read_case(const CaseLayout& layout, BatchMode mode, const CaseLine& row, const EvaluationRequest& defaults,
                   const OptimizeDefaults& optimize);

}  // namespace qbal

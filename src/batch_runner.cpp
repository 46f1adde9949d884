#include "qbal/batch_runner.hpp"

#include <algorithm>
#include <cmath>
#include <atomic>
#include <exception>
#include <fmt/compile.h>
#include <fmt/format.h>
#include <mutex>
#include <thread>

#include "csv_fields.hpp"
#include "farm_encoding.hpp"
#include "qbal/cores.hpp"
#include "qbal/errors.hpp"

namespace qbal {

namespace {

// results.csv columns after line (and name), up to the error.
constexpr std::string_view evaluate_columns =
    "a_km,e,i_deg,h_deg,g_deg,model,dipole,shadow,srp_accel_m_s2,theta_lo_deg,theta_hi_deg,q_max_C_kg,"
    "srp_hdot_rad_s,srp_gdot_rad_s,lorentz_hdot_rad_s_per_C_kg,lorentz_gdot_rad_s_per_C_kg,"
    "q_h_C_kg,q_g_C_kg,peak_q_h_C_kg,peak_q_g_C_kg,peak_q_C_kg,"
    "shadow_fraction,shadow_peak_q_h_C_kg,shadow_peak_q_g_C_kg,shadow_peak_q_C_kg,feasible,margin_C_kg,margin_rel,"
    "q_h_status,q_g_status,";
constexpr std::string_view optimize_columns =
    "a_km,e,i_deg,h_deg,g_deg,model,dipole,shadow,srp_accel_m_s2,theta_lo_deg,theta_hi_deg,q_max_C_kg,"
    "objective,perigee_altitude_min_km,pipeline,seed,"
    "opt_a_km,opt_e,opt_i_deg,opt_h_deg,opt_g_deg,peak_q_h_C_kg,peak_q_g_C_kg,peak_q_C_kg,objective_C_kg,"
    "feasible,usable,active_constraints,margin_C_kg,margin_rel,status,evaluations,quadrature_relative_difference,"
    "verification_status,"
    "message,";

void append_margin(CsvBuffer& out, const BatchRow& row) {
  const auto m = margin(row);
  append_fields(out, m ? std::optional(m->C_kg) : std::nullopt, m ? m->relative : std::nullopt);
}

void append_evaluated(CsvBuffer& out, const BatchRow& row) {
  const Evaluation& ev = *row.evaluation;
  const EvaluationRequest& rq = ev.request;
  const CaseValues& v = row.values;
  for (const double x : v.lo) append_fields(out, x);
  append_fields(out, to_string(rq.law_set), to_string(rq.env.dipole), to_string(row.shadow_model()),
                rq.env.srp_accel_m_s2, v.theta_lo_deg, v.theta_hi_deg, rq.q_max_C_kg, ev.srp_hdot_rad_s,
                ev.srp_gdot_rad_s, ev.lorentz_hdot_rad_s_per_C_kg, ev.lorentz_gdot_rad_s_per_C_kg, ev.at_lo.q_h.q_C_kg,
                ev.at_lo.q_g.q_C_kg, ev.peak.q_h.q_C_kg, ev.peak.q_g.q_C_kg, ev.peak.q.q_C_kg);
  if (row.shadow)
    append_fields(out, row.shadow->srp.shadow_fraction, row.shadow->peak.q_h.q_C_kg, row.shadow->peak.q_g.q_C_kg,
                  row.shadow->peak.q.q_C_kg);
  else
    out.append(std::string_view(",,,,"));
  append_fields(out, row.feasible() ? "true" : "false");
  append_margin(out, row);
  append_fields(out, to_string(ev.peak.q_h.status), to_string(ev.peak.q_g.status));
}

void append_optimized(CsvBuffer& out, const BatchRow& row) {
  const Problem& p = row.optimum->problem;
  const Summary& s = row.optimum->summary;
  const CaseValues& v = row.values;
  for (std::size_t k = 0; k < element_count; ++k) {
    if (v.lo[k] == v.hi[k]) {
      append_fields(out, v.lo[k]);
    } else {
      append_number(out, v.lo[k]);
      out.push_back(':');
      append_fields(out, v.hi[k]);
    }
  }
  append_fields(out, to_string(p.law_set), to_string(p.env.dipole), to_string(p.shadow), p.env.srp_accel_m_s2, v.theta_lo_deg,
                v.theta_hi_deg, p.constraints.q_max_C_kg, objective_key(p.objective),
                units::m_to_km(p.constraints.perigee_altitude_min_m), p.solver.pipeline.text);
  fmt::format_to(fmt::appender(out), FMT_COMPILE("{},"), s.seed);
  for (const double x : s.orbit_edge_units) append_fields(out, x);
  // ";" between names, as limits' CSV has them.
  append_fields(out, s.peaks.q_h.q_C_kg, s.peaks.q_g.q_C_kg, s.peaks.q.q_C_kg, s.objective_value.q_C_kg,
                s.feasible ? "true" : "false", s.usable ? "true" : "false", active_constraints_text(s.constraints, ";"));
  append_margin(out, row);
  append_fields(out, to_string(s.status));
  fmt::format_to(fmt::appender(out), FMT_COMPILE("{},"), s.evaluations);
  append_fields(out, s.verification.relative_difference, verification_status(s.verification), s.message);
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

// Reads `row`, then calls finish(read, out) for a row read without error; InputError from either
// becomes the row's error.
template <class Finish>
BatchRow run_case(const CaseLayout& layout, BatchMode mode, const CaseLine& row, const BatchOptions& options,
                  Finish finish) {
  CaseRead read = read_case(layout, mode, row, options.defaults, options.optimize);
  BatchRow out;
  out.line = row.line;
  out.name = std::move(read.name);
  out.values = read.values;
  out.error = std::move(read.error);
  if (!out.error.empty()) return out;
  try {
    finish(read, out);
  } catch (const InputError& e) {
    out.error = e.what();
  }
  return out;
}

}  // namespace

std::string encode_row(const BatchRow& row) {
  if (row.evaluation) throw InternalError("encode_row of an evaluate-mode row");
  encoding::Writer w;
  const bool solved = row.optimum != nullptr;
  encoding::transfer_all(w, row.line, row.name, row.values, row.error, solved);
  if (solved) encoding::transfer_all(w, row.optimum->problem, row.optimum->summary);
  return w.take();
}

BatchRow decode_row(std::string_view bytes) {
  encoding::Reader r(bytes, "a batch row");
  BatchRow row;
  bool solved = false;
  encoding::transfer_all(r, row.line, row.name, row.values, row.error, solved);
  if (solved) {
    auto optimum = std::make_shared<OptimizedCase>();
    encoding::transfer_all(r, optimum->problem, optimum->summary);
    row.optimum = std::move(optimum);
  }
  r.expect_done();
  return row;
}

BatchRow evaluate_case(const CaseLayout& layout, const CaseLine& row, const BatchOptions& options) {
  return run_case(layout, BatchMode::evaluate, row, options, [](const CaseRead& read, BatchRow& out) {
    out.evaluation = evaluate(read.request);
    const EvaluationRequest& rq = read.request;
    if (read.shadow != ShadowModel::none) out.shadow = shadow_charges(rq.orbit, rq.env, rq.window, read.shadow);
  });
}

BatchRow optimize_case(const CaseLayout& layout, const CaseLine& row, const BatchOptions& options) {
  return run_case(layout, BatchMode::optimize, row, options, [](CaseRead& read, BatchRow& out) {
    Summary summary = optimize(*read.problem);
    out.optimum = std::make_shared<const OptimizedCase>(OptimizedCase{std::move(*read.problem), std::move(summary)});
  });
}

std::optional<double> BatchRow::judged_peak_C_kg() const {
  if (shadow) return shadow->peak.q.q_C_kg;
  if (evaluation) return evaluation->peak.q.q_C_kg;
  if (optimum) return least_peak_C_kg(optimum->summary);
  return std::nullopt;
}

double BatchRow::q_max_C_kg() const {
  if (evaluation) return evaluation->request.q_max_C_kg;
  if (optimum) return optimum->problem.constraints.q_max_C_kg;
  throw InternalError("q_max of a bad batch row");
}

ShadowModel BatchRow::shadow_model() const {
  if (optimum) return optimum->problem.shadow;
  if (evaluation) return shadow ? shadow->model : ShadowModel::none;
  throw InternalError("the shadow of a bad batch row");
}

bool BatchRow::feasible() const {
  if (shadow) return shadow->peak.q.q_C_kg && *shadow->peak.q.q_C_kg <= evaluation->request.q_max_C_kg;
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
  const double relative = m / q_max;
  return Margin{m, std::isfinite(relative) ? std::optional(relative) : std::nullopt};
}

std::string results_csv_header(const CasesFile& cases) {
  return fmt::format("line,{}{}error\n", cases.layout.has(CaseColumn::name) ? "name," : "",
                     cases.mode == BatchMode::evaluate ? evaluate_columns : optimize_columns);
}

void run_batch(const CasesFile& cases, const BatchOptions& options,
               const std::function<void(const BatchBlock&)>& consume,
               const std::function<void(std::size_t)>& on_progress) {
  const bool optimizing = cases.mode == BatchMode::optimize;
  const std::size_t block_rows = std::max<std::size_t>(options.block_rows, 1);
  const bool with_name = cases.layout.has(CaseColumn::name);
  if (optimizing && options.farm) {
    // The farm balances the rows of a block over its workers; this thread formats and consumes.
    std::vector<BatchRow> rows;
    CsvBuffer text;
    for (std::size_t first = 0; first < cases.rows.size(); first += block_rows) {
      rows.assign(std::min(block_rows, cases.rows.size() - first), BatchRow{});
      options.farm(first, rows, on_progress);
      text.clear();
      for (const BatchRow& row : rows) append_results_csv_line(text, row, cases.mode, with_name);
      const std::string csv(text.data(), text.size());
      consume({rows, std::span(&csv, 1)});
    }
    return;
  }
  // An optimization takes milliseconds to seconds: one row a chunk keeps the progress moving.
  const std::size_t rows_per_chunk = optimizing ? 1 : 512;
  const std::size_t threads =
      optimizing ? 1 : thread_count(options.threads, (cases.rows.size() + rows_per_chunk - 1) / rows_per_chunk);
  const std::size_t block_count = (cases.rows.size() + block_rows - 1) / block_rows;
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
    for (std::size_t t = 1; t < threads; ++t)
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

}  // namespace qbal

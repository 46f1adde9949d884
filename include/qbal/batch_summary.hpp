#pragma once
// What a batch report shows, accumulated block by block from the runner's rows.
#include <cstddef>
#include <map>
#include <optional>
#include <span>
#include <vector>

#include "qbal/batch_runner.hpp"

namespace qbal {

// What a batch report shows, accumulated block by block.
class BatchSummary {
 public:
  // Histogram bins are a quarter of a decade of the judged peak: bin k holds [10^(k/4), 10^((k+1)/4)).
  static constexpr int bins_per_decade = 4;
  struct Bin {
    std::size_t feasible = 0;
    std::size_t infeasible = 0;
  };

  // Keeps the worst_count worst rows, and the first `first_count` bad rows and rows with an
  // undefined peak.
  BatchSummary(std::size_t worst_count, std::size_t first_count);
  void add(std::span<const BatchRow> rows);

  std::size_t rows() const { return rows_; }
  std::size_t bad_rows() const { return bad_rows_; }
  std::size_t good_rows() const { return rows_ - bad_rows_; }
  std::size_t feasible() const { return feasible_; }
  std::size_t infeasible() const { return infeasible_; }          // judged peak defined and above q_max
  std::size_t undefined_peak() const { return undefined_peak_; }  // singular orbit, or no usable optimum
  std::size_t zero_peak() const { return zero_peak_; }            // feasible with peak 0 (R_c = 0): off a log axis
  // part / good_rows(), or empty when there are no good rows: no share of nothing is 0%.
  std::optional<double> share_of_good_rows(std::size_t part) const {
    if (good_rows() == 0) return std::nullopt;
    return static_cast<double>(part) / static_cast<double>(good_rows());
  }
  const std::map<int, Bin>& histogram() const { return histogram_; }
  // Smallest and largest defined judged peak (C/kg); empty while there is none.
  const std::optional<double>& min_peak() const { return min_peak_; }
  const std::optional<double>& max_peak() const { return max_peak_; }
  // The good rows with the largest peak / q_max, largest first (ties: earlier line first).
  const std::vector<BatchRow>& worst() const { return worst_; }
  // The first bad rows, in input order.
  const std::vector<BatchRow>& first_errors() const { return first_errors_; }
  // The first good rows whose judged peak is undefined (a singular orbit, no usable optimum), in
  // input order: the report names them, since a count alone says nothing of which rows they are.
  const std::vector<BatchRow>& first_undefined() const { return first_undefined_; }

 private:
  std::size_t worst_count_;
  std::size_t first_count_;
  std::size_t rows_ = 0, bad_rows_ = 0, feasible_ = 0, infeasible_ = 0, undefined_peak_ = 0, zero_peak_ = 0;
  std::map<int, Bin> histogram_;
  std::optional<double> min_peak_, max_peak_;
  std::vector<BatchRow> worst_;
  std::vector<BatchRow> first_errors_;
  std::vector<BatchRow> first_undefined_;
};

}  // namespace qbal

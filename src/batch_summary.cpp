#include "qbal/batch_summary.hpp"

#include <algorithm>
#include <cmath>

namespace qbal {

BatchSummary::BatchSummary(std::size_t worst_count, std::size_t first_count)
    : worst_count_(worst_count), first_count_(first_count) {}

void BatchSummary::add(std::span<const BatchRow> rows) {
  const auto worse = [](const BatchRow& a, const BatchRow& b) { return *peak_to_limit(a) > *peak_to_limit(b); };
  for (const BatchRow& row : rows) {
    ++rows_;
    if (!row.good()) {
      ++bad_rows_;
      if (first_errors_.size() < first_count_) first_errors_.push_back(row);
      continue;
    }
    const std::optional<double> peak = row.judged_peak_C_kg();
    if (!peak) {
      ++undefined_peak_;
      if (first_undefined_.size() < first_count_) first_undefined_.push_back(row);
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

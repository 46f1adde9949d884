// Optimize-mode rows on a farm (batch_runner.hpp): a row carried as encode_row bytes comes back
// with every field, so a farm that hands rows back in any order gives the results.csv text of a
// run in this process; bytes encode_row did not make are refused.
#include <gtest/gtest.h>

#include <functional>
#include <span>
#include <string>
#include <vector>

#include "qbal/batch.hpp"
#include "qbal/errors.hpp"

namespace {

using qbal::BatchOptions;
using qbal::BatchRow;

// Two boxes, a row validate() refuses, a row with an explicit seed and pipeline (on the balance
// laws' objective, milliseconds each), and a small switched row whose Objective carries a held set.
const std::string cases_text =
    "name,a_km,e,i_deg,h_deg,g_deg,sun_longitude_deg,perigee_altitude_min_km,seed,pipeline,objective\n"
    "leo,6878:7378,0.001:0.1,45,0:360,0:360,0:360,300,1,auto,larger_single_element_charge\n"
    "gso,42160,0.01:0.5,45,0:360,0:360,0:90,300,7,auto,constant:g\n"
    "reversed,7100,0.3:0.1,45,0,0,0,0,1,auto,larger_single_element_charge\n"
    "mma,7000:7200,0.01:0.05,60,10:40,20,45,200,3,LD_MMA,constant:h\n"
    "switched,7100,0.05,45,40,20:60,30,0,5,auto,switched:h+g\n";

struct Finished {
  std::vector<BatchRow> rows;
  std::string csv;
};

Finished run(const qbal::CasesFile& cases, const BatchOptions& options, const std::function<void(std::size_t)>& progress = {}) {
  Finished out;
  qbal::run_batch(
      cases, options,
      [&](const qbal::BatchBlock& block) {
        out.rows.insert(out.rows.end(), block.rows.begin(), block.rows.end());
        for (const std::string& text : block.csv) out.csv += text;
      },
      progress);
  return out;
}

TEST(BatchFarm, RowsCarriedAsBytesInAnyOrderGiveTheResultsOfThisProcess) {
  const qbal::CasesFile cases = qbal::read_cases(cases_text, "c.csv", qbal::BatchMode::optimize);
  BatchOptions options;
  options.block_rows = 3;  // two blocks: the farm sees rows [0, 3) and [3, 5)
  const Finished here = run(cases, options);
  ASSERT_EQ(here.rows.size(), 5u);
  EXPECT_EQ(here.rows[2].error, "e = 0.3:0.1 is not allowed: a range [lo, hi] with lo <= hi");

  std::vector<std::size_t> asked;
  options.farm = [&](std::size_t first, std::span<BatchRow> rows, const std::function<void(std::size_t)>& progress) {
    for (std::size_t k = rows.size(); k-- > 0;) {  // last row first
      asked.push_back(first + k);
      rows[k] = qbal::decode_row(qbal::encode_row(qbal::optimize_case(cases.layout, cases.rows[first + k], options)));
      progress(1);
    }
  };
  std::size_t progressed = 0;
  const Finished farmed = run(cases, options, [&](std::size_t n) { progressed += n; });
  EXPECT_EQ(asked, (std::vector<std::size_t>{2, 1, 0, 4, 3}));
  EXPECT_EQ(progressed, 5u);
  ASSERT_TRUE(farmed.rows[4].optimum);
  EXPECT_EQ(farmed.rows[4].optimum->problem.objective, qbal::Objective::switched(qbal::HeldSet{qbal::Element::h,
                                                                                               qbal::Element::g}));
  EXPECT_EQ(farmed.csv, here.csv);

  // Beyond what results.csv shows: the optimizer's runs and constraint reports come back whole.
  for (std::size_t k = 0; k < here.rows.size(); ++k) {
    const BatchRow& a = here.rows[k];
    const BatchRow& b = farmed.rows[k];
    EXPECT_EQ(b.line, a.line);
    EXPECT_EQ(b.name, a.name);
    EXPECT_EQ(b.error, a.error);
    ASSERT_EQ(b.optimum == nullptr, a.optimum == nullptr) << k;
    if (!a.optimum) continue;
    const qbal::Summary& s = a.optimum->summary;
    const qbal::Summary& t = b.optimum->summary;
    EXPECT_EQ(t.message, s.message);
    EXPECT_EQ(t.orbit.a_m, s.orbit.a_m);
    EXPECT_EQ(t.pipeline, s.pipeline);
    ASSERT_EQ(t.runs.size(), s.runs.size());
    ASSERT_FALSE(s.runs.empty());
    EXPECT_EQ(t.runs.back().stage, s.runs.back().stage);
    EXPECT_EQ(t.runs.back().objective_C_kg, s.runs.back().objective_C_kg);
    ASSERT_EQ(t.constraints.size(), s.constraints.size());
    EXPECT_EQ(t.constraints.front().name, s.constraints.front().name);
    EXPECT_EQ(t.constraints.front().value, s.constraints.front().value);
    EXPECT_EQ(b.optimum->problem.solver.pipeline.local, a.optimum->problem.solver.pipeline.local);
    EXPECT_EQ(b.optimum->problem.solver.seed, a.optimum->problem.solver.seed);
  }
}

TEST(BatchFarm, BytesThatAreNotARowAreRefused) {
  const qbal::CasesFile cases = qbal::read_cases(cases_text, "c.csv", qbal::BatchMode::optimize);
  const std::string bytes = qbal::encode_row(qbal::optimize_case(cases.layout, cases.rows[0], BatchOptions{}));
  EXPECT_THROW(qbal::decode_row(std::string_view(bytes).substr(0, bytes.size() - 1)), qbal::InternalError);
  EXPECT_THROW(qbal::decode_row(bytes + "x"), qbal::InternalError);
  EXPECT_THROW(qbal::decode_row(""), qbal::InternalError);
  // A string length larger than what is left is refused before anything is allocated for it.
  std::string huge = bytes.substr(0, sizeof(std::size_t));
  const std::size_t length = std::size_t(1) << 40;
  huge += std::string(reinterpret_cast<const char*>(&length), sizeof length);
  EXPECT_THROW(qbal::decode_row(huge), qbal::InternalError);
  // An evaluate-mode row has no encoding: only optimized rows travel.
  const qbal::CasesFile plain = qbal::read_cases("a_km,e,i_deg,h_deg,g_deg\n7100,0.05,45,40,63\n", "p.csv");
  EXPECT_THROW(qbal::encode_row(qbal::evaluate_case(plain.layout, plain.rows[0], BatchOptions{})), qbal::InternalError);
}

}  // namespace

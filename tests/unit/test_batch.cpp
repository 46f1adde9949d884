// qbal::read_cases, qbal::run_batch and qbal::BatchSummary: the header contract, bad rows that
// never spoil good ones, results identical to qbal::evaluate, and independence of the thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <random>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "qbal/batch.hpp"
#include "qbal/errors.hpp"

namespace {

using qbal::BatchOptions;
using qbal::BatchRow;
using qbal::CaseColumn;

std::string input_error_message(const std::string& text) {
  try {
    qbal::read_cases(text, "cases.csv");
  } catch (const qbal::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ReadCases, ColumnsInAnyOrderAndSkipsBlankAndCommentLinesKeepingLineNumbers) {
  const std::string text =
      "\xEF\xBB\xBF# a comment before the header\r\n"
      "g_deg, h_deg ,i_deg,e,a_km,name\r\n"
      "\r\n"
      "63,40,45,0.05,7100,first\r\n"
      "   # an indented comment\n"
      "1,2,3,0.1,8000,second";  // no final newline
  const qbal::CasesFile cases = qbal::read_cases(text, "cases.csv");
  EXPECT_EQ(cases.header_line, 2u);
  const std::vector<CaseColumn> expected{CaseColumn::g_deg, CaseColumn::h_deg, CaseColumn::i_deg,
                                         CaseColumn::e, CaseColumn::a_km, CaseColumn::name};
  EXPECT_EQ(cases.layout.columns, expected);
  ASSERT_EQ(cases.rows.size(), 2u);
  EXPECT_EQ(cases.rows[0].line, 4u);
  EXPECT_EQ(cases.rows[0].text, "63,40,45,0.05,7100,first");  // the \r is gone
  EXPECT_EQ(cases.rows[1].line, 6u);
  EXPECT_EQ(cases.rows[1].text, "1,2,3,0.1,8000,second");
}

TEST(ReadCases, UnusableFilesAreRefusedWithTheReason) {
  EXPECT_EQ(input_error_message(""),
            "cases.csv = a file without a header line is not allowed: a CSV file whose first line names the "
            "columns, e.g. a_km,e,i_deg,h_deg,g_deg (docs/batch.md)");
  EXPECT_EQ(input_error_message("# only a comment\n\n"), input_error_message(""));
  EXPECT_EQ(input_error_message("a_km,e,i_deg,h_deg\n7100,0.1,45,0\n"),
            "cases.csv:1 header = a_km,e,i_deg,h_deg is not allowed: the required columns "
            "a_km,e,i_deg,h_deg,g_deg in any order; missing: g_deg");
  const std::string unknown = input_error_message("a_km,e,i_deg,h_deg,g_deg,mass_kg,colour\n");
  EXPECT_NE(unknown.find("known columns only, and \"mass_kg\", \"colour\" is not one"), std::string::npos) << unknown;
  EXPECT_NE(input_error_message("a_km,e,i_deg,h_deg,g_deg,e\n").find("each column once; repeated: e"), std::string::npos);
  EXPECT_NE(input_error_message("a_km,e,i_deg,h_deg,g_deg,theta_lo_deg\n").find("theta_lo_deg and theta_hi_deg together"),
            std::string::npos);
  EXPECT_NE(input_error_message("a_km,e,i_deg,h_deg,g_deg,theta_lo_deg,theta_hi_deg,sun_longitude_deg\n")
                .find("one form of the sun-longitude window"),
            std::string::npos);
  EXPECT_NE(input_error_message("\n\n# header on line 4\na_km,e\n").find("cases.csv:4 header"), std::string::npos);
}

// The request a good row stands for, built here from the same numbers without the batch code.
qbal::EvaluationRequest request_for(double a_km, double e, double i_deg, double h_deg, double g_deg,
                                    const qbal::EvaluationRequest& defaults) {
  qbal::EvaluationRequest rq = defaults;
  rq.orbit = qbal::orbit_from_km_deg(a_km, e, i_deg, h_deg, g_deg);
  return rq;
}

void expect_same_charge(const qbal::Charge& a, const qbal::Charge& b, const char* what) {
  EXPECT_EQ(a.q_C_kg, b.q_C_kg) << what;
  EXPECT_EQ(a.status, b.status) << what;
}

void expect_same_evaluation(const qbal::Evaluation& batch, const qbal::Evaluation& direct) {
  EXPECT_EQ(batch.srp_hdot_rad_s, direct.srp_hdot_rad_s);
  EXPECT_EQ(batch.srp_gdot_rad_s, direct.srp_gdot_rad_s);
  EXPECT_EQ(batch.lorentz_hdot_rad_s_per_C_kg, direct.lorentz_hdot_rad_s_per_C_kg);
  EXPECT_EQ(batch.lorentz_gdot_rad_s_per_C_kg, direct.lorentz_gdot_rad_s_per_C_kg);
  expect_same_charge(batch.at_lo.q_h, direct.at_lo.q_h, "q_h at lo");
  expect_same_charge(batch.at_lo.q_g, direct.at_lo.q_g, "q_g at lo");
  expect_same_charge(batch.peak.q_h, direct.peak.q_h, "peak q_h");
  expect_same_charge(batch.peak.q_g, direct.peak.q_g, "peak q_g");
  expect_same_charge(batch.peak.q, direct.peak.q, "peak q");
  EXPECT_EQ(batch.feasible, direct.feasible);
}

struct GoodCase {
  double a_km, e, i_deg, h_deg, g_deg;
};

// Every malformed kind a cases file can hold, each with the exact reason its row must get.
struct BadCase {
  const char* kind;
  std::string text;  // the row (columns name,a_km,e,i_deg,h_deg,g_deg,model)
  std::string error;
};

std::vector<BadCase> bad_cases() {
  return {
      {"too few fields", "few,7100,0.05,45,40",
       "wrong number of fields: 5 found, the header has 7 (name,a_km,e,i_deg,h_deg,g_deg,model)"},
      {"too many fields", "many,7100,0.05,45,40,63,secular,extra",
       "wrong number of fields: 8 found, the header has 7 (name,a_km,e,i_deg,h_deg,g_deg,model)"},
      {"non-number", "typo,7100,0.05x,45,40,63,secular",
       "e = 0.05x is not allowed: a number in [0, 1): qbal treats closed orbits only"},
      {"e >= 1", "open,7100,1.0,45,40,63,secular",
       "e = 1.0 is not allowed: a number in [0, 1): qbal treats closed orbits only"},
      {"perigee under the surface", "low,6500,0.1,45,40,63,secular",
       "a_km = 6500 is not allowed: a perigee radius a(1 - e) of at least the Earth's radius 6378.137 km; "
       "with e = 0.1 it is 5850 km"},
      {"NaN", "nan,7100,0.05,nan,40,63,secular", "i_deg = nan is not allowed: a number in [0, 180] deg"},
      {"infinity", "inf,inf,0.05,45,40,63,secular", "a_km = inf is not allowed: a number in (0, 1e9] (km)"},
      {"empty field", "empty,7100,0.05,45,,63,secular", "h_deg = (empty) is not allowed: a finite angle (deg)"},
      {"unknown model", "model,7100,0.05,45,40,63,keplerian",
       "model = keplerian is not allowed: \"secular\" (time averages, the default), \"paper\" (the printed "
       "equations) or \"quadrature\" (numerical averages of the actual forces)"},
      {"inclination out of range", "incl,7100,0.05,200,40,63,secular",
       "i_deg = 200 is not allowed: a number in [0, 180] deg"},
  };
}

// 200 rows, 10% of them malformed (two of each kind), in a fixed pseudo-random order.
struct MixedBatch {
  std::string text;
  std::vector<GoodCase> good;             // by row index, for the good rows
  std::vector<int> bad;                   // by row index: the kind's index, -1 for the good rows
  std::vector<BadCase> kinds = bad_cases();
};

MixedBatch mixed_batch() {
  MixedBatch m;
  m.text = "name,a_km,e,i_deg,h_deg,g_deg,model\n";
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::size_t rows = 200;
  std::vector<std::size_t> bad_at;
  for (std::size_t k = 0; k < rows; k += 10) bad_at.push_back(k + (k / 10) % 7 + 1);
  const char* models[] = {"secular", "paper", "secular", "quadrature"};
  for (std::size_t k = 0; k < rows; ++k) {
    if (std::find(bad_at.begin(), bad_at.end(), k) != bad_at.end()) {
      const std::size_t kind = std::count_if(m.bad.begin(), m.bad.end(), [](int b) { return b >= 0; }) % m.kinds.size();
      m.text += m.kinds[kind].text + "\n";
      m.bad.push_back(static_cast<int>(kind));
      m.good.push_back({});
      continue;
    }
    const double a = 6878.0 + u(rng) * 35000.0;
    GoodCase c{a, u(rng) * (1.0 - 6478.137 / a), 1.0 + u(rng) * 178.0, u(rng) * 360.0, u(rng) * 360.0};
    if (k == 50) c.e = 0.0;     // singular but valid: q_g undefined
    if (k == 60) c.i_deg = 0.0; // singular but valid: nothing defined
    m.text += fmt::format("orbit-{},{},{},{},{},{},{}\n", k, c.a_km, c.e, c.i_deg, c.h_deg, c.g_deg, models[k % 4]);
    m.good.push_back(c);
    m.bad.push_back(-1);
  }
  return m;
}

BatchOptions full_year_options(unsigned threads) {
  BatchOptions options;
  options.defaults.window = qbal::SunWindow::full_year();
  options.threads = threads;
  return options;
}

TEST(RunBatch, MalformedRowsGetTheirReasonAndEveryGoodRowEqualsEvaluateInOrder) {
  const MixedBatch m = mixed_batch();
  const qbal::CasesFile cases = qbal::read_cases(m.text, "mixed.csv");
  const BatchOptions options = full_year_options(2);
  const std::vector<BatchRow> rows = qbal::run_batch(cases, options);
  ASSERT_EQ(rows.size(), m.good.size());
  std::size_t bad = 0, good = 0;
  std::vector<std::string> kinds_seen;
  const qbal::LawSet law_sets[] = {qbal::LawSet::secular, qbal::LawSet::paper, qbal::LawSet::secular,
                                   qbal::LawSet::quadrature};
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const BatchRow& row = rows[k];
    EXPECT_EQ(row.line, k + 2) << "row " << k;  // the header is line 1
    if (m.bad[k] >= 0) {
      const BadCase& kind = m.kinds[static_cast<std::size_t>(m.bad[k])];
      ++bad;
      EXPECT_FALSE(row.good()) << kind.kind;
      EXPECT_EQ(row.error, kind.error) << kind.kind;
      // Every bad row keeps its name (the first field), as docs/batch.md says; rows with the wrong
      // number of fields lost it before.
      EXPECT_EQ(row.name, kind.text.substr(0, kind.text.find(','))) << kind.kind;
      kinds_seen.push_back(kind.kind);
      continue;
    }
    ++good;
    ASSERT_TRUE(row.good()) << "row " << k << ": " << row.error;
    EXPECT_EQ(row.name, fmt::format("orbit-{}", k));
    const GoodCase& c = m.good[k];
    qbal::EvaluationRequest rq = request_for(c.a_km, c.e, c.i_deg, c.h_deg, c.g_deg, options.defaults);
    rq.law_set = law_sets[k % 4];
    EXPECT_EQ(row.evaluation->request.law_set, rq.law_set);
    expect_same_evaluation(*row.evaluation, qbal::evaluate(rq));
  }
  EXPECT_EQ(bad, 20u);
  EXPECT_EQ(good, 180u);
  for (const BadCase& kind : m.kinds)
    EXPECT_EQ(std::count(kinds_seen.begin(), kinds_seen.end(), kind.kind), 2) << kind.kind;
  EXPECT_EQ(rows[50].evaluation->peak.q_g.status, qbal::ChargeStatus::circular_orbit);
  EXPECT_EQ(rows[60].evaluation->peak.q_h.status, qbal::ChargeStatus::equatorial_orbit);
}

TEST(RunBatch, OptionalColumnsOverrideTheDefaultsRowByRow) {
  const std::string text =
      "a_km,e,i_deg,h_deg,g_deg,srp_accel_m_s2,sun_longitude_deg,q_max_C_kg,dipole\n"
      "7100,0.05,45,40,63,4.2e-5,10:80,0.001,paper\n"
      "7100,0.05,45,40,63,9.2e-5,30,0.03,earth\n"
      "7100,0.05,45,40,63,-1e-5,0,0.03,earth\n"
      "7100,0.05,45,40,63,9.2e-5,0:400,0.03,earth\n"
      "7100,0.05,45,40,63,9.2e-5,0:x,0.03,earth\n"
      "7100,0.05,45,40,63,9.2e-5,0,0,earth\n"
      "7100,0.05,45,40,63,9.2e-5,0,0.03,south\n";
  const std::vector<BatchRow> rows = qbal::run_batch(qbal::read_cases(text, "c.csv"), full_year_options(1));
  ASSERT_EQ(rows.size(), 7u);
  ASSERT_TRUE(rows[0].good()) << rows[0].error;
  qbal::EvaluationRequest rq = request_for(7100, 0.05, 45, 40, 63, {});
  rq.env.srp_accel_m_s2 = 4.2e-5;
  rq.env.dipole = qbal::DipolePolarity::paper;
  rq.window = {qbal::units::deg_to_rad(10.0), qbal::units::deg_to_rad(80.0)};
  rq.q_max_C_kg = 0.001;
  expect_same_evaluation(*rows[0].evaluation, qbal::evaluate(rq));
  EXPECT_EQ(rows[0].values.theta_lo_deg, 10.0);
  EXPECT_EQ(rows[0].values.element(qbal::Element::a), 7100.0);
  EXPECT_EQ(rows[0].values.theta_hi_deg, 80.0);
  ASSERT_TRUE(rows[1].good()) << rows[1].error;
  EXPECT_EQ(rows[1].evaluation->request.window.lo_rad, qbal::units::deg_to_rad(30.0));
  EXPECT_EQ(rows[1].evaluation->request.window.hi_rad, qbal::units::deg_to_rad(30.0));
  EXPECT_EQ(rows[2].error, "srp_accel_m_s2 = -1e-5 is not allowed: a number in [0, 1] (m/s^2)");
  EXPECT_EQ(rows[3].error, "sun_longitude_deg = 0:400 is not allowed: a window of at most 360 deg");
  EXPECT_EQ(rows[4].error,
            "sun_longitude_deg = 0:x is not allowed: a sun longitude T or a window LO:HI in degrees, e.g. 0 or 0:360");
  EXPECT_EQ(rows[5].error, "q_max_C_kg = 0 is not allowed: a finite charge > 0 (C/kg)");
  EXPECT_EQ(rows[6].error,
            "dipole = south is not allowed: \"earth\" (m = -z, the real Earth) or \"paper\" (m = +z, the paper's signs)");
}

// An element beyond its domain by more than the conversion to SI can hold (1e308 km is inf in
// metres) is shown as typed, in the evaluate and the optimize modes alike.
TEST(RunBatch, AnElementThatWouldOverflowInSiIsShownAsTyped) {
  const std::string allowed = "is not allowed: a number in (0, 1e9] (km)";
  const std::vector<BatchRow> evaluated =
      qbal::run_batch(qbal::read_cases("a_km,e,i_deg,h_deg,g_deg\n1e308,0.05,45,40,63\n", "c.csv"), full_year_options(1));
  EXPECT_EQ(evaluated.at(0).error, "a_km = 1e308 " + allowed);
  const qbal::CasesFile optimize_mode =
      qbal::read_cases("a_km,e,i_deg,h_deg,g_deg\n7000:1e308,0.05,45,40,63\n", "c.csv", qbal::BatchMode::optimize);
  const qbal::CaseRead range = qbal::read_case(optimize_mode.layout, qbal::BatchMode::optimize, optimize_mode.rows.at(0),
                                               qbal::EvaluationRequest{}, qbal::OptimizeDefaults{});
  EXPECT_EQ(range.error, "a_km = 7000:1e308 " + allowed);
}

TEST(RunBatch, ThetaColumnsAndASunLongitudeRangeDescribeTheSameWindow) {
  const auto one = [](const std::string& text) {
    const std::vector<BatchRow> rows = qbal::run_batch(qbal::read_cases(text, "c.csv"), full_year_options(1));
    EXPECT_TRUE(rows.at(0).good()) << rows.at(0).error;
    return *rows.at(0).evaluation;
  };
  const qbal::Evaluation a = one("a_km,e,i_deg,h_deg,g_deg,theta_lo_deg,theta_hi_deg\n7100,0.05,45,40,63,20,100\n");
  const qbal::Evaluation b = one("a_km,e,i_deg,h_deg,g_deg,sun_longitude_deg\n7100,0.05,45,40,63,20:100\n");
  expect_same_evaluation(a, b);
  EXPECT_EQ(a.request.window.lo_rad, qbal::units::deg_to_rad(20.0));
}

std::string csv_of(const qbal::CasesFile& cases, const BatchOptions& options) {
  std::string csv = qbal::results_csv_header(cases);
  qbal::run_batch(cases, options, [&](const qbal::BatchBlock& block) {
    for (const std::string& chunk : block.csv) csv += chunk;
  });
  return csv;
}

TEST(RunBatch, ResultsDoNotDependOnThreadsOrBlockSize) {
  const MixedBatch m = mixed_batch();
  const qbal::CasesFile cases = qbal::read_cases(m.text, "mixed.csv");
  BatchOptions reference = full_year_options(1);
  reference.block_rows = 1u << 15;
  const std::string expected = csv_of(cases, reference);
  for (const unsigned threads : {2u, 3u, 8u})
    for (const std::size_t block_rows : {std::size_t{1}, std::size_t{7}, std::size_t{64}, std::size_t{1000}}) {
      BatchOptions options = full_year_options(threads);
      options.block_rows = block_rows;
      EXPECT_EQ(csv_of(cases, options), expected) << threads << " threads, blocks of " << block_rows;
    }
}

TEST(RunBatch, ResultsCsvHasOneLinePerRowAndTheHeaderFieldCountOnEveryLine) {
  const MixedBatch m = mixed_batch();
  const qbal::CasesFile cases = qbal::read_cases(m.text, "mixed.csv");
  const std::string csv = csv_of(cases, full_year_options(2));
  // Quoted fields (errors with commas) may hold commas: count fields outside quotes.
  const auto fields = [](std::string_view line) {
    std::size_t n = 1;
    bool quoted = false;
    for (const char c : line) {
      if (c == '"') quoted = !quoted;
      else if (c == ',' && !quoted) ++n;
    }
    return n;
  };
  std::vector<std::string_view> lines;
  for (std::string_view rest = csv; !rest.empty();) {
    const auto nl = rest.find('\n');
    ASSERT_NE(nl, std::string_view::npos) << "every line ends with a newline";
    lines.push_back(rest.substr(0, nl));
    rest.remove_prefix(nl + 1);
  }
  ASSERT_EQ(lines.size(), cases.rows.size() + 1);
  EXPECT_TRUE(lines[0].starts_with("line,name,a_km,e,i_deg,h_deg,g_deg,model,dipole,"));
  EXPECT_TRUE(lines[0].ends_with(",q_h_status,q_g_status,error"));
  const std::size_t columns = fields(lines[0]);
  for (std::size_t k = 1; k < lines.size(); ++k) {
    EXPECT_EQ(fields(lines[k]), columns) << lines[k];
    EXPECT_TRUE(lines[k].starts_with(fmt::format("{},", cases.rows[k - 1].line))) << lines[k];
  }
  // A malformed row: the reason, quoted because it has commas, and nothing else.
  EXPECT_NE(csv.find(",\"wrong number of fields: 5 found, the header has 7 (name,a_km,e,i_deg,h_deg,g_deg,model)\"\n"),
            std::string::npos);
}

TEST(RunBatch, AnExceptionFromTheConsumerStopsTheRunAndPropagates) {
  const MixedBatch m = mixed_batch();
  const qbal::CasesFile cases = qbal::read_cases(m.text, "mixed.csv");
  for (const unsigned threads : {1u, 2u, 4u}) {
    BatchOptions options = full_year_options(threads);
    options.block_rows = 10;
    std::size_t blocks_seen = 0;
    EXPECT_THROW(qbal::run_batch(cases, options,
                                 [&](const qbal::BatchBlock&) {
                                   if (++blocks_seen == 3) throw std::runtime_error("disk full");
                                 }),
                 std::runtime_error);
    EXPECT_EQ(blocks_seen, 3u);
  }
}

TEST(BatchSummary, CountsHistogramWorstCasesAndFirstErrorsAgreeWithTheRows) {
  const MixedBatch m = mixed_batch();
  const std::vector<BatchRow> rows = qbal::run_batch(qbal::read_cases(m.text, "mixed.csv"), full_year_options(2));
  qbal::BatchSummary summary(5, 3);
  // Added in two pieces, as blocks would come.
  summary.add(std::span(rows).first(77));
  summary.add(std::span(rows).subspan(77));
  std::size_t feasible = 0, infeasible = 0, undefined = 0;
  std::vector<double> ratios;
  for (const BatchRow& row : rows) {
    if (!row.good()) continue;
    const auto& peak = row.evaluation->peak.q.q_C_kg;
    if (!peak) ++undefined;
    else if (*peak <= row.evaluation->request.q_max_C_kg) ++feasible;
    else ++infeasible;
    if (peak) ratios.push_back(*peak / row.evaluation->request.q_max_C_kg);
  }
  EXPECT_EQ(summary.rows(), 200u);
  EXPECT_EQ(summary.bad_rows(), 20u);
  EXPECT_EQ(summary.feasible(), feasible);
  EXPECT_EQ(summary.infeasible(), infeasible);
  EXPECT_EQ(summary.undefined_peak(), undefined);
  EXPECT_EQ(undefined, 2u);  // the circular and the equatorial row
  std::size_t binned = 0;
  for (const auto& [k, bin] : summary.histogram()) {
    binned += bin.feasible + bin.infeasible;
    EXPECT_GE(bin.feasible + bin.infeasible, 1u);
  }
  EXPECT_EQ(binned + summary.zero_peak(), feasible + infeasible);
  std::sort(ratios.begin(), ratios.end(), std::greater<>());
  ASSERT_EQ(summary.worst().size(), 5u);
  for (std::size_t k = 0; k < 5; ++k) EXPECT_EQ(*qbal::peak_to_limit(summary.worst()[k]), ratios[k]);
  ASSERT_EQ(summary.first_errors().size(), 3u);
  EXPECT_LT(summary.first_errors()[0].line, summary.first_errors()[1].line);
  // The circular and the equatorial row, in input order.
  ASSERT_EQ(summary.first_undefined().size(), 2u);
  EXPECT_LT(summary.first_undefined()[0].line, summary.first_undefined()[1].line);
  for (const BatchRow& row : summary.first_undefined()) EXPECT_FALSE(row.judged_peak_C_kg()) << row.line;
  // Kept up to its count, the count of them still whole.
  qbal::BatchSummary one_kept(5, 1);
  one_kept.add(rows);
  ASSERT_EQ(one_kept.first_undefined().size(), 1u);
  EXPECT_EQ(one_kept.first_undefined()[0].line, summary.first_undefined()[0].line);
  EXPECT_EQ(one_kept.undefined_peak(), 2u);
  EXPECT_EQ(summary.first_errors()[0].error, m.kinds[0].error);
  const qbal::Margin margin = *qbal::margin(summary.worst()[0]);
  EXPECT_EQ(margin.C_kg, 0.03 - *summary.worst()[0].evaluation->peak.q.q_C_kg);
  EXPECT_EQ(margin.relative, margin.C_kg / 0.03);
  EXPECT_EQ(*summary.max_peak(), *summary.worst()[0].evaluation->peak.q.q_C_kg);  // one q_max for all rows
}

TEST(BatchSummary, PeaksFallInTheirQuarterDecadeBin) {
  // Three orbits with known peaks: the bins must hold them at floor(4 log10(peak)).
  const std::string text = "a_km,e,i_deg,h_deg,g_deg\n7100,0.05,45,40,63\n42160,0.3,45,90,30\n7100,0.05,45,40,63\n";
  const std::vector<BatchRow> rows = qbal::run_batch(qbal::read_cases(text, "c.csv"), full_year_options(1));
  qbal::BatchSummary summary(10, 10);
  summary.add(rows);
  std::map<int, std::size_t> expected;
  for (const BatchRow& row : rows) ++expected[static_cast<int>(std::floor(4.0 * std::log10(*row.evaluation->peak.q.q_C_kg)))];
  ASSERT_EQ(summary.histogram().size(), expected.size());
  for (const auto& [k, count] : expected) {
    const auto& bin = summary.histogram().at(k);
    EXPECT_EQ(bin.feasible + bin.infeasible, count);
  }
  // Near the paper's LEO point over a full year, peak q_g is 7.55e-3 C/kg (physics notes; the magnitude
  // does not depend on the polarity): bin floor(4 log10(7.55e-3)) = floor(-8.49) = -9.
  EXPECT_EQ(summary.histogram().count(-9), 1u);
  EXPECT_EQ(summary.histogram().at(-9).feasible, 2u);
}

}  // namespace

namespace {

qbal::BatchRow only_row(const std::string& text, qbal::BatchMode mode, const BatchOptions& options) {
  const std::vector<BatchRow> rows = qbal::run_batch(qbal::read_cases(text, "c.csv", mode), options);
  EXPECT_EQ(rows.size(), 1u);
  return rows.at(0);
}

TEST(OptimizeMode, ARowSolvesTheSameProblemAsTheEquivalentProblemFile) {
  const BatchRow row = only_row(
      "name,a_km,e,i_deg,h_deg,g_deg,perigee_altitude_min_km,objective\n"
      "leo,6878:7378,0.001:0.1,45,0:360,0:360,300,larger_single_element_charge\n",
      qbal::BatchMode::optimize, full_year_options(2));
  ASSERT_TRUE(row.good()) << row.error;
  ASSERT_NE(row.optimum, nullptr);
  EXPECT_FALSE(row.evaluation.has_value());
  const qbal::Problem problem = qbal::parse_problem(R"(
name = "the same problem, written by hand"
[environment]
srp_accel_m_s2 = 9.2e-5
sun_longitude_deg = [0, 360]
[orbit]
a_km = [6878, 7378]
e = [0.001, 0.1]
i_deg = 45
h_deg = [0, 360]
g_deg = [0, 360]
[objective]
minimize = "larger_single_element_charge"
[constraints]
q_max_C_kg = 0.03
perigee_altitude_min_km = 300
)");
  const qbal::Summary direct = qbal::optimize(problem);
  const qbal::Summary& batch = row.optimum->summary;
  EXPECT_EQ(batch.orbit_edge_units, direct.orbit_edge_units);
  expect_same_charge(batch.objective_value, direct.objective_value, "objective");
  EXPECT_EQ(batch.feasible, direct.feasible);
  EXPECT_EQ(batch.status, direct.status);
  EXPECT_EQ(*row.judged_peak_C_kg(), *direct.objective_value.q_C_kg);
  EXPECT_EQ(row.q_max_C_kg(), 0.03);
  EXPECT_TRUE(row.feasible());
  // The free ranges are kept as given.
  EXPECT_EQ(row.values.lo[0], 6878.0);
  EXPECT_EQ(row.values.hi[0], 7378.0);
  EXPECT_EQ(row.values.lo[2], row.values.hi[2]);
}

// A switched charge is a charge profile, which has no referee (it is the same under every law
// set): its empty quadrature_relative_difference is explained by verification_status, skipped; a
// balance-law objective is re-evaluated, and says ran beside the number.
TEST(OptimizeMode, TheVerificationStatusSaysWhetherTheQuadratureCheckRan) {
  const qbal::CasesFile cases = qbal::read_cases(
      "a_km,e,i_deg,h_deg,g_deg,sun_longitude_deg,objective\n"
      "7100,0.02:0.1,45,40,63,30,larger_single_element_charge\n"
      "7100,0.02:0.1,45,40,63,30,switched:h\n",
      "c.csv", qbal::BatchMode::optimize);
  const BatchOptions options = full_year_options(1);
  const std::vector<BatchRow> rows = qbal::run_batch(cases, options);
  ASSERT_EQ(rows.size(), 2u);
  ASSERT_TRUE(rows[0].good()) << rows[0].error;
  ASSERT_TRUE(rows[1].good()) << rows[1].error;
  const qbal::Verification& ran = rows[0].optimum->summary.verification;
  const qbal::Verification& skipped = rows[1].optimum->summary.verification;
  EXPECT_EQ(qbal::verification_status(ran), "ran");
  ASSERT_TRUE(ran.relative_difference.has_value());
  EXPECT_LT(*ran.relative_difference, 1e-6);
  EXPECT_EQ(qbal::verification_status(skipped), "skipped");
  EXPECT_FALSE(skipped.relative_difference.has_value());
  EXPECT_FALSE(skipped.skipped.empty());

  const std::string csv = csv_of(cases, options);
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_TRUE(header.ends_with(",status,evaluations,quadrature_relative_difference,verification_status,message,error"))
      << header;
  const std::size_t second = csv.find("\n3,");
  ASSERT_NE(second, std::string::npos) << csv;
  const std::string line_2 = csv.substr(header.size() + 1, second - header.size());
  const std::string line_3 = csv.substr(second + 1);
  EXPECT_NE(line_2.find(fmt::format(",{},ran,", *ran.relative_difference)), std::string::npos) << line_2;
  EXPECT_NE(line_3.find(",,skipped,"), std::string::npos) << line_3;
}

TEST(OptimizeMode, BadProblemsGetTheReasonUnderTheColumnName) {
  const BatchOptions options = full_year_options(1);
  const auto error = [&](const std::string& row) {
    return only_row("a_km,e,i_deg,h_deg,g_deg,objective,perigee_altitude_min_km,seed\n" + row + "\n",
                    qbal::BatchMode::optimize, options)
        .error;
  };
  EXPECT_EQ(error("7100,0.3:0.1,45,0,0,larger_single_element_charge,0,1"), "e = 0.3:0.1 is not allowed: a range [lo, hi] with lo <= hi");
  EXPECT_EQ(error("7100,0.1,45,0,0,peak_x,0,1"),
            "objective = peak_x is not allowed: " + qbal::objective_keys_allowed());
  EXPECT_EQ(error("7100,0.1,45,0,0,larger_single_element_charge,-5,1"),
            "perigee_altitude_min_km = -5 is not allowed: a finite altitude >= 0 (km)");
  EXPECT_EQ(error("7100,0.1,45,0,0,larger_single_element_charge,0,-1"), "seed = -1 is not allowed: an integer in [0, 2^63)");
  EXPECT_EQ(error("7100:x,0.1,45,0,0,larger_single_element_charge,0,1"),
            "a_km = 7100:x is not allowed: a number in (0, 1e9] (km), or a free range LO:HI");
  EXPECT_NE(error("6400:6500,0:0.01,45,0,0,larger_single_element_charge,300,1").find("perigee_altitude_min_km = 300 is not allowed"),
            std::string::npos);
}

TEST(OptimizeMode, RangesAndOptimizeColumnsAreRefusedWhenEvaluating) {
  const BatchRow row = only_row("a_km,e,i_deg,h_deg,g_deg\n6878:7378,0.01,45,0,0\n", qbal::BatchMode::evaluate,
                                full_year_options(1));
  EXPECT_EQ(row.error, "a_km = 6878:7378 is not allowed: a number in (0, 1e9] (km)");
  EXPECT_NE(input_error_message("a_km,e,i_deg,h_deg,g_deg,objective,seed\n")
                .find("objective,seed only with --optimize (each row a problem to solve)"),
            std::string::npos);
}

// A shadow column: a shadowed row is judged by qbal::shadow_charges' peak (as qbal eval --shadow),
// a lit row by the sunlit evaluation, and a bad value is the row's error naming the column, the
// value as typed ("(empty)" for none) and what is allowed. Optimize-mode rows give it to their problem.
TEST(RunBatch, AShadowColumnSetsEachRowsShadow) {
  const std::vector<BatchRow> rows = qbal::run_batch(
      qbal::read_cases("a_km,e,i_deg,h_deg,g_deg,sun_longitude_deg,shadow\n"
                       "7100,0.05,45,40,63,10:100,none\n"
                       "7100,0.05,45,40,63,10:100,conical\n"
                       "7100,0,45,40,63,10:100,cylindrical\n"
                       "7100,0.05,45,40,63,10:100,Conical\n"
                       "7100,0.05,45,40,63,10:100,\n",
                       "c.csv"),
      full_year_options(1));
  ASSERT_EQ(rows.size(), 5u);
  const qbal::SunWindow window{qbal::units::deg_to_rad(10.0), qbal::units::deg_to_rad(100.0)};
  const qbal::Environment env{};
  EXPECT_EQ(rows[0].shadow_model(), qbal::ShadowModel::none);
  EXPECT_FALSE(rows[0].shadow.has_value());
  EXPECT_EQ(rows[0].judged_peak_C_kg(), rows[0].evaluation->peak.q.q_C_kg);
  EXPECT_EQ(rows[1].shadow_model(), qbal::ShadowModel::conical);
  const qbal::ShadowCharges conical =
      qbal::shadow_charges(qbal::orbit_from_km_deg(7100, 0.05, 45, 40, 63), env, window, qbal::ShadowModel::conical);
  ASSERT_TRUE(conical.peak.q.q_C_kg.has_value());
  EXPECT_EQ(rows[1].judged_peak_C_kg(), conical.peak.q.q_C_kg);
  EXPECT_LT(*conical.peak.q.q_C_kg, *rows[0].judged_peak_C_kg()) << "SRP is off for a third of this orbit";
  EXPECT_TRUE(rows[1].feasible());
  EXPECT_EQ(rows[2].shadow_model(), qbal::ShadowModel::cylindrical);
  EXPECT_FALSE(rows[2].judged_peak_C_kg().has_value()) << "q_g of a circular orbit";
  EXPECT_FALSE(rows[2].feasible());
  const std::string allowed =
      " is not allowed: \"none\" (always lit), \"cylindrical\" (umbra only) or \"conical\" (umbra and penumbra)";
  EXPECT_EQ(rows[3].error, "shadow = Conical" + allowed);
  EXPECT_EQ(rows[4].error, "shadow = (empty)" + allowed);

  const BatchRow optimized = only_row("a_km,e,i_deg,h_deg,g_deg,sun_longitude_deg,objective,shadow\n"
                                      "7100,0.02:0.1,45,40,63,30,constant:h,cylindrical\n",
                                      qbal::BatchMode::optimize, full_year_options(1));
  ASSERT_TRUE(optimized.good()) << optimized.error;
  EXPECT_EQ(optimized.optimum->problem.shadow, qbal::ShadowModel::cylindrical);
  EXPECT_EQ(optimized.shadow_model(), qbal::ShadowModel::cylindrical);
}

// The shadowed charges of one orbit are the secular laws': a row of another law set with a shadow
// is refused (it was judged by the secular peak whatever its model said). Optimize-mode rows keep
// it: a problem's quadrature laws integrate arc by arc with the shadow.
TEST(RunBatch, AShadowedRowOfAnotherLawSetThanTheSecularIsRefusedNamingTheModel) {
  const std::vector<BatchRow> rows = qbal::run_batch(
      qbal::read_cases("a_km,e,i_deg,h_deg,g_deg,model,shadow\n"
                       "7100,0.05,45,40,63,quadrature,cylindrical\n"
                       "7100,0.05,45,40,63,paper,conical\n"
                       "7100,0.05,45,40,63,quadrature,none\n"
                       "7100,0.05,45,40,63,secular,conical\n",
                       "c.csv"),
      full_year_options(1));
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].error, "model = quadrature is not allowed: secular with shadow = cylindrical: the charges with a "
                           "shadow are the secular SRP laws over the lit arcs and the secular Lorentz law");
  EXPECT_EQ(rows[1].error, "model = paper is not allowed: secular with shadow = conical: the charges with a shadow are "
                           "the secular SRP laws over the lit arcs and the secular Lorentz law");
  EXPECT_TRUE(rows[2].good()) << rows[2].error;
  EXPECT_TRUE(rows[3].good()) << rows[3].error;
  // Without a model column the law set is the batch's (qbal batch --model), and so named.
  BatchOptions quadrature = full_year_options(1);
  quadrature.defaults.law_set = qbal::LawSet::quadrature;
  const BatchRow unnamed = only_row("a_km,e,i_deg,h_deg,g_deg,shadow\n7100,0.05,45,40,63,conical\n",
                                    qbal::BatchMode::evaluate, quadrature);
  EXPECT_EQ(unnamed.error, "law set of rows without a model column = quadrature is not allowed: secular with shadow = "
                           "conical: the charges with a shadow are the secular SRP laws over the lit arcs and the "
                           "secular Lorentz law");
  const BatchRow optimized = only_row("a_km,e,i_deg,h_deg,g_deg,sun_longitude_deg,objective,model,shadow\n"
                                      "7100,0.02:0.1,45,40,63,30,constant:h,quadrature,cylindrical\n",
                                      qbal::BatchMode::optimize, full_year_options(1));
  EXPECT_TRUE(optimized.good()) << optimized.error;
}

}  // namespace

// Worker processes (src/cli/workers.hpp): every row solved once, in a worker, its bytes delivered
// to this process whatever the number of rows each worker holds; a row's failure ends the run
// naming the worker and the row.
#include "workers.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using qbal::cli::RowCost;
using qbal::cli::WorkerPool;

// A row's bytes: its index and the process that solved it.
std::string solved_by_me(std::size_t index) { return std::to_string(index) + " " + std::to_string(::getpid()); }

TEST(WorkerPool, EveryRowOnceInAWorkerWithOneOrSeveralRowsInHand) {
  for (const RowCost cost : {RowCost::seconds, RowCost::milliseconds}) {
    SCOPED_TRACE(rows_in_flight(cost));
    WorkerPool pool(3, solved_by_me, [](std::size_t index) { return "row " + std::to_string(index); });
    std::vector<int> times(40, 0);
    std::set<std::string> solvers;
    pool.run(5, 30, [&](std::size_t index, std::string bytes) {
      ASSERT_LT(index, times.size());
      ++times[index];
      const std::size_t space = bytes.find(' ');
      ASSERT_NE(space, std::string::npos) << bytes;
      EXPECT_EQ(bytes.substr(0, space), std::to_string(index));
      solvers.insert(bytes.substr(space + 1));
    }, cost);
    for (std::size_t k = 0; k < times.size(); ++k) EXPECT_EQ(times[k], k >= 5 && k < 35 ? 1 : 0) << "row " << k;
    EXPECT_FALSE(solvers.contains(std::to_string(::getpid()))) << "a row was solved in this process";
    EXPECT_GE(solvers.size(), 1u);
    EXPECT_LE(solvers.size(), 3u);
    // The pool serves a second run, as batch's blocks of rows need.
    int second = 0;
    pool.run(0, 4, [&](std::size_t, std::string) { ++second; }, cost);
    EXPECT_EQ(second, 4);
  }
}

// The message of a run of rows [0, rows), several in hand, that must fail; empty, and a failed test,
// when it goes through.
std::string failure_of(WorkerPool& pool, std::size_t rows) {
  try {
    pool.run(0, rows, [](std::size_t, std::string) {}, RowCost::milliseconds);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "the run went through";
  return {};
}

TEST(WorkerPool, ARowThatThrowsEndsTheRunNamingTheWorkerAndTheRow) {
  WorkerPool pool(
      2,
      [](std::size_t index) -> std::string {
        if (index == 7) throw std::runtime_error("row seven is bad");
        return "fine";
      },
      [](std::size_t index) { return "row " + std::to_string(index); });
  const std::string what = failure_of(pool, 12);
  EXPECT_NE(what.find("row seven is bad (worker "), std::string::npos) << what;
  EXPECT_NE(what.find("solving row 7)"), std::string::npos) << what;
}

// Row 0 is slow, the others quick, on two workers. With one row in hand the other worker takes
// rows 1, 2 and 3 while row 0 is solved, so row 0 comes last; with several, row 2 was given to
// row 0's worker with it and must wait for it.
TEST(WorkerPool, WithSeveralRowsInHandARowWaitsBehindTheSlowOneBeforeIt) {
  ASSERT_EQ(rows_in_flight(RowCost::seconds), 1u);
  ASSERT_GE(rows_in_flight(RowCost::milliseconds), 2u);
  const auto slow_first = [](std::size_t index) {
    if (index == 0) ::usleep(300000);
    return std::string("x");
  };
  const auto order = [&](RowCost cost) {
    WorkerPool pool(2, slow_first, [](std::size_t index) { return "row " + std::to_string(index); });
    std::vector<std::size_t> delivered;
    pool.run(0, 4, [&](std::size_t index, std::string) { delivered.push_back(index); }, cost);
    return delivered;
  };
  EXPECT_EQ(order(RowCost::seconds), (std::vector<std::size_t>{1, 2, 3, 0}));
  const std::vector<std::size_t> two = order(RowCost::milliseconds);
  ASSERT_EQ(two.size(), 4u);
  EXPECT_EQ(two[2], 0u);
  EXPECT_EQ(two[3], 2u);
}

// A worker that dies holding several rows is named with the row it was solving, the first it was given.
TEST(WorkerPool, AWorkerThatDiesHoldingSeveralRowsIsNamedWithTheOneItWasSolving) {
  WorkerPool pool(
      2,
      [](std::size_t index) -> std::string {
        if (index == 0) {
          ::usleep(100000);  // row 2 is in its socket by now
          ::raise(SIGKILL);
        }
        return "x";
      },
      [](std::size_t index) { return "row " + std::to_string(index); });
  const std::string what = failure_of(pool, 6);
  EXPECT_NE(what.find("was killed by signal 9 (Killed) while solving row 0;"), std::string::npos) << what;
}

// The nap of the process that hands out rows: none for rows of seconds (no spare row to cover it)
// or before a row is done; otherwise half the spare rows' time at the quickest quarter of the last
// 32 rows, so that neither a slow row among quick ones nor one very quick row sets it; at most 20 ms.
TEST(CoordinatorNap, HalfTheSpareRowsTimeAtTheQuickQuarterOfRecentRows) {
  using namespace std::chrono_literals;
  using Clock = std::chrono::steady_clock;
  const auto nap_for = [](std::chrono::nanoseconds row) {
    return Clock::duration(row * static_cast<long>(rows_in_flight(RowCost::milliseconds) - 1) / 2);
  };
  qbal::cli::CoordinatorNap seconds(RowCost::seconds);
  seconds.row_done(2ms);
  EXPECT_EQ(seconds.length(), Clock::duration::zero());

  qbal::cli::CoordinatorNap quick(RowCost::milliseconds);
  EXPECT_EQ(quick.length(), Clock::duration::zero());
  quick.row_done(2ms);
  EXPECT_EQ(quick.length(), nap_for(2ms));
  // Nine rows of 1 ms and one of 100 ms: the quick ones set it.
  for (int k = 0; k < 9; ++k) quick.row_done(1ms);
  quick.row_done(100ms);
  EXPECT_EQ(quick.length(), nap_for(1ms));
  // 32 rows of 4 ms push the others out of the window, one at a time: after 31 the oldest left is
  // the 100 ms row, which does not set the nap.
  for (int k = 0; k < 31; ++k) quick.row_done(4ms);
  EXPECT_EQ(quick.length(), nap_for(4ms));
  // One row of no time (or a negative one, from a clock) among them: still 4 ms.
  quick.row_done(0ns);
  quick.row_done(-5ns);
  EXPECT_EQ(quick.length(), nap_for(4ms));
  // A quarter of the window quicker (the two of no time and eight of 1 ms): they set it.
  for (int k = 0; k < 8; ++k) quick.row_done(1ms);
  EXPECT_EQ(quick.length(), nap_for(1ms));

  qbal::cli::CoordinatorNap slow_rows(RowCost::milliseconds);
  slow_rows.row_done(1s);
  EXPECT_EQ(slow_rows.length(), Clock::duration(20ms));
}

}  // namespace

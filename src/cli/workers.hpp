#pragma once
// Worker processes on one machine: the rows of a job solved by index in forked copies of this
// process (which hold the same input already), each worker with a few rows in hand, the next
// row to whichever worker finishes one first, so that rows of unequal cost keep every worker busy. Processes,
// not threads: Ipopt 3.11's linear solver (MUMPS) is not thread-safe, and NLopt's random state is
// global. The MPI ranks of mpi_world.hpp take the same SolveRow and DeliverRow.
#include <array>
#include <chrono>
#include <cstddef>
#include <deque>
#include <functional>
#include <string>
#include <sys/types.h>
#include <vector>

namespace qbal::cli {

// One row's result as bytes, computed where the row is solved. An exception is a failure of the
// job (its message is reported); a row's own errors belong in the bytes.
using SolveRow = std::function<std::string(std::size_t index)>;
// What the coordinating process does with a row's bytes.
using DeliverRow = std::function<void(std::size_t index, std::string bytes)>;
// A row as messages name it, e.g. "line 17 of cases.csv".
using DescribeRow = std::function<std::string(std::size_t index)>;

// What one row costs to solve, which decides how many rows a worker or rank holds at once.
enum class RowCost { milliseconds, seconds };
// Several for rows of milliseconds: the next row is at hand when one is done, with no round trip
// between them, and the coordinator may nap (CoordinatorNap). One for rows of seconds: no row
// waits behind another while a worker is free.
std::size_t rows_in_flight(RowCost cost);

// How long the process that hands out rows sleeps once no result is waiting, before it takes all
// that came in meanwhile. Waking it for each result costs a worker's core tens of microseconds on
// a virtual machine, which adds up over rows of milliseconds. The nap is half the time a worker's
// spare rows keep it busy if they are as quick as the quickest quarter of the last 32 rows (as each
// worker timed them): among rows of 1 ms and 100 ms it follows the quick ones, and one row far
// quicker than the rest does not end the naps. Rows that turn quicker than most recent ones may
// leave a worker idle for part of a nap. At most 20 ms; zero without spare rows or before a row is
// done.
class CoordinatorNap {
 public:
  explicit CoordinatorNap(RowCost cost);
  void row_done(std::chrono::nanoseconds solve_time);
  std::chrono::steady_clock::duration length() const;

 private:
  std::size_t spare_rows_;
  std::array<std::chrono::nanoseconds, 32> recent_{};  // the last rows' times, oldest overwritten
  std::size_t done_ = 0;  // rows done; recent_ holds the last min(done_, 32)
};

class WorkerPool {
 public:
  // Forks `workers` processes; call it while this process runs a single thread.
  WorkerPool(unsigned workers, SolveRow solve, DescribeRow describe);
  // Ends the workers: idle ones leave on their own, those still solving (after a failure) are killed.
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Solves rows [first, first + count); `deliver` runs in this process, in the order rows finish.
  // Each worker holds up to rows_in_flight(cost) rows. A worker that dies or fails ends the run
  // with std::runtime_error naming the worker, its pid, the cause and the row it was solving.
  void run(std::size_t first, std::size_t count, const DeliverRow& deliver, RowCost cost);

 private:
  struct Worker {
    pid_t pid = -1;   // -1 once reaped
    int socket = -1;  // this process's end of the worker's socket pair
    std::deque<std::size_t> queued;  // handed out and not yet answered; the front is being solved
  };
  void hand_out(std::size_t number, std::size_t index);
  [[noreturn]] void died(std::size_t number);

  std::vector<Worker> workers_;
  DescribeRow describe_;
};

}  // namespace qbal::cli

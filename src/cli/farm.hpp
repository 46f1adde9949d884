#pragma once
// Where the rows of a job are solved: on the other ranks of an MPI job (mpi_world.hpp), on worker
// processes of this machine (workers.hpp), or, with one worker or one row, by the caller in this
// process. A row's bytes are the same wherever it is solved, so the outputs are too. batch
// --optimize hands out its rows, limits --sweep its values.
#include <cstddef>
#include <optional>

#include "mpi_world.hpp"
#include "workers.hpp"

namespace qbal::cli {

// The worker processes `--workers` asks for (`flag` names it): 0 means one per usable core (cores.hpp).
// Throws InputError for a nonzero count under mpirun, where every rank is one worker.
unsigned worker_count(unsigned requested, const char* flag);

class Farm {
 public:
  // Forks min(workers, rows) worker processes unless `world` is active or that is 1; call it
  // while this process runs a single thread. `world` must outlive the farm. `cost` decides how
  // many rows a worker or rank holds at once (rows_in_flight in workers.hpp).
  Farm(SolveRow solve, DescribeRow describe, std::size_t rows, unsigned workers, MpiWorld& world, RowCost cost);

  // Whether rows go to other processes; when not, the caller solves them itself.
  bool elsewhere() const { return world_.active() || pool_.has_value(); }
  // Rows [first, first + count) on the ranks or the workers; `deliver` runs in this process as
  // each arrives. A rank or worker that dies or fails ends the run with std::runtime_error.
  void run(std::size_t first, std::size_t count, const DeliverRow& deliver);
  // How a row is solved, on whichever rank or worker it lands (for MpiWorld::serves).
  const SolveRow& solve() const { return solve_; }

 private:
  MpiWorld& world_;
  SolveRow solve_;
  DescribeRow describe_;
  RowCost cost_;
  std::optional<WorkerPool> pool_;
};

}  // namespace qbal::cli

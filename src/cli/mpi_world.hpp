#pragma once
// The MPI job this process is one rank of, when `mpirun -np N` (N > 1) started it (docs/scale.md).
// MPI is initialized only then, as OpenMPI's OMPI_COMM_WORLD_SIZE says, so a plain `qbal` never
// touches it. Rank 0 hands out rows by index, gathers their results and alone writes and prints;
// the other ranks solve what it sends (so -np N gives N - 1 solving ranks). Every rank reads the same input itself, so only indices
// and results travel.
#include <cstddef>

#include "workers.hpp"

namespace qbal::cli {

class MpiWorld {
 public:
  // Initializes MPI when started by mpirun with more than one rank; throws InputError when qbal
  // was built without MPI (QBAL_MPI off) and started so.
  MpiWorld();
  // Rank 0 tells the other ranks to stop; then MPI_Finalize.
  ~MpiWorld();
  MpiWorld(const MpiWorld&) = delete;
  MpiWorld& operator=(const MpiWorld&) = delete;

  // Whether mpirun started this process as one of several ranks (before or without a world).
  static bool launched();
  // Its rank as mpirun gave it (before or without a world); 0 when not started by mpirun.
  static int launched_rank();
  bool active() const { return size_ > 1; }
  int rank() const { return rank_; }

  // Rank 0: rows [first, first + count) go to the other ranks as they become free, up to
  // rows_in_flight(cost) each (workers.hpp); `deliver` runs on rank 0. Rank 0 solves none itself:
  // MPI moves a large result only while both ranks are inside MPI, so a rank 0 busy solving would
  // hold up every rank that has a result to send. A rank's failure ends the run with
  // std::runtime_error naming the rank and the row.
  void run(std::size_t first, std::size_t count, const DeliverRow& deliver, const DescribeRow& describe,
           RowCost cost);
  // Ranks > 0: solves the rows rank 0 sends, until it says stop.
  void serve(const SolveRow& solve);
  // For a verb whose rank 0 alone writes and prints: on the other ranks, serve(solve) and true (the
  // verb then returns); false on rank 0 and without mpirun.
  bool serves(const SolveRow& solve);

 private:
  int rank_ = 0;
  int size_ = 1;
};

}  // namespace qbal::cli

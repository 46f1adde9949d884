#include "mpi_world.hpp"

#include "interrupt_cleanup.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <deque>
#include <exception>
#include <fmt/format.h>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "qbal/errors.hpp"

#if QBAL_MPI
// Every call below goes to OpenMPI by its profiling name PMPI_*: Debian's sequential MUMPS, which
// Ipopt links, exports stand-ins for MPI_Init, MPI_Comm_rank and MPI_Finalize that come first in
// the symbol lookup, so MPI_Init would do nothing and the next call would abort the job. MUMPS
// keeps its stand-ins, which is what a sequential solver inside each rank wants.
#include <mpi.h>
#endif

namespace qbal::cli {

namespace {

// An integer that OpenMPI's mpirun gives its ranks in `variable`; `otherwise` when it is not set.
int launch_variable(const char* variable, int otherwise) {
  const char* text = std::getenv(variable);
  if (text == nullptr) return otherwise;
  int value = otherwise;
  const std::string_view view(text);
  std::from_chars(view.data(), view.data() + view.size(), value);
  return value;
}

int launched_size() { return launch_variable("OMPI_COMM_WORLD_SIZE", 1); }

}  // namespace

bool MpiWorld::launched() { return launched_size() > 1; }

int MpiWorld::launched_rank() { return launched() ? launch_variable("OMPI_COMM_WORLD_RANK", 0) : 0; }

bool MpiWorld::serves(const SolveRow& solve) {
  if (!active() || rank_ == 0) return false;
  serve(solve);
  return true;
}

#if QBAL_MPI

namespace {

constexpr int tag_row = 1;     // rank 0 -> rank: a row index (std::uint64_t)
constexpr int tag_stop = 2;    // rank 0 -> rank: no more rows
constexpr int tag_result = 3;  // rank -> rank 0: 1 byte, solved (1) or failed (0), then the bytes

// A row's reply: the flag byte, then its bytes or the failure's message.
std::string reply(const SolveRow& solve, std::size_t index) {
  try {
    return '\1' + solve(index);
  } catch (const std::exception& e) {
    return '\0' + std::string(e.what());
  }
}

}  // namespace

MpiWorld::MpiWorld() {
  if (!launched()) return;
  {
    // Open MPI's progress threads start here and keep the mask they start with: blocked, so that
    // an interrupt never runs its handler on one of them while this thread spawns gnuplot
    // (interrupt_cleanup.hpp, InterruptsBlocked).
    const InterruptsBlocked inherited_by_mpi_threads;
    PMPI_Init(nullptr, nullptr);
  }
  PMPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  PMPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiWorld::~MpiWorld() {
  if (!launched()) return;
  if (rank_ == 0)
    for (int r = 1; r < size_; ++r) PMPI_Send(nullptr, 0, MPI_UINT64_T, r, tag_stop, MPI_COMM_WORLD);
  PMPI_Finalize();
}

void MpiWorld::run(std::size_t first, std::size_t count, const DeliverRow& deliver, const DescribeRow& describe,
                   RowCost cost) {
  const std::size_t end = first + count;
  std::size_t next = first;
  // Per rank, the rows sent and not yet answered, oldest first: MPI keeps messages from one rank
  // in order, so the next reply is for the oldest.
  std::vector<std::deque<std::size_t>> sent(static_cast<std::size_t>(size_));
  std::size_t waiting = 0;
  const auto send_next = [&](int r) {
    if (next >= end) return;
    const std::uint64_t index = next;
    PMPI_Send(&index, 1, MPI_UINT64_T, r, tag_row, MPI_COMM_WORLD);
    sent[static_cast<std::size_t>(r)].push_back(next++);
    ++waiting;
  };
  for (std::size_t k = 0; k < rows_in_flight(cost); ++k)
    for (int r = 1; r < size_; ++r) send_next(r);
  std::string bytes;
  while (waiting > 0) {
    MPI_Status status;
    int arrived = 0;
    PMPI_Iprobe(MPI_ANY_SOURCE, tag_result, MPI_COMM_WORLD, &arrived, &status);
    if (arrived == 0) {
      // A short sleep, not MPI's blocking wait, which would spin and take a core from the ranks
      // that solve. Not the workers' longer nap (CoordinatorNap): a result above MPI's eager limit
      // holds its rank in its send until this rank receives it, so each nap would stop a rank.
      std::this_thread::sleep_for(std::chrono::microseconds(100));
      continue;
    }
    int size = 0;
    PMPI_Get_count(&status, MPI_BYTE, &size);
    bytes.resize(static_cast<std::size_t>(size));
    PMPI_Recv(bytes.data(), size, MPI_BYTE, status.MPI_SOURCE, tag_result, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    auto& queue = sent[static_cast<std::size_t>(status.MPI_SOURCE)];
    const std::size_t index = queue.front();
    queue.pop_front();
    --waiting;
    if (bytes.empty() || bytes[0] == '\0')
      throw std::runtime_error(fmt::format("{} (rank {}, solving {})", bytes.empty() ? "" : bytes.substr(1),
                                           status.MPI_SOURCE, describe(index)));
    send_next(status.MPI_SOURCE);
    deliver(index, bytes.substr(1));
  }
}

void MpiWorld::serve(const SolveRow& solve) {
  // Waited for with Iprobe and a sleep that grows while nothing comes: MPI's blocking receive spins,
  // and a rank idle through a whole study (limits, or a map's own evaluation) took a core from rank 0.
  // With rows of milliseconds several are in flight, so the next one is there already and the
  // sleep costs no row.
  constexpr auto first_wait = std::chrono::microseconds(50), longest_wait = std::chrono::microseconds(5000);
  for (;;) {
    MPI_Status status;
    for (auto wait = first_wait;; wait = std::min(2 * wait, longest_wait)) {
      int arrived = 0;
      PMPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &arrived, &status);
      if (arrived != 0) break;
      std::this_thread::sleep_for(wait);
    }
    std::uint64_t index = 0;
    PMPI_Recv(&index, 1, MPI_UINT64_T, 0, status.MPI_TAG, MPI_COMM_WORLD, &status);
    if (status.MPI_TAG == tag_stop) return;
    const std::string bytes = reply(solve, static_cast<std::size_t>(index));
    PMPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, 0, tag_result, MPI_COMM_WORLD);
  }
}

#else

MpiWorld::MpiWorld() {
  if (launched())
    throw InputError("mpirun", fmt::format("-np {}", launched_size()),
                     "a qbal built with MPI (libopenmpi-dev installed, cmake -DQBAL_MPI=ON); this one was built "
                     "without it: run it without mpirun, its --workers use every core of one machine");
}

MpiWorld::~MpiWorld() = default;

// Unreachable: without MPI no world is active, and the callers ask active() first.
void MpiWorld::run(std::size_t, std::size_t, const DeliverRow&, const DescribeRow&, RowCost) {
  throw InternalError("MpiWorld::run in a build without MPI");
}
void MpiWorld::serve(const SolveRow&) { throw InternalError("MpiWorld::serve in a build without MPI"); }

#endif

}  // namespace qbal::cli

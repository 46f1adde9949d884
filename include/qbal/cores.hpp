#pragma once
// How many threads or worker processes "one per core" means: the CPUs this process may run on.
// That is fewer than the machine has when mpirun binds a rank to its cores, or when taskset, a
// Slurm allocation or a container's cpuset limits the process.

#include <cstddef>

namespace qbal {

// The CPUs in this thread's affinity mask (sched_getaffinity), at least 1; where that cannot be
// read, std::thread::hardware_concurrency(), at least 1.
unsigned usable_cores();

// The threads for a job of `pieces` independent pieces: `requested`, or one per usable core when
// it is 0; never more than there are pieces, and at least one.
std::size_t thread_count(std::size_t requested, std::size_t pieces);

}  // namespace qbal

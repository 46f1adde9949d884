#include "qbal/cores.hpp"

#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <thread>

namespace qbal {

unsigned usable_cores() {
  // A mask of cpu_set_t's fixed 1024 CPUs is refused (EINVAL) on a machine with more: grow it.
  const long configured = ::sysconf(_SC_NPROCESSORS_CONF);
  for (long cpus = std::max(configured, 1024L); cpus <= (1L << 20); cpus *= 2) {
    cpu_set_t* mask = CPU_ALLOC(static_cast<int>(cpus));
    if (mask == nullptr) break;
    const std::size_t bytes = CPU_ALLOC_SIZE(static_cast<int>(cpus));
    CPU_ZERO_S(bytes, mask);
    const bool read = ::sched_getaffinity(0, bytes, mask) == 0;
    const int error = errno;
    const int count = read ? CPU_COUNT_S(bytes, mask) : 0;
    CPU_FREE(mask);
    if (read) return static_cast<unsigned>(std::max(1, count));
    if (error != EINVAL) break;
  }
  return std::max(1u, std::thread::hardware_concurrency());
}

std::size_t thread_count(std::size_t requested, std::size_t pieces) {
  return std::max<std::size_t>(1, std::min(requested != 0 ? requested : usable_cores(), pieces));
}

}  // namespace qbal

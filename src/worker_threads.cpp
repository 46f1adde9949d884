#include "worker_threads.hpp"

#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace qbal {

void on_worker_threads(std::size_t workers, const WorkerTask& work) {
  std::exception_ptr failure;
  std::mutex failure_mutex;
  std::atomic<bool> failed{false};
  const auto run = [&](std::size_t w) {
    try {
      work(w, failed);
    } catch (...) {
      const std::lock_guard lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      failed = true;
    }
  };
  {
    std::vector<std::jthread> pool;
    bool started = true;
    try {
      if (workers > 1) pool.reserve(workers - 1);
      for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(run, w);
    } catch (...) {
      // No thread left to start (EAGAIN): those running stop early, and this is what is rethrown.
      started = false;
      const std::lock_guard lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      failed = true;
    }
    if (workers > 0 && started) run(0);
  }  // joins
  if (failure) std::rethrow_exception(failure);
}

}  // namespace qbal

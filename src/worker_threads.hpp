#pragma once
// Work split over threads by the caller's own rule (rows dealt round-robin, blocks of rows): worker
// 0 runs on the calling thread, the others on threads of their own, which inherit the caller's
// signal mask. An exception never leaves a thread (that would be std::terminate): the first is
// kept, the other workers see `failed` and may stop early, and it is rethrown once all have ended.
#include <atomic>
#include <cstddef>
#include <functional>

namespace qbal {

using WorkerTask = std::function<void(std::size_t worker, const std::atomic<bool>& failed)>;

// Runs work(w, failed) for w = 0 .. workers - 1 (none for 0 workers) and returns when all have
// ended; rethrows the first exception one of them threw, or the failure to start a thread.
void on_worker_threads(std::size_t workers, const WorkerTask& work);

}  // namespace qbal

#include "worker_threads.hpp"

#include <atomic>
#include <csignal>
#include <pthread.h>
#include <gtest/gtest.h>
#include <stdexcept>
#include <thread>
#include <vector>

namespace {

TEST(WorkerThreads, EveryWorkerRunsOnceAndTheFirstOnTheCallingThread) {
  constexpr std::size_t workers = 5;
  std::vector<std::atomic<int>> runs(workers);
  std::thread::id first_thread;
  qbal::on_worker_threads(workers, [&](std::size_t w, const std::atomic<bool>&) {
    ++runs[w];
    if (w == 0) first_thread = std::this_thread::get_id();
  });
  for (std::size_t w = 0; w < workers; ++w) EXPECT_EQ(runs[w].load(), 1) << "worker " << w;
  EXPECT_EQ(first_thread, std::this_thread::get_id());
}

// The map's CSV formatter relies on it (interrupt_cleanup.hpp): helpers keep the caller's mask.
TEST(WorkerThreads, HelpersInheritTheCallersSignalMask) {
  sigset_t interrupt, before;
  sigemptyset(&interrupt);
  sigaddset(&interrupt, SIGINT);
  ASSERT_EQ(pthread_sigmask(SIG_BLOCK, &interrupt, &before), 0);
  std::atomic<int> blocked{0};
  qbal::on_worker_threads(3, [&](std::size_t, const std::atomic<bool>&) {
    sigset_t now;
    pthread_sigmask(SIG_BLOCK, nullptr, &now);
    if (sigismember(&now, SIGINT) == 1) ++blocked;
  });
  pthread_sigmask(SIG_SETMASK, &before, nullptr);
  EXPECT_EQ(blocked.load(), 3);
}

TEST(WorkerThreads, NoWorkersRunNothing) {
  bool ran = false;
  qbal::on_worker_threads(0, [&](std::size_t, const std::atomic<bool>&) { ran = true; });
  EXPECT_FALSE(ran);
}

TEST(WorkerThreads, AnExceptionOnAHelperThreadIsRethrownAfterTheOthersEnded) {
  std::atomic<bool> others_saw_it{false};
  std::atomic<int> ended{0};
  try {
    qbal::on_worker_threads(3, [&](std::size_t w, const std::atomic<bool>& failed) {
      if (w == 2) throw std::runtime_error("worker 2 failed");
      // The others wait until told, so the rethrow can only come after them.
      while (!failed.load()) std::this_thread::yield();
      others_saw_it = true;
      ++ended;
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "worker 2 failed");
  }
  EXPECT_TRUE(others_saw_it.load());
  EXPECT_EQ(ended.load(), 2);
}

TEST(WorkerThreads, OnlyTheFirstOfSeveralExceptionsIsRethrown) {
  std::atomic<int> thrown{0};
  EXPECT_THROW(qbal::on_worker_threads(4,
                                       [&](std::size_t, const std::atomic<bool>&) {
                                         ++thrown;
                                         throw std::logic_error("each fails");
                                       }),
               std::logic_error);
  EXPECT_EQ(thrown.load(), 4);
}

}  // namespace

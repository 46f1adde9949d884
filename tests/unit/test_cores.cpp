// "One per core" (include/qbal/cores.hpp) counts the CPUs this process may run on, as mpirun's
// binding or taskset leaves them, not the machine's; a job gets no more threads than pieces.
#include "qbal/cores.hpp"

#include <gtest/gtest.h>
#include <sched.h>

#include <thread>

namespace {

TEST(UsableCores, CountsTheAffinityMaskNotTheMachine) {
  cpu_set_t all;
  CPU_ZERO(&all);
  ASSERT_EQ(::sched_getaffinity(0, sizeof all, &all), 0);
  EXPECT_EQ(qbal::usable_cores(), static_cast<unsigned>(CPU_COUNT(&all)));
  EXPECT_LE(qbal::usable_cores(), std::max(1u, std::thread::hardware_concurrency()));

  // This thread bound to its first allowed CPU, as mpirun --bind-to core binds a rank.
  int first = 0;
  while (!CPU_ISSET(first, &all)) ++first;
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(first, &one);
  ASSERT_EQ(::sched_setaffinity(0, sizeof one, &one), 0);
  const unsigned bound = qbal::usable_cores();
  ASSERT_EQ(::sched_setaffinity(0, sizeof all, &all), 0);
  EXPECT_EQ(bound, 1u);
  EXPECT_EQ(qbal::usable_cores(), static_cast<unsigned>(CPU_COUNT(&all)));
}

TEST(ThreadCount, OnePerUsableCoreForZeroAndNeverMoreThanThePieces) {
  const std::size_t cores = qbal::usable_cores();
  EXPECT_EQ(qbal::thread_count(0, 1000000), cores);
  EXPECT_EQ(qbal::thread_count(0, 1), 1u);
  EXPECT_EQ(qbal::thread_count(5, 100), 5u);  // a request above the cores is kept: the caller asked
  EXPECT_EQ(qbal::thread_count(3, 2), 2u);
  EXPECT_EQ(qbal::thread_count(3, 0), 1u);  // no work still runs on the calling thread
}

}  // namespace

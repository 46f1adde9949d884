// Where rows are solved (src/cli/farm.hpp): without mpirun, on worker processes when more than one
// is asked for and there is more than one row, else by the caller.
#include "farm.hpp"

#include <gtest/gtest.h>

#include <string>

#include "qbal/cores.hpp"
#include "qbal/errors.hpp"

namespace {

using qbal::cli::Farm;
using qbal::cli::MpiWorld;

std::string echo(std::size_t index) { return std::to_string(index); }
std::string row(std::size_t index) { return "row " + std::to_string(index); }

TEST(Farm, WorkersOnlyForMoreThanOneWorkerAndRow) {
  MpiWorld world;  // not started by mpirun: inactive
  ASSERT_FALSE(world.active());
  EXPECT_FALSE(Farm(echo, row, 10, 1, world, qbal::cli::RowCost::milliseconds).elsewhere());
  EXPECT_FALSE(Farm(echo, row, 1, 4, world, qbal::cli::RowCost::milliseconds).elsewhere());
  Farm farm(echo, row, 10, 2, world, qbal::cli::RowCost::milliseconds);
  ASSERT_TRUE(farm.elsewhere());
  std::string delivered(10, '.');
  farm.run(0, 10, [&](std::size_t index, std::string bytes) {
    EXPECT_EQ(bytes, std::to_string(index));
    delivered[index] = 'x';
  });
  EXPECT_EQ(delivered, std::string(10, 'x'));
}

TEST(Farm, RunWithoutWorkersIsAnInternalError) {
  MpiWorld world;
  Farm farm(echo, row, 10, 1, world, qbal::cli::RowCost::milliseconds);
  EXPECT_THROW(farm.run(0, 10, [](std::size_t, std::string) {}), qbal::InternalError);
}

TEST(Farm, ZeroWorkersMeansOnePerUsableCore) {
  EXPECT_EQ(qbal::cli::worker_count(0, "--workers"), qbal::usable_cores());
  EXPECT_EQ(qbal::cli::worker_count(3, "--workers"), 3u);
}

}  // namespace

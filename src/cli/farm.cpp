#include "farm.hpp"

#include <algorithm>
#include <string>
#include <utility>

#include "qbal/cores.hpp"
#include "qbal/errors.hpp"

namespace qbal::cli {

unsigned worker_count(unsigned requested, const char* flag) {
  if (MpiWorld::launched() && requested != 0)
    throw InputError(flag, std::to_string(requested),
                     "only without mpirun (under mpirun every rank is one worker: choose their number with -np)");
  return requested != 0 ? requested : usable_cores();
}

Farm::Farm(SolveRow solve, DescribeRow describe, std::size_t rows, unsigned workers, MpiWorld& world, RowCost cost)
    : world_(world), solve_(std::move(solve)), describe_(std::move(describe)), cost_(cost) {
  if (!world.active() && workers > 1 && rows > 1)
    pool_.emplace(static_cast<unsigned>(std::min<std::size_t>(workers, rows)), solve_, describe_);
}

void Farm::run(std::size_t first, std::size_t count, const DeliverRow& deliver) {
  if (!elsewhere()) throw InternalError("Farm::run without ranks or workers: the caller solves the rows");
  if (pool_) pool_->run(first, count, deliver, cost_);
  else world_.run(first, count, deliver, describe_, cost_);
}

}  // namespace qbal::cli

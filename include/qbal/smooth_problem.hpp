#pragma once
// What a solver driver sees (in the spirit of pagmo2's problem): a box, a smooth objective and
// smooth inequality constraints c_j(x) <= 0, each with its gradient. The drivers
// (nlopt_driver.hpp, ipopt_driver.hpp) know nothing of orbits; formulation.hpp builds a
// SmoothProblem from a Problem.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace qbal {

class SmoothProblem {
 public:
  virtual ~SmoothProblem() = default;

  virtual std::size_t dimension() const = 0;
  virtual std::vector<double> lower_bounds() const = 0;
  virtual std::vector<double> upper_bounds() const = 0;
  virtual std::size_t inequality_count() const = 0;
  virtual std::string inequality_name(std::size_t j) const = 0;

  // f(x); when grad is not empty, also df/dx into grad (size dimension()).
  virtual double objective(std::span<const double> x, std::span<double> grad) const = 0;
  // c_j(x), feasible when <= 0; when grad is not empty, also dc_j/dx.
  virtual double inequality(std::size_t j, std::span<const double> x, std::span<double> grad) const = 0;
};

}  // namespace qbal

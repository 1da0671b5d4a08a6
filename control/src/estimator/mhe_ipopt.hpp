#pragma once
// Private to hitch_control: Ipopt on the MHE window NLP (the reference solver of the
// estimator). Ipopt types stay in mhe_ipopt.cpp.

#include <memory>

#include "estimator/mhe_problem.hpp"
#include "hitch/control/solvers/solve_status.hpp"

namespace hitch::control::detail {

class MheIpopt {
 public:
  /// Creates and initialises the Ipopt application (under the process-wide Ipopt mutex).
  /// Throws std::invalid_argument when Ipopt cannot be initialised.
  explicit MheIpopt(const MheOptions& options);
  ~MheIpopt();
  MheIpopt(const MheIpopt&) = delete;
  MheIpopt& operator=(const MheIpopt&) = delete;

  /// Minimises problem's window cost from problem.iterate() (variables, bounds and
  /// Gauss-Newton Hessian of MheProblem). Writes the minimiser to problem.iterate() only when
  /// Ipopt succeeded (kConverged/kAcceptable) with finite values. Takes the Ipopt mutex.
  /// Allocates. Never throws.
  SolveStatus solve(MheProblem& problem, int& iterations) noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hitch::control::detail

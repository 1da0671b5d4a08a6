#pragma once
/// \file
/// The interface every OCP backend implements (Ipopt now, real-time iterations later).

#include <string_view>

#include "hitch/control/ocp/ocp_problem.hpp"
#include "hitch/control/solvers/solve_status.hpp"

namespace hitch::control {

/// Outcome of one solve. `detail` points to static text only.
struct SolveResult {
  SolveStatus status = SolveStatus::kNotRun;
  int iterations = 0;
  double cost = 0.0;
  std::string_view detail;
};

/// Solves the OCP it was built for. One instance per agent; not shared between threads.
class OcpSolver {
 public:
  virtual ~OcpSolver() = default;
  /// Solves with `solution` as the warm start when solution.valid (else the backend cold-starts
  /// from a rollout). On success (solve_succeeded(status)) `solution` holds the new primal-dual
  /// trajectory; otherwise it is left as it was, so that the caller can fall back to it.
  /// Never throws; non-finite data gives SolveStatus::kInvalidInput without solving.
  virtual SolveResult solve(const OcpData& data, OcpSolution& solution) noexcept = 0;
  /// Short backend name for reports ("ipopt", "rti").
  virtual std::string_view name() const noexcept = 0;
};

}  // namespace hitch::control

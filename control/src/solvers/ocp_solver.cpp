#include "hitch/control/solvers/ocp_solver.hpp"

namespace hitch::control {

SolveResult OcpSolver::prepare(const OcpData& /*data*/, const OcpSolution& /*plan*/) noexcept {
  SolveResult r;
  r.status = SolveStatus::kConverged;
  r.detail = "nothing to prepare";
  return r;
}

SolveResult OcpSolver::feedback(const OcpData& data, OcpSolution& solution) noexcept {
  return solve(data, solution);
}

}  // namespace hitch::control

#pragma once
/// \file
/// The interface every OCP backend implements: the converged Ipopt reference and the real-time
/// iteration (RTI). The real-time iteration is split as in acados: prepare() does everything
/// that does not need the new state estimate (linearise around the shifted plan, factorise),
/// feedback() does the rest once the estimate is in data.x0. A one-shot backend does nothing in
/// prepare() and solves in feedback().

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

  /// Preparation phase from `data` (everything but x0 is final; x0 is only a guess, used for a
  /// cold start) and the warm start `plan`. Default: nothing to prepare (kConverged).
  virtual SolveResult prepare(const OcpData& data, const OcpSolution& plan) noexcept;
  /// Feedback phase with the estimate in data.x0 (references may have been refreshed since
  /// prepare()); same contract for `solution` as solve(). Default: solve().
  virtual SolveResult feedback(const OcpData& data, OcpSolution& solution) noexcept;
  /// Short backend name for reports ("ipopt", "rti").
  virtual std::string_view name() const noexcept = 0;
  /// True when prepare() does real work (RTI); false for one-shot backends (Ipopt), whose
  /// preparation time is then reported as 0.
  virtual bool splits_phases() const noexcept { return false; }
  /// True when instances may run on different threads at the same time (each on its own
  /// instance). Ipopt 3.11 here is not: its calls are serialised.
  virtual bool concurrent() const noexcept { return false; }
};

}  // namespace hitch::control

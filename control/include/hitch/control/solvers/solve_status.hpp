#pragma once
/// \file
/// Outcome of one optimal-control solve, shared by every backend.

#include <cstdint>
#include <string_view>

namespace hitch::control {

/// Why a solve ended. Anything but kConverged/kAcceptable means the returned plan must not be
/// trusted; controllers then fall back to the shifted previous plan.
enum class SolveStatus : std::uint8_t {
  kConverged,         ///< Met the optimality tolerance.
  kAcceptable,        ///< Met the (looser) acceptable tolerance.
  kMaxIterations,     ///< Stopped at the iteration limit.
  kInfeasible,        ///< Backend reported (local) infeasibility.
  kNumericalFailure,  ///< Non-finite values, restoration failure, linear solver errors.
  kInvalidInput,      ///< Non-finite estimate or reference handed to the solver.
  kNotRun,            ///< No solve happened (e.g. controller off).
};

/// True where the returned plan may be applied.
constexpr bool solve_succeeded(SolveStatus s) noexcept {
  return s == SolveStatus::kConverged || s == SolveStatus::kAcceptable;
}

/// Stable lower-case name, used in CSV/JSON output.
constexpr std::string_view to_string(SolveStatus s) noexcept {
  switch (s) {
    case SolveStatus::kConverged: return "converged";
    case SolveStatus::kAcceptable: return "acceptable";
    case SolveStatus::kMaxIterations: return "max_iterations";
    case SolveStatus::kInfeasible: return "infeasible";
    case SolveStatus::kNumericalFailure: return "numerical_failure";
    case SolveStatus::kInvalidInput: return "invalid_input";
    case SolveStatus::kNotRun: return "not_run";
  }
  return "unknown";
}

}  // namespace hitch::control

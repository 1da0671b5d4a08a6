#pragma once
/// \file
/// Real-time iteration (Diehl, Bock & Schloeder, "A real-time iteration scheme for nonlinear
/// optimization in optimal feedback control", SIAM J. Control Optim. 43(5), 2005), the scheme
/// the paper ran with ACADO: one Gauss-Newton SQP iteration per sample on the multiple-shooting
/// OCP of ocp_problem.hpp, linearised around the shifted previous plan.
///
///   prepare():  RK4 Jacobians A_k, B_k and gaps c_k at (xbar, ubar), cost gradients, input
///               bounds in deviations, factorisation of the QP for the working-set guess.
///   feedback(): dx_0 = x0_hat - xbar_0, the QP's gradients for the current references, the
///               active-set solve, and the full step x = xbar + dx, u = ubar + du.
///
/// The Gauss-Newton Hessian is exact for the least-squares cost, so no multipliers of the
/// dynamics are needed (OcpSolution::lambda is set to zero); the bound multipliers come from
/// the QP. A status other than kConverged (QP iteration limit, non-finite values, invalid data)
/// leaves the caller's plan untouched. Sizes are fixed at compile time for the five agents;
/// prepare(), feedback() and solve() do not allocate, and separate instances may run on
/// separate threads.

#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>

#include "hitch/control/solvers/ocp_solver.hpp"

namespace hitch::control {

/// How the QP of one iteration is solved (measured against each other in docs/benchmarks.md).
enum class RtiQpMethod : std::uint8_t {
  /// Primal active set on the sparse QP, each subproblem by a Riccati recursion: O(N) per
  /// factorisation. The default.
  kRiccati,
  /// Full condensing onto the inputs, then the dense active-set BoxQp: O(N^2) to condense,
  /// O(N^3) to factorise.
  kCondensed,
};
std::string_view to_string(RtiQpMethod m) noexcept;
std::optional<RtiQpMethod> parse_rti_qp_method(std::string_view name) noexcept;

struct RtiOptions {
  RtiQpMethod qp = RtiQpMethod::kRiccati;
  /// Most working-set changes per QP solve; then SolveStatus::kMaxIterations. > 0.
  int max_qp_iterations = 100;
  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// The RTI backend for `definition` (validated first). Throws std::invalid_argument for state
/// and input sizes other than those of the five agents: (6, 2), (3, 1), (6, 1), (4, 1).
std::unique_ptr<OcpSolver> make_rti_solver(OcpDefinition definition, const RtiOptions& options);

}  // namespace hitch::control

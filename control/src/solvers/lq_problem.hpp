#pragma once
// Private to hitch_control: the linear-quadratic subproblem of one real-time iteration, in
// deviations (dx_k, du_k) from the linearisation point (xbar_k, ubar_k):
//
//   min  sum_{k<N} 1/2 dx_k' Q dx_k + q_k' dx_k + 1/2 du_k' R du_k + r_k' du_k
//        + 1/2 dx_N' S dx_N + q_N' dx_N
//   s.t. dx_0 = x0_hat - xbar_0,  dx_{k+1} = A_k dx_k + B_k du_k + c_k,  lower_k <= du_k <= upper_k
//
// with A_k, B_k the RK4 Jacobians at (xbar_k, ubar_k), c_k = F(xbar_k, ubar_k) - xbar_{k+1}
// the shooting gaps, and Q = 2 diag(Q_ocp), q_k = Q (xbar_k - xr_k), etc. (the OCP's cost is a
// plain sum of squares, so its Hessian is twice the weight; Gauss-Newton is exact for it).

#include <Eigen/Core>
#include <vector>

namespace hitch::control::detail {

template <int NX, int NU>
struct LqProblem {
  using VecX = Eigen::Matrix<double, NX, 1>;
  using VecU = Eigen::Matrix<double, NU, 1>;
  using MatXX = Eigen::Matrix<double, NX, NX>;
  using MatXU = Eigen::Matrix<double, NX, NU>;

  explicit LqProblem(int horizon_steps)
      : horizon(horizon_steps),
        a(horizon_steps, MatXX::Zero()),
        b(horizon_steps, MatXU::Zero()),
        c(horizon_steps, VecX::Zero()),
        q(horizon_steps + 1, VecX::Zero()),
        r(horizon_steps, VecU::Zero()),
        lower(horizon_steps, VecU::Zero()),
        upper(horizon_steps, VecU::Zero()) {}

  int horizon;
  VecX state_hessian = VecX::Zero();     ///< diag(Q)
  VecX terminal_hessian = VecX::Zero();  ///< diag(S)
  VecU input_hessian = VecU::Zero();     ///< diag(R), > 0
  std::vector<MatXX> a;
  std::vector<MatXU> b;
  std::vector<VecX> c;
  std::vector<VecX> q;  ///< N + 1 entries; q[N] is the terminal gradient.
  std::vector<VecU> r;
  std::vector<VecU> lower;
  std::vector<VecU> upper;
  VecX dx0 = VecX::Zero();  ///< Initial-state deviation x0_hat - xbar_0 (set at feedback).
};

/// The solution of an LqProblem, the same for every QP method: input and state deviations and
/// the bound multipliers (>= 0, nonzero only at active bounds).
template <int NX, int NU>
struct LqSolution {
  using VecX = Eigen::Matrix<double, NX, 1>;
  using VecU = Eigen::Matrix<double, NU, 1>;
  explicit LqSolution(int horizon_steps)
      : du(horizon_steps, VecU::Zero()),
        dx(horizon_steps + 1, VecX::Zero()),
        lower_multiplier(horizon_steps, VecU::Zero()),
        upper_multiplier(horizon_steps, VecU::Zero()) {}
  std::vector<VecU> du;
  std::vector<VecX> dx;
  std::vector<VecU> lower_multiplier;
  std::vector<VecU> upper_multiplier;

  /// dx from dx0 and du through the linearised dynamics.
  void roll_out(const LqProblem<NX, NU>& lq) noexcept {
    dx[0] = lq.dx0;
    for (int k = 0; k < lq.horizon; ++k) {
      dx[k + 1] = lq.c[k];
      dx[k + 1].noalias() += lq.a[k] * dx[k];
      dx[k + 1].noalias() += lq.b[k] * du[k];
    }
  }
};

/// Where one input component sits in a QP's working set.
enum class Bound : signed char { kLower = -1, kFree = 0, kUpper = 1 };

/// Outcome of one QP solve, shared by the two QP methods.
struct LqSummary {
  int iterations = 0;    ///< Working-set changes.
  int active_count = 0;  ///< Input components at a bound at the solution.
};

}  // namespace hitch::control::detail

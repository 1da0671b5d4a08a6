#pragma once
// Private to hitch_control: the QP of lq_problem.hpp fully condensed onto the inputs
// dU = (du_0, ..., du_{N-1}) and solved by the dense active-set BoxQp (solvers/box_qp.hpp).
// The alternative to riccati_qp.hpp, kept for the measured comparison in docs/benchmarks.md.
//
// With the states eliminated, dx_k = sum_{j<k} G_{k,j} du_j + d_k where G_{k,j} =
// A_{k-1} ... A_{j+1} B_j and d_k is the free response (d_0 = dx0, d_{k+1} = A_k d_k + c_k).
// The Hessian blocks (i >= j) are
//
//   H_ii = R + B_i' P_{i+1} B_i,   H_ij = B_i' P_{i+1} A_i A_{i-1} ... A_{j+1} B_j,
//   P_N = S,  P_k = Q + A_k' P_{k+1} A_k,
//
// (P_m = sum_{k>=m} Phi(k,m)' Q_k Phi(k,m), so the inner sum over k collapses), built row by
// row with T <- T A_{j+1}: O(N^2 nu nx^2). The gradient is g_k = r_k + B_k' lambda_{k+1} with the
// adjoint of the free response, lambda_N = S d_N + q_N, lambda_k = Q d_k + q_k + A_k' lambda_{k+1}.
// prepare() builds and factorises H (O(N^3 nu^3 / 3)); solve() computes g and runs BoxQp.

#include <Eigen/Core>
#include <vector>

#include "hitch/control/solvers/box_qp.hpp"
#include "solvers/lq_problem.hpp"

namespace hitch::control::detail {

template <int NX, int NU>
class CondensedQp {
 public:
  using Lq = LqProblem<NX, NU>;
  using VecX = typename Lq::VecX;
  using VecU = typename Lq::VecU;
  using MatXX = typename Lq::MatXX;
  using MatUX = Eigen::Matrix<double, NU, NX>;

  CondensedQp(int horizon_steps, int max_iterations)
      : n_(horizon_steps),
        qp_(horizon_steps * NU, make_options(max_iterations)),
        p_mat_(n_ + 1, MatXX::Zero()),
        lambda_(n_ + 1, VecX::Zero()),
        free_response_(n_ + 1, VecX::Zero()),
        solution_lq_(n_),
        gradient_(Eigen::VectorXd::Zero(horizon_steps * NU)),
        solution_(Eigen::VectorXd::Zero(horizon_steps * NU)) {}

  void shift_working_set() noexcept { qp_.shift_working_set(NU); }
  void reset_working_set() noexcept {
    for (BoundState& s : qp_.working_set()) s = BoundState::kFree;
  }

  SolveStatus prepare(const Lq& lq) noexcept {
    p_mat_[n_] = lq.terminal_hessian.asDiagonal();
    for (int k = n_ - 1; k >= 0; --k) {
      pa_.noalias() = p_mat_[k + 1] * lq.a[k];
      p_mat_[k].noalias() = lq.a[k].transpose() * pa_;
      p_mat_[k].diagonal() += lq.state_hessian;
    }
    auto h = qp_.hessian();
    for (int i = 0; i < n_; ++i) {
      t_.noalias() = lq.b[i].transpose() * p_mat_[i + 1];
      auto diag = h.template block<NU, NU>(i * NU, i * NU);
      diag.noalias() = t_ * lq.b[i];
      diag.diagonal() += lq.input_hessian;
      for (int j = i - 1; j >= 0; --j) {
        t_next_.noalias() = t_ * lq.a[j + 1];
        t_ = t_next_;
        h.template block<NU, NU>(i * NU, j * NU).noalias() = t_ * lq.b[j];
      }
    }
    auto lower = qp_.lower();
    auto upper = qp_.upper();
    for (int k = 0; k < n_; ++k) {
      lower.template segment<NU>(k * NU) = lq.lower[k];
      upper.template segment<NU>(k * NU) = lq.upper[k];
    }
    return qp_.prepare();
  }

  SolveStatus solve(const Lq& lq, LqSummary& summary) noexcept {
    free_response_[0] = lq.dx0;
    for (int k = 0; k < n_; ++k) {
      free_response_[k + 1] = lq.c[k];
      free_response_[k + 1].noalias() += lq.a[k] * free_response_[k];
    }
    lambda_[n_] = lq.terminal_hessian.cwiseProduct(free_response_[n_]) + lq.q[n_];
    for (int k = n_ - 1; k >= 0; --k) {
      gradient_.template segment<NU>(k * NU) = lq.r[k];
      gradient_.template segment<NU>(k * NU).noalias() += lq.b[k].transpose() * lambda_[k + 1];
      lambda_[k] = lq.state_hessian.cwiseProduct(free_response_[k]) + lq.q[k];
      lambda_[k].noalias() += lq.a[k].transpose() * lambda_[k + 1];
    }
    const BoxQpSummary s = qp_.solve(gradient_, solution_);
    summary.iterations = s.iterations;
    summary.active_count = s.active_count;
    if (s.status != SolveStatus::kConverged) return s.status;
    const auto nl = qp_.lower_multipliers();
    const auto nu = qp_.upper_multipliers();
    for (int k = 0; k < n_; ++k) {
      solution_lq_.du[k] = solution_.template segment<NU>(k * NU);
      solution_lq_.lower_multiplier[k] = nl.template segment<NU>(k * NU);
      solution_lq_.upper_multiplier[k] = nu.template segment<NU>(k * NU);
    }
    solution_lq_.roll_out(lq);
    return SolveStatus::kConverged;
  }

  const LqSolution<NX, NU>& solution() const noexcept { return solution_lq_; }

 private:
  static BoxQpOptions make_options(int max_iterations) {
    BoxQpOptions o;
    o.max_iterations = max_iterations;
    return o;
  }

  int n_;
  BoxQp qp_;
  std::vector<MatXX> p_mat_;
  std::vector<VecX> lambda_;
  std::vector<VecX> free_response_;
  LqSolution<NX, NU> solution_lq_;
  Eigen::VectorXd gradient_;
  Eigen::VectorXd solution_;
  MatXX pa_;
  MatUX t_, t_next_;
};

}  // namespace hitch::control::detail

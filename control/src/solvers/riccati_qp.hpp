#pragma once
// Private to hitch_control: primal active-set method on the sparse multiple-shooting QP of
// lq_problem.hpp, with every equality-constrained subproblem solved by a Riccati recursion.
//
// The working set W fixes input components at a bound. For a given W the subproblem is an LQ
// problem whose fixed inputs are constants; it is solved in O(N (nx + nu)^3) by the backward
// Riccati recursion (Rawlings, Mayne & Diehl, "Model Predictive Control", 2nd ed., sec. 1.3;
// with fixed inputs as in Frison's HPMPC/HPIPM "box constraints by elimination"). Stage k's
// Q-function, with V_{k+1}(x) = 1/2 x'P x + p'x:
//
//   Hxx = Q + A'PA,  Hux = B'PA,  Huu = R + B'PB,  hx = q + A'(Pc + p),  hu = r + B'(Pc + p)
//
// With S the diagonal 0/1 mask of free components and w the values of the fixed ones,
// M = S Huu S + (I - S) is positive definite, and the minimiser over the free components is
//
//   du = K dx + k,   K = -M^{-1} S Hux,   k = -M^{-1} S (hu + Huu w) + w
//   P_k = Hxx + Hux'K + K'Hux + K'Huu K,  p_k = hx + Hux'k + K'(hu + Huu k).
//
// The outer loop is the primal active-set method (Nocedal & Wright, Alg. 16.3) in the input
// space (states follow from the dynamics, so only the input bounds matter for feasibility):
// step from the current feasible inputs towards the subproblem's minimiser, fix the first
// blocking component, or, at the minimiser, release the fixed component with the most negative
// multiplier (the input gradient r + R du + B' lambda_{k+1} from the adjoint recursion). A change
// at stage k only invalidates the factorisation of stages k..0.
//
// The split of the real-time iteration: prepare() factorises for the working-set guess (the
// shifted active set of the last sample); solve() needs dx0 and the gradients and, when the
// guess was right, costs only the O(N nx^2) vector passes. Storage is allocated once.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <vector>

#include "hitch/control/solvers/solve_status.hpp"
#include "solvers/lq_problem.hpp"

namespace hitch::control::detail {

template <int NX, int NU>
class RiccatiQp {
 public:
  using Lq = LqProblem<NX, NU>;
  using VecX = typename Lq::VecX;
  using VecU = typename Lq::VecU;
  using MatXX = typename Lq::MatXX;
  using MatXU = typename Lq::MatXU;
  using MatUX = Eigen::Matrix<double, NU, NX>;
  using MatUU = Eigen::Matrix<double, NU, NU>;
  using State = Eigen::Matrix<signed char, NU, 1>;

  RiccatiQp(int horizon_steps, int max_iterations)
      : n_(horizon_steps),
        max_iterations_(max_iterations),
        p_mat_(n_ + 1, MatXX::Zero()),
        p_vec_(n_ + 1, VecX::Zero()),
        k_mat_(n_, MatUX::Zero()),
        k_vec_(n_, VecU::Zero()),
        hux_(n_, MatUX::Zero()),
        huu_(n_, MatUU::Zero()),
        llt_(n_),
        state_(n_, State::Zero()),
        u_cur_(n_, VecU::Zero()),
        lambda_(n_ + 1, VecX::Zero()),
        solution_(n_),
        du_(solution_.du),
        dx_(solution_.dx),
        nu_lower_(solution_.lower_multiplier),
        nu_upper_(solution_.upper_multiplier) {}

  /// Receding-horizon shift of the working set (last stage repeated).
  void shift_working_set() noexcept {
    for (int k = 0; k + 1 < n_; ++k) state_[k] = state_[k + 1];
  }
  void reset_working_set() noexcept {
    for (State& s : state_) s.setZero();
  }

  /// Factorises every stage for the current working set; guesses at infinite bounds are freed.
  SolveStatus prepare(const Lq& lq) noexcept {
    prepared_ = false;
    for (int k = 0; k < n_; ++k) {
      for (int j = 0; j < NU; ++j) {
        if (!(lq.lower[k](j) <= lq.upper[k](j))) return SolveStatus::kInvalidInput;
        if (state_[k](j) < 0 && !std::isfinite(lq.lower[k](j))) state_[k](j) = 0;
        if (state_[k](j) > 0 && !std::isfinite(lq.upper[k](j))) state_[k](j) = 0;
      }
    }
    p_mat_[n_] = lq.terminal_hessian.asDiagonal();
    if (!factor_down_from(lq, n_ - 1)) return SolveStatus::kNumericalFailure;
    prepared_ = true;
    return SolveStatus::kConverged;
  }

  /// Solves for lq.dx0 and the current gradients. On kConverged du()/dx() hold the solution.
  SolveStatus solve(const Lq& lq, LqSummary& summary) noexcept {
    summary = {};
    if (!prepared_) return SolveStatus::kNumericalFailure;
    for (int k = 0; k < n_; ++k) {  // a feasible start that respects the working set
      for (int j = 0; j < NU; ++j) u_cur_[k](j) = fixed_or(lq, k, j, clamp(0.0, lq, k, j));
    }
    while (true) {
      vector_pass(lq);
      forward_pass(lq);
      // Longest step along du - u_cur that keeps the free components feasible.
      double alpha = 1.0;
      int block_k = -1, block_j = -1;
      signed char block_side = 0;
      for (int k = 0; k < n_; ++k) {
        for (int j = 0; j < NU; ++j) {
          if (state_[k](j) != 0) continue;
          const double d = du_[k](j) - u_cur_[k](j);
          if (du_[k](j) < lq.lower[k](j) - kFeasibilityTolerance && d < 0.0) {
            const double a = (lq.lower[k](j) - u_cur_[k](j)) / d;
            if (a < alpha) alpha = a, block_k = k, block_j = j, block_side = -1;
          } else if (du_[k](j) > lq.upper[k](j) + kFeasibilityTolerance && d > 0.0) {
            const double a = (lq.upper[k](j) - u_cur_[k](j)) / d;
            if (a < alpha) alpha = a, block_k = k, block_j = j, block_side = 1;
          }
        }
      }
      if (block_k >= 0) {
        alpha = alpha < 0.0 ? 0.0 : alpha;
        for (int k = 0; k < n_; ++k) u_cur_[k] += alpha * (du_[k] - u_cur_[k]);
        state_[block_k](block_j) = block_side;
        u_cur_[block_k](block_j) =
            block_side < 0 ? lq.lower[block_k](block_j) : lq.upper[block_k](block_j);
        if (!change(lq, block_k, summary)) return status_;
        continue;
      }
      // At the subproblem's minimiser: check the multipliers of the fixed components.
      adjoint_pass(lq);
      double most_negative = -kOptimalityTolerance;
      int release_k = -1, release_j = -1;
      summary.active_count = 0;
      for (int k = 0; k < n_; ++k) {
        const VecU grad =
            lq.input_hessian.cwiseProduct(du_[k]) + lq.r[k] + lq.b[k].transpose() * lambda_[k + 1];
        for (int j = 0; j < NU; ++j) {
          nu_lower_[k](j) = state_[k](j) < 0 ? grad(j) : 0.0;
          nu_upper_[k](j) = state_[k](j) > 0 ? -grad(j) : 0.0;
          if (state_[k](j) == 0) continue;
          ++summary.active_count;
          const double nu = state_[k](j) < 0 ? grad(j) : -grad(j);
          if (nu < most_negative) most_negative = nu, release_k = k, release_j = j;
        }
      }
      if (release_k < 0) break;
      for (int k = 0; k < n_; ++k) u_cur_[k] = du_[k];
      state_[release_k](release_j) = 0;
      if (!change(lq, release_k, summary)) return status_;
    }
    for (int k = 0; k < n_; ++k) {
      for (int j = 0; j < NU; ++j) du_[k](j) = clamp(du_[k](j), lq, k, j);
      if (!du_[k].allFinite() || !dx_[k].allFinite()) return SolveStatus::kNumericalFailure;
    }
    if (!dx_[n_].allFinite()) return SolveStatus::kNumericalFailure;
    return SolveStatus::kConverged;
  }

  const LqSolution<NX, NU>& solution() const noexcept { return solution_; }

 private:
  static constexpr double kFeasibilityTolerance = 1e-12;
  static constexpr double kOptimalityTolerance = 1e-10;

  static double clamp(double v, const Lq& lq, int k, int j) noexcept {
    const double lo = lq.lower[k](j), hi = lq.upper[k](j);
    return v < lo ? lo : (v > hi ? hi : v);
  }
  double fixed_or(const Lq& lq, int k, int j, double free_value) const noexcept {
    if (state_[k](j) < 0) return lq.lower[k](j);
    if (state_[k](j) > 0) return lq.upper[k](j);
    return free_value;
  }

  /// Counts a working-set change at stage k and refactorises stages k..0.
  bool change(const Lq& lq, int k, LqSummary& summary) noexcept {
    if (++summary.iterations > max_iterations_) {
      status_ = SolveStatus::kMaxIterations;
      return false;
    }
    if (!factor_down_from(lq, k)) {
      status_ = SolveStatus::kNumericalFailure;
      prepared_ = false;
      return false;
    }
    return true;
  }

  /// Riccati factorisation of stages k_first, k_first - 1, ..., 0 (P_{k_first+1} is current).
  bool factor_down_from(const Lq& lq, int k_first) noexcept {
    for (int k = k_first; k >= 0; --k) {
      const MatXX& p = p_mat_[k + 1];
      const MatXX& a = lq.a[k];
      const MatXU& b = lq.b[k];
      pa_.noalias() = p.lazyProduct(a);  // coefficient-based: no GEMM call for small sizes
      pb_.noalias() = p * b;
      hux_[k].noalias() = b.transpose() * pa_;
      huu_[k].noalias() = b.transpose() * pb_;
      huu_[k].diagonal() += lq.input_hessian;
      m_ = huu_[k];
      s_hux_ = hux_[k];
      for (int j = 0; j < NU; ++j) {
        if (state_[k](j) == 0) continue;
        m_.row(j).setZero();
        m_.col(j).setZero();
        m_(j, j) = 1.0;
        s_hux_.row(j).setZero();
      }
      llt_[k].compute(m_);
      if (llt_[k].info() != Eigen::Success) return false;
      k_mat_[k] = -llt_[k].solve(s_hux_);
      p_new_.noalias() = a.transpose().lazyProduct(pa_);
      p_new_.diagonal() += lq.state_hessian;
      huu_k_.noalias() = huu_[k] * k_mat_[k];
      p_new_.noalias() += hux_[k].transpose() * k_mat_[k];
      p_new_.noalias() += k_mat_[k].transpose() * hux_[k];
      p_new_.noalias() += k_mat_[k].transpose() * huu_k_;
      p_mat_[k] = 0.5 * (p_new_ + p_new_.transpose());
      if (!p_mat_[k].allFinite()) return false;
    }
    return true;
  }

  /// Backward pass of the affine terms k_k and p_k for the current gradients and fixed values.
  void vector_pass(const Lq& lq) noexcept {
    p_vec_[n_] = lq.q[n_];
    for (int k = n_ - 1; k >= 0; --k) {
      g_.noalias() = p_mat_[k + 1] * lq.c[k];
      g_ += p_vec_[k + 1];
      hx_.noalias() = lq.a[k].transpose() * g_;
      hx_ += lq.q[k];
      hu_.noalias() = lq.b[k].transpose() * g_;
      hu_ += lq.r[k];
      for (int j = 0; j < NU; ++j) w_(j) = fixed_or(lq, k, j, 0.0);
      rhs_ = hu_;
      rhs_.noalias() += huu_[k] * w_;
      for (int j = 0; j < NU; ++j) {
        if (state_[k](j) != 0) rhs_(j) = 0.0;
      }
      k_vec_[k] = w_ - llt_[k].solve(rhs_);
      hu_.noalias() += huu_[k] * k_vec_[k];
      p_vec_[k] = hx_;
      p_vec_[k].noalias() += hux_[k].transpose() * k_vec_[k];
      p_vec_[k].noalias() += k_mat_[k].transpose() * hu_;
    }
  }

  /// du_k = K_k dx_k + k_k along the linearised dynamics.
  void forward_pass(const Lq& lq) noexcept {
    dx_[0] = lq.dx0;
    for (int k = 0; k < n_; ++k) {
      du_[k] = k_vec_[k];
      du_[k].noalias() += k_mat_[k] * dx_[k];
      dx_[k + 1] = lq.c[k];
      dx_[k + 1].noalias() += lq.a[k] * dx_[k];
      dx_[k + 1].noalias() += lq.b[k] * du_[k];
    }
  }

  /// lambda_N = S dx_N + q_N, lambda_k = Q dx_k + q_k + A_k' lambda_{k+1}.
  void adjoint_pass(const Lq& lq) noexcept {
    lambda_[n_] = lq.terminal_hessian.cwiseProduct(dx_[n_]) + lq.q[n_];
    for (int k = n_ - 1; k >= 0; --k) {
      lambda_[k] = lq.state_hessian.cwiseProduct(dx_[k]) + lq.q[k];
      lambda_[k].noalias() += lq.a[k].transpose() * lambda_[k + 1];
    }
  }

  int n_;
  int max_iterations_;
  bool prepared_ = false;
  SolveStatus status_ = SolveStatus::kNotRun;
  std::vector<MatXX> p_mat_;
  std::vector<VecX> p_vec_;
  std::vector<MatUX> k_mat_;
  std::vector<VecU> k_vec_;
  std::vector<MatUX> hux_;
  std::vector<MatUU> huu_;
  std::vector<Eigen::LLT<MatUU>> llt_;
  std::vector<State> state_;
  std::vector<VecU> u_cur_;
  std::vector<VecX> lambda_;
  LqSolution<NX, NU> solution_;
  // Short names for the solution's parts (references into solution_).
  std::vector<VecU>& du_;
  std::vector<VecX>& dx_;
  std::vector<VecU>& nu_lower_;
  std::vector<VecU>& nu_upper_;
  // Scratch of one stage.
  MatXX pa_, p_new_;
  MatXU pb_;
  MatUU m_;
  MatUX s_hux_, huu_k_;
  VecX g_, hx_;
  VecU hu_, w_, rhs_;
};

}  // namespace hitch::control::detail

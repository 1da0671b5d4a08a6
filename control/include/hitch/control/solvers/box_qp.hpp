#pragma once
/// \file
/// Dense, strictly convex QP with box constraints, the QP of a fully condensed real-time
/// iteration (and of the moving horizon estimator):
///
///     min_z  1/2 z^T H z + g^T z    s.t.  lower <= z <= upper      (H symmetric positive definite)
///
/// Primal active-set method (Nocedal & Wright, Numerical Optimization, 2nd ed., Alg. 16.3)
/// specialised to bounds: the working set W fixes variables at a bound, the free variables F
/// solve H_FF z_F = -(g_F + H_FW z_W) with a Cholesky factor of H_FF that is updated, not
/// recomputed, when W changes (O(n^2) per change: append a row for a freed variable, a
/// rank-one update of the trailing block for a fixed one). This is what no packaged library
/// does for us here (qpOASES, OSQP, HPIPM are not in Debian 12).
///
/// The split follows the real-time iteration: prepare() factorises H over the free set of the
/// working-set guess (the expensive O(n^3) part, done before the new state estimate is known);
/// solve() takes the gradient, which is the only thing that depends on the estimate, and
/// iterates from that working set. Between calls the working set is kept, so the next guess is
/// the last active set (shift it with shift_working_set() in a receding horizon).
///
/// Storage is allocated once in the constructor for `capacity` variables; resize(), prepare()
/// and solve() never allocate. Not thread-safe; one instance per solver.

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "hitch/control/solvers/solve_status.hpp"

namespace hitch::control {

struct BoxQpOptions {
  /// Most working-set changes in one solve(); then SolveStatus::kMaxIterations. > 0.
  int max_iterations = 200;
  /// A free variable is feasible while within `feasibility_tolerance` of its bounds; a fixed
  /// one may leave the working set when its multiplier is below -optimality_tolerance.
  double feasibility_tolerance = 1e-12;
  double optimality_tolerance = 1e-10;
  /// Throws std::invalid_argument naming the field ("box_qp.max_iterations must be > 0").
  void validate() const;
};

/// Where a variable sits in the working set.
enum class BoundState : std::int8_t { kAtLower = -1, kFree = 0, kAtUpper = 1 };

struct BoxQpSummary {
  /// kConverged (KKT satisfied to tolerance), kMaxIterations, kInvalidInput (non-finite
  /// gradient or bounds, lower > upper), kNumericalFailure (H not positive definite over the
  /// free set, or a non-finite result). On anything but kConverged the output z is not
  /// touched.
  SolveStatus status = SolveStatus::kNotRun;
  int iterations = 0;    ///< Working-set changes in this solve.
  int active_count = 0;  ///< Variables at a bound at the solution.
};

class BoxQp {
 public:
  /// Allocates storage for up to `capacity` variables; size() is `capacity` until resize().
  /// Throws std::invalid_argument for capacity <= 0 or bad options.
  explicit BoxQp(int capacity, const BoxQpOptions& options = {});

  int capacity() const noexcept;
  int size() const noexcept;
  /// Sets the number of variables n (<= capacity, else returns false); forgets the working
  /// set. Does not allocate.
  bool resize(int n) noexcept;

  /// The n x n Hessian, filled by the caller before prepare(). Only the lower triangle is read.
  Eigen::Block<Eigen::MatrixXd> hessian() noexcept;
  /// Bounds, n entries each; -inf / +inf mean no bound. Filled by the caller before prepare().
  Eigen::VectorBlock<Eigen::VectorXd> lower() noexcept;
  Eigen::VectorBlock<Eigen::VectorXd> upper() noexcept;

  /// The working set that prepare() starts from and solve() leaves behind (n entries). A guess
  /// at an infinite bound is treated as free.
  std::span<BoundState> working_set() noexcept;
  /// Receding-horizon shift: entry i takes entry i + block, the last `block` entries keep
  /// their state (the last stage is repeated, as the primal shift does).
  void shift_working_set(int block) noexcept;

  /// Factorises H over the free set of the working set. kConverged on success; kInvalidInput
  /// for non-finite or crossed bounds; kNumericalFailure when H_FF is not positive definite.
  SolveStatus prepare() noexcept;

  /// Solves for gradient `g` (n entries) from the prepared factor and working set; writes the
  /// minimiser to `z` (n entries) only on success. Needs a successful prepare() since the last
  /// change of H or the bounds (else kNumericalFailure).
  BoxQpSummary solve(const Eigen::Ref<const Eigen::VectorXd>& g,
                     Eigen::Ref<Eigen::VectorXd> z) noexcept;

  /// Bound multipliers of the last successful solve (n entries, >= 0 at the solution):
  /// nu_lower_i = (Hz + g)_i at an active lower bound, nu_upper_i = -(Hz + g)_i at an active
  /// upper bound, 0 elsewhere.
  Eigen::VectorBlock<const Eigen::VectorXd> lower_multipliers() const noexcept;
  Eigen::VectorBlock<const Eigen::VectorXd> upper_multipliers() const noexcept;

 private:
  /// Gathers H_FF for the free set of state_ into factor_ and factorises it from scratch.
  bool factorize_free_set() noexcept;
  /// forward_ = L^{-1} b_F with b_F = -(g_F + H_FW z_W): the first half of the subproblem
  /// solve, which free_variable() and fix_variable() then keep up to date in O(m).
  void initialize_forward_solution(const Eigen::Ref<const Eigen::VectorXd>& g) noexcept;
  /// step_ = z_F = L^{-T} forward_, the solution of H_FF z_F = b_F, in the order of free_.
  void solve_free_subproblem() noexcept;
  /// Moves variable i from the working set to the free set (appends a row to the factor).
  bool free_variable(int i, const Eigen::Ref<const Eigen::VectorXd>& g) noexcept;
  /// Moves the variable at factor position `position`, already at its bound `side` in z_, to
  /// the working set (removes its row and column from the factor).
  void fix_variable(int position, BoundState side) noexcept;
  /// True when the free entries of state_ are exactly free_ (what the factor was built for).
  bool working_set_matches_factor() const noexcept;
  /// Factor position of the free variable whose bound blocks the step from z_ to step_ first
  /// (-1: none), with the step length and that bound.
  int find_blocking_bound(double& step_length, BoundState& side) const noexcept;
  /// z_F <- z_F + step_length (step_ - z_F), projected onto the box.
  void take_step(double step_length) noexcept;
  /// Fills work_ with the gradient of the fixed variables; returns the fixed variable with the
  /// most negative multiplier below -optimality_tolerance (-1: none, z_ is optimal).
  int find_variable_to_release(const Eigen::Ref<const Eigen::VectorXd>& g) noexcept;
  /// Writes z, the multipliers and the summary of a converged solve; false if non-finite.
  bool write_solution(Eigen::Ref<Eigen::VectorXd> z, BoxQpSummary& summary) noexcept;

  // Implementation state (all sized to capacity in the constructor).
  BoxQpOptions options_;
  int capacity_ = 0;
  int n_ = 0;
  bool prepared_ = false;
  Eigen::MatrixXd h_;       ///< Hessian; prepare() mirrors the lower triangle into the upper.
  Eigen::MatrixXd factor_;  ///< Cholesky factor L of H_FF in the order of free_.
  Eigen::VectorXd lower_, upper_;
  Eigen::VectorXd z_;        ///< Iterate, kept between solves as the next starting point.
  Eigen::VectorXd forward_;  ///< L^{-1} b_F, in the order of free_.
  Eigen::VectorXd step_;     ///< Subproblem solution z_F, in the order of free_.
  Eigen::VectorXd rhs_;      ///< Scratch for the factor updates.
  Eigen::VectorXd work_;     ///< Gradient (Hz + g)_i of the fixed variables.
  Eigen::VectorXd nu_lower_, nu_upper_;
  std::vector<BoundState> state_;  ///< Working set, per variable.
  Eigen::VectorXi free_;           ///< Free variables, in factor order.
  int free_count_ = 0;
};

}  // namespace hitch::control

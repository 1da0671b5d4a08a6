// Dense box-constrained QP: primal active-set method with an updated Cholesky factor.
//
//   [NW]  J. Nocedal, S. J. Wright, Numerical Optimization, 2nd ed., Springer 2006, Alg. 16.3
//         (active-set method for convex QP). With bound constraints only, a working-set
//         constraint fixes one variable, so the equality-constrained subproblem is the reduced
//         system H_FF z_F = b_F := -(g_F + H_FW z_W) and its multipliers are read off the
//         gradient.
//   [GVL] G. H. Golub, C. F. Van Loan, Matrix Computations, 4th ed., 2013: Sec. 3.1 (triangular
//         systems), Sec. 4.2 (Cholesky, gaxpy form) and Sec. 6.5.4 (rank-one modification of a
//         Cholesky factor by Givens rotations).
//
// Cost per working-set change is O(n^2): the factor L of H_FF is updated, not recomputed, and
// so is the forward half y = L^{-1} b_F of the subproblem solve, leaving one back substitution
// L^T z_F = y per iteration.
//
// Nothing here allocates after the constructor: every vector and matrix is sized to capacity
// there, and the Eigen expressions used below (matrix-vector products into a unit-stride or
// fixed-size destination, dot products, coefficient-wise updates) work in place.
#include "hitch/control/solvers/box_qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace hitch::control {
namespace {

using Eigen::Index;

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A Cholesky pivot (the Schur complement of a diagonal entry of H_FF) at or below this
/// fraction of the diagonal entry itself means H_FF is not numerically positive definite:
/// its condition number would be beyond about 1e14, where the factor has no correct digit.
constexpr double kRelativePivotTolerance = 1e-14;

bool pivot_is_positive(double pivot, double diagonal) {
  return pivot > kRelativePivotTolerance * diagonal;  // also false for NaN
}

/// In-place Cholesky factorisation of the leading m x m lower triangle of `a` ([GVL]
/// Alg. 4.2.1, gaxpy form): column j becomes A(j:m, j) - L(j:m, 0:j) L(j, 0:j)^T, scaled by the
/// square root of its first entry. One matrix-vector product per column keeps the inner loops
/// vectorised. The strict upper triangle is neither read nor written. False on a pivot that is
/// not safely positive.
bool factorize_lower(Eigen::MatrixXd& a, Index m) {
  for (Index j = 0; j < m; ++j) {
    const double diagonal = a(j, j);
    auto column = a.col(j).segment(j, m - j);
    if (j > 0) column.noalias() -= a.block(j, 0, m - j, j) * a.row(j).head(j).transpose();
    const double pivot = column(0);
    if (!pivot_is_positive(pivot, diagonal)) return false;
    const double root = std::sqrt(pivot);
    column(0) = root;
    column.tail(m - j - 1) /= root;
  }
  return true;
}

/// Forward substitution L x = b in place (x holds b on entry; L is the leading m x m lower
/// triangle of `l`). Column-oriented ([GVL] Alg. 3.1.3), four columns per pass: the rows below
/// a 4 x 4 diagonal block are updated once per block instead of once per column, and the inner
/// loop has no reduction, so the compiler vectorises it. About 1.5x faster than Eigen's
/// triangular solve at m = 55 here.
void solve_lower(const Eigen::MatrixXd& l, Index m, double* x) {
  const Index stride = l.outerStride();
  Index j = 0;
  for (; j + 4 <= m; j += 4) {
    const double* c0 = l.data() + j * stride;
    const double* c1 = c0 + stride;
    const double* c2 = c1 + stride;
    const double* c3 = c2 + stride;
    const double x0 = x[j] / c0[j];
    const double x1 = (x[j + 1] - c0[j + 1] * x0) / c1[j + 1];
    const double x2 = (x[j + 2] - c0[j + 2] * x0 - c1[j + 2] * x1) / c2[j + 2];
    const double x3 = (x[j + 3] - c0[j + 3] * x0 - c1[j + 3] * x1 - c2[j + 3] * x2) / c3[j + 3];
    x[j] = x0;
    x[j + 1] = x1;
    x[j + 2] = x2;
    x[j + 3] = x3;
    for (Index i = j + 4; i < m; ++i) x[i] -= c0[i] * x0 + c1[i] * x1 + c2[i] * x2 + c3[i] * x3;
  }
  for (; j < m; ++j) {
    const double* c = l.data() + j * stride;
    const double xj = x[j] / c[j];
    x[j] = xj;
    for (Index i = j + 1; i < m; ++i) x[i] -= c[i] * xj;
  }
}

/// Back substitution L^T x = b in place, four unknowns per pass from the bottom. A row of L^T
/// is a column of L, so the four dot products with the solved part read four columns side by
/// side, in 2-wide Eigen vectors (the compiler does not vectorise a floating-point sum by
/// itself); then the 4 x 4 diagonal block is solved by hand. About 1.6x faster than Eigen's
/// triangular solve at m = 55 here.
void solve_lower_transposed(const Eigen::MatrixXd& l, Index m, Eigen::VectorXd& x) {
  Index end = m;
  for (; end >= 4; end -= 4) {
    const Index i = end - 4;
    Eigen::Vector2d sum0 = Eigen::Vector2d::Zero();
    Eigen::Vector2d sum1 = sum0, sum2 = sum0, sum3 = sum0;
    Index k = end;
    for (; k + 2 <= m; k += 2) {
      const Eigen::Vector2d x_k = x.segment<2>(k);
      sum0 += l.col(i).segment<2>(k).cwiseProduct(x_k);
      sum1 += l.col(i + 1).segment<2>(k).cwiseProduct(x_k);
      sum2 += l.col(i + 2).segment<2>(k).cwiseProduct(x_k);
      sum3 += l.col(i + 3).segment<2>(k).cwiseProduct(x_k);
    }
    double known0 = sum0.sum(), known1 = sum1.sum(), known2 = sum2.sum(), known3 = sum3.sum();
    if (k < m) {
      known0 += l(k, i) * x(k);
      known1 += l(k, i + 1) * x(k);
      known2 += l(k, i + 2) * x(k);
      known3 += l(k, i + 3) * x(k);
    }
    const double* c0 = l.col(i).data();
    const double* c1 = l.col(i + 1).data();
    const double* c2 = l.col(i + 2).data();
    const double* c3 = l.col(i + 3).data();
    const double x3 = (x(i + 3) - known3) / c3[i + 3];
    const double x2 = (x(i + 2) - known2 - c2[i + 3] * x3) / c2[i + 2];
    const double x1 = (x(i + 1) - known1 - c1[i + 2] * x2 - c1[i + 3] * x3) / c1[i + 1];
    const double x0 = (x(i) - known0 - c0[i + 1] * x1 - c0[i + 2] * x2 - c0[i + 3] * x3) / c0[i];
    x(i) = x0;
    x(i + 1) = x1;
    x(i + 2) = x2;
    x(i + 3) = x3;
  }
  for (Index i = end - 1; i >= 0; --i) {
    const Index solved = m - 1 - i;
    x(i) = (x(i) - l.col(i).segment(i + 1, solved).dot(x.segment(i + 1, solved))) / l(i, i);
  }
}

/// Removes row and column p from the m x m lower factor L in `a` ([GVL] Sec. 6.5.4). With
///     L = [L11 0 0; l21^T l22 0; L31 l32 L33],
/// deleting the middle row and column of L L^T leaves [L11 0; L31 L33'] where
///     L33' L33'^T = L33 L33^T + l32 l32^T,
/// a rank-one update by one Givens rotation per column, O((m - p)^2): [L33 l32] G = [L33' 0].
/// The same rotations are applied to the row vector [y^T w] (y: m - 1 - p entries, already in
/// their new places), which is what the forward solution needs (see fix_variable()).
/// `x` is scratch of m entries.
void remove_from_factor(Eigen::MatrixXd& a, Index m, Index p, double* x, double* y, double w) {
  const Index trailing = m - 1 - p;
  double* column_p = a.col(p).data();
  std::copy(column_p + p + 1, column_p + m, x);  // l32
  // Rows below p move up by one in the leading columns (overlapping, so copy ascending).
  for (Index j = 0; j < p; ++j) {
    double* column = a.col(j).data();
    std::copy(column + p + 1, column + m, column + p);
  }
  // Column k of L33' is rotated from column k of L33 (old column p + 1 + k, read one row lower)
  // and x, and written one column to the left, so the shift costs no extra pass:
  //     L33'(:, k) = c L33(:, k) + s x,  x <- c x - s L33(:, k),
  // with c = L33(k, k) / r, s = x(k) / r, r = |(L33(k, k), x(k))|, which zeroes x(k).
  for (Index k = 0; k < trailing; ++k) {
    const double* source = a.col(p + 1 + k).data() + p + 1;
    double* target = a.col(p + k).data() + p;
    const double diagonal = source[k];
    const double radius = std::sqrt(diagonal * diagonal + x[k] * x[k]);
    const double c = diagonal / radius;
    const double s = x[k] / radius;
    target[k] = radius;
    for (Index i = k + 1; i < trailing; ++i) {
      const double l_ik = source[i];
      target[i] = c * l_ik + s * x[i];
      x[i] = c * x[i] - s * l_ik;
    }
    const double y_k = y[k];
    y[k] = c * y_k + s * w;
    w = c * w - s * y_k;
  }
}

}  // namespace

void BoxQpOptions::validate() const {
  if (max_iterations <= 0) throw std::invalid_argument("box_qp.max_iterations must be > 0");
  if (!(std::isfinite(feasibility_tolerance) && feasibility_tolerance > 0.0)) {
    throw std::invalid_argument("box_qp.feasibility_tolerance must be finite and > 0");
  }
  if (!(std::isfinite(optimality_tolerance) && optimality_tolerance > 0.0)) {
    throw std::invalid_argument("box_qp.optimality_tolerance must be finite and > 0");
  }
}

BoxQp::BoxQp(int capacity, const BoxQpOptions& options) : options_(options) {
  if (capacity <= 0) throw std::invalid_argument("box_qp.capacity must be > 0");
  options_.validate();
  capacity_ = capacity;
  n_ = capacity;
  h_ = Eigen::MatrixXd::Zero(capacity, capacity);
  factor_ = Eigen::MatrixXd::Zero(capacity, capacity);
  lower_ = Eigen::VectorXd::Constant(capacity, -kInf);
  upper_ = Eigen::VectorXd::Constant(capacity, kInf);
  z_ = Eigen::VectorXd::Zero(capacity);
  forward_ = Eigen::VectorXd::Zero(capacity);
  step_ = Eigen::VectorXd::Zero(capacity);
  rhs_ = Eigen::VectorXd::Zero(capacity);
  work_ = Eigen::VectorXd::Zero(capacity);
  nu_lower_ = Eigen::VectorXd::Zero(capacity);
  nu_upper_ = Eigen::VectorXd::Zero(capacity);
  state_.assign(static_cast<std::size_t>(capacity), BoundState::kFree);
  free_ = Eigen::VectorXi::Zero(capacity);
}

int BoxQp::capacity() const noexcept { return capacity_; }

int BoxQp::size() const noexcept { return n_; }

bool BoxQp::resize(int n) noexcept {
  if (n < 0 || n > capacity_) return false;
  n_ = n;
  std::fill(state_.begin(), state_.end(), BoundState::kFree);
  z_.setZero();
  nu_lower_.setZero();
  nu_upper_.setZero();
  free_count_ = 0;
  prepared_ = false;
  return true;
}

// The accessors hand out write access to the data the factor depends on, so they count as a
// change: solve() then needs a new prepare(), as the header's contract says, instead of
// silently using a factor of an old H.
Eigen::Block<Eigen::MatrixXd> BoxQp::hessian() noexcept {
  prepared_ = false;
  return h_.topLeftCorner(n_, n_);
}

Eigen::VectorBlock<Eigen::VectorXd> BoxQp::lower() noexcept {
  prepared_ = false;
  return lower_.head(n_);
}

Eigen::VectorBlock<Eigen::VectorXd> BoxQp::upper() noexcept {
  prepared_ = false;
  return upper_.head(n_);
}

std::span<BoundState> BoxQp::working_set() noexcept {
  return {state_.data(), static_cast<std::size_t>(n_)};
}

void BoxQp::shift_working_set(int block) noexcept {
  if (block <= 0 || block >= n_) return;
  std::copy(state_.begin() + block, state_.begin() + n_, state_.begin());
  prepared_ = false;  // the free set changed under the factor
}

Eigen::VectorBlock<const Eigen::VectorXd> BoxQp::lower_multipliers() const noexcept {
  return nu_lower_.head(n_);
}

Eigen::VectorBlock<const Eigen::VectorXd> BoxQp::upper_multipliers() const noexcept {
  return nu_upper_.head(n_);
}

SolveStatus BoxQp::prepare() noexcept {
  prepared_ = false;
  for (int i = 0; i < n_; ++i) {
    const double lo = lower_(i);
    const double up = upper_(i);
    if (std::isnan(lo) || std::isnan(up) || lo == kInf || up == -kInf || lo > up) {
      return SolveStatus::kInvalidInput;
    }
    BoundState& state = state_[i];
    if (lo == up) {
      // An equality: always fixed (a free one would only be fixed again by a zero step).
      if (state == BoundState::kFree) state = BoundState::kAtLower;
    } else if ((state == BoundState::kAtLower && lo == -kInf) ||
               (state == BoundState::kAtUpper && up == kInf)) {
      state = BoundState::kFree;
    }
  }
  // Full columns of H make every later access (gathers, gradients) a contiguous column read.
  for (Index j = 1; j < n_; ++j) {
    for (Index i = 0; i < j; ++i) h_(i, j) = h_(j, i);
  }
  if (!factorize_free_set()) return SolveStatus::kNumericalFailure;
  prepared_ = true;
  return SolveStatus::kConverged;
}

bool BoxQp::factorize_free_set() noexcept {
  int m = 0;
  for (int i = 0; i < n_; ++i) {
    if (state_[i] == BoundState::kFree) free_(m++) = i;
  }
  free_count_ = m;
  for (Index c = 0; c < m; ++c) {
    const double* column = h_.col(free_(c)).data();
    for (Index r = c; r < m; ++r) factor_(r, c) = column[free_(r)];
  }
  return factorize_lower(factor_, m);
}

bool BoxQp::working_set_matches_factor() const noexcept {
  int free_count = 0;
  for (int i = 0; i < n_; ++i) {
    switch (state_[i]) {
      case BoundState::kFree: ++free_count; break;
      case BoundState::kAtLower:
        if (!std::isfinite(lower_(i))) return false;
        break;
      case BoundState::kAtUpper:
        if (!std::isfinite(upper_(i))) return false;
        break;
      default: return false;  // not a BoundState value
    }
  }
  if (free_count != free_count_) return false;
  for (int r = 0; r < free_count_; ++r) {
    if (state_[free_(r)] != BoundState::kFree) return false;
  }
  return true;
}

void BoxQp::initialize_forward_solution(const Eigen::Ref<const Eigen::VectorXd>& g) noexcept {
  const Index m = free_count_;
  double* y = forward_.data();
  for (Index r = 0; r < m; ++r) y[r] = -g(free_(r));
  // -H_FW z_W, one column of H per fixed variable (there are few when the free set is large).
  for (int j = 0; j < n_; ++j) {
    if (state_[j] == BoundState::kFree || z_(j) == 0.0) continue;
    const double z_j = z_(j);
    const double* column = h_.col(j).data();
    for (Index r = 0; r < m; ++r) y[r] -= column[free_(r)] * z_j;
  }
  solve_lower(factor_, m, y);
}

void BoxQp::solve_free_subproblem() noexcept {
  const Index m = free_count_;
  step_.head(m) = forward_.head(m);
  solve_lower_transposed(factor_, m, step_);
}

bool BoxQp::free_variable(int i, const Eigen::Ref<const Eigen::VectorXd>& g) noexcept {
  // Bordering ([GVL] Sec. 4.2): the new last row (l^T, d) of the factor solves L l = H_F,i and
  // d^2 = H_ii - l^T l, O(m^2).
  const Index m = free_count_;
  auto border = rhs_.head(m);
  const double* column = h_.col(i).data();
  for (Index r = 0; r < m; ++r) border(r) = column[free_(r)];
  solve_lower(factor_, m, border.data());
  const double diagonal = column[i];
  const double pivot = diagonal - border.squaredNorm();
  if (!pivot_is_positive(pivot, diagonal)) return false;
  const double root = std::sqrt(pivot);

  // Forward solution for the new free set: b_F loses the term -H_F,i z_i, so y_F gains
  // z_i L^{-1} H_F,i = z_i l; the new last entry solves l^T y_F + d y_i = b_i.
  const double z_i = z_(i);
  auto y = forward_.head(m);
  y += z_i * border;
  double b_i = -g(i);
  for (int j = 0; j < n_; ++j) {
    if (state_[j] != BoundState::kFree && j != i) b_i -= column[j] * z_(j);
  }
  forward_(m) = (b_i - border.dot(y)) / root;

  factor_.row(m).head(m) = border.transpose();
  factor_(m, m) = root;
  free_(m) = i;
  ++free_count_;
  state_[i] = BoundState::kFree;
  return true;
}

void BoxQp::fix_variable(int position, BoundState side) noexcept {
  // Forward solution for the new free set. With L partitioned as in remove_from_factor() and
  // y = (y1, y2, y3), fixing variable p at value v removes it from the free set and adds
  // -H_F'p v to b, and H_F'p = (L11 l21, L31 l21 + l32 l22). Working this through L' gives
  //     y1' = y1 - v l21,   (y3', 0) = G^T (y3, y2 - v l22),
  // with G the rotations of the factor update: O(m) on top of it.
  const Index m = free_count_;
  const Index p = position;
  const int i = free_(position);
  const double value = z_(i);
  forward_.head(p) -= value * factor_.row(p).head(p).transpose();
  const double carried = forward_(p) - value * factor_(p, p);
  std::copy(forward_.data() + p + 1, forward_.data() + m, forward_.data() + p);
  remove_from_factor(factor_, m, p, rhs_.data(), forward_.data() + p, carried);
  // Keep free_ in factor order: the later variables move up with their rows.
  std::copy(free_.data() + position + 1, free_.data() + free_count_, free_.data() + position);
  --free_count_;
  state_[i] = side;
}

int BoxQp::find_blocking_bound(double& step_length, BoundState& side) const noexcept {
  // Ratio test [NW Sec. 16.5, step length]: the longest step along step_ - z_F that stays in the
  // box. Only subproblem values outside a bound by more than the tolerance block; their ratio is
  // then < 1.
  const double tolerance = options_.feasibility_tolerance;
  step_length = 1.0;
  side = BoundState::kFree;
  int blocking = -1;
  for (int r = 0; r < free_count_; ++r) {
    const int i = free_(r);
    const double target = step_(r);
    const double current = z_(i);
    if (target < lower_(i) - tolerance) {
      const double ratio = (current - lower_(i)) / (current - target);
      if (ratio < step_length) {
        step_length = ratio;
        blocking = r;
        side = BoundState::kAtLower;
      }
    } else if (target > upper_(i) + tolerance) {
      const double ratio = (upper_(i) - current) / (target - current);
      if (ratio < step_length) {
        step_length = ratio;
        blocking = r;
        side = BoundState::kAtUpper;
      }
    }
  }
  return blocking;
}

void BoxQp::take_step(double step_length) noexcept {
  // A full step takes the subproblem solution as computed (no z + (step - z) rounding); the
  // projection only removes rounding and the tolerated excess beyond a bound.
  for (int r = 0; r < free_count_; ++r) {
    const int i = free_(r);
    const double next = step_length == 1.0 ? step_(r) : z_(i) + step_length * (step_(r) - z_(i));
    z_(i) = std::clamp(next, lower_(i), upper_(i));
  }
}

int BoxQp::find_variable_to_release(const Eigen::Ref<const Eigen::VectorXd>& g) noexcept {
  // At a subproblem solution the multipliers of the fixed variables are their gradient
  // entries [NW Sec. 16.5], signed so that >= 0 is optimal. An equality never leaves.
  int release = -1;
  double most_negative = -options_.optimality_tolerance;
  const auto iterate = z_.head(n_);
  for (int i = 0; i < n_; ++i) {
    if (state_[i] == BoundState::kFree) continue;
    const double gradient = g(i) + h_.col(i).head(n_).dot(iterate);
    work_(i) = gradient;
    if (lower_(i) == upper_(i)) continue;
    const double multiplier = state_[i] == BoundState::kAtLower ? gradient : -gradient;
    if (multiplier < most_negative) {
      most_negative = multiplier;
      release = i;
    }
  }
  return release;
}

bool BoxQp::write_solution(Eigen::Ref<Eigen::VectorXd> z, BoxQpSummary& summary) noexcept {
  bool finite = z_.head(n_).allFinite();
  for (int i = 0; i < n_ && finite; ++i) {
    if (state_[i] != BoundState::kFree) finite = std::isfinite(work_(i));
  }
  if (!finite) return false;
  summary.active_count = 0;
  for (int i = 0; i < n_; ++i) {
    nu_lower_(i) = 0.0;
    nu_upper_(i) = 0.0;
    if (state_[i] == BoundState::kFree) continue;
    const double gradient = work_(i);
    // An equality is reported at the bound whose multiplier is >= 0.
    if (lower_(i) == upper_(i)) {
      state_[i] = gradient >= 0.0 ? BoundState::kAtLower : BoundState::kAtUpper;
    }
    if (state_[i] == BoundState::kAtLower) {
      nu_lower_(i) = gradient;
    } else {
      nu_upper_(i) = -gradient;
    }
    ++summary.active_count;
  }
  z = z_.head(n_);
  return true;
}

BoxQpSummary BoxQp::solve(const Eigen::Ref<const Eigen::VectorXd>& g,
                          Eigen::Ref<Eigen::VectorXd> z) noexcept {
  BoxQpSummary summary;
  if (g.size() != n_ || z.size() != n_ || !g.allFinite()) {
    summary.status = SolveStatus::kInvalidInput;
    return summary;
  }
  if (!prepared_ || !working_set_matches_factor()) {
    summary.status = SolveStatus::kNumericalFailure;
    return summary;
  }
  // Feasible start: fixed variables at their bound, free ones at the last iterate projected
  // onto the box (in a receding horizon the previous solution is the best guess there is).
  for (int i = 0; i < n_; ++i) {
    switch (state_[i]) {
      case BoundState::kAtLower: z_(i) = lower_(i); break;
      case BoundState::kAtUpper: z_(i) = upper_(i); break;
      default: z_(i) = std::clamp(z_(i), lower_(i), upper_(i)); break;
    }
  }
  initialize_forward_solution(g);

  // Releasing the fixed variable with the most negative multiplier moves it into the box in
  // exact arithmetic [NW Sec. 16.5]. If its own bound blocks at once (zero step), its
  // multiplier was negative by rounding only, and so were all others (it was the most
  // negative): the point before the release is optimal to rounding, and releasing again would
  // cycle.
  int last_released = -1;
  bool release_was_futile = false;
  for (;;) {
    solve_free_subproblem();
    double step_length = 1.0;
    BoundState side = BoundState::kFree;
    const int blocking = find_blocking_bound(step_length, side);
    take_step(step_length);
    if (blocking >= 0) {
      if (summary.iterations == options_.max_iterations) {
        summary.status = SolveStatus::kMaxIterations;
        return summary;
      }
      const int i = free_(blocking);
      z_(i) = side == BoundState::kAtLower ? lower_(i) : upper_(i);
      if (step_length > 0.0) release_was_futile = false;
      if (step_length == 0.0 && i == last_released) release_was_futile = true;
      fix_variable(blocking, side);
      ++summary.iterations;
      continue;
    }
    const int release = find_variable_to_release(g);
    if (release < 0 || release_was_futile) break;  // KKT point
    if (summary.iterations == options_.max_iterations) {
      summary.status = SolveStatus::kMaxIterations;
      return summary;
    }
    if (!free_variable(release, g)) {
      summary.status = SolveStatus::kNumericalFailure;  // H is not positive definite
      return summary;
    }
    last_released = release;
    ++summary.iterations;
  }
  summary.status =
      write_solution(z, summary) ? SolveStatus::kConverged : SolveStatus::kNumericalFailure;
  return summary;
}

}  // namespace hitch::control

// Dense box QP (box_qp.hpp): random problems against Ipopt and the KKT conditions, small cases
// with known solutions, warm start, the working-set shift, failure statuses, options, and no
// allocation in the hot path.
//
// Ipopt is the independent reference. Ipopt 3.11 is not thread-safe (two concurrent solves
// crash): every call below runs on the test's one thread.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>
#include <utility>
#include <vector>

#include "hitch/control/solvers/box_qp.hpp"
#include "support/invalid_argument.hpp"
#include "support/ipopt_dense_qp.hpp"

// Counts every operator new in the process, so that a test can assert that a stretch of code
// allocates nothing. Eigen allocates with malloc, which this does not see; box_qp.cpp was also
// run with EIGEN_RUNTIME_NO_MALLOC (Eigen asserts on any heap use) for n = 7, 60 and 240.
namespace {
std::atomic<long> g_new_calls{0};
}  // namespace

void* operator new(std::size_t size) {
  g_new_calls.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
// Out of line: inlined into a delete expression, free() after new trips -Wmismatched-new-delete.
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace hitch::control {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kInf = std::numeric_limits<double>::infinity();

/// min 1/2 z'Hz + g'z s.t. lower <= z <= upper, H full and symmetric.
struct QpData {
  MatrixXd h;
  VectorXd g, lower, upper;
  int size() const { return static_cast<int>(g.size()); }
};

double objective(const QpData& qp, const VectorXd& z) {
  return 0.5 * z.dot(qp.h * z) + qp.g.dot(z);
}

/// Ipopt's minimiser of `qp` (tests/support/ipopt_dense_qp.hpp); fails the test when Ipopt
/// does not converge.
VectorXd solve_with_ipopt(const QpData& qp) {
  VectorXd z;
  EXPECT_TRUE(testing::ipopt_dense_qp(qp.h, qp.g, qp.lower, qp.upper, z));
  return z;
}

/// Random strictly convex QP of size n whose Hessian has condition number `condition`
/// (eigenvalues log-spaced in [1, condition], random eigenvectors). The unconstrained minimiser
/// is a random point in [-2, 2]^n, so about half of the finite bounds are active. Bounds mix
/// boxes, one-sided and free variables, and equalities.
QpData random_qp(std::mt19937& rng, int n, double condition) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  MatrixXd gaussian(n, n);
  for (int c = 0; c < n; ++c) {
    for (int r = 0; r < n; ++r) gaussian(r, c) = normal(rng);
  }
  const MatrixXd q = Eigen::HouseholderQR<MatrixXd>(gaussian).householderQ();
  VectorXd eigenvalues(n);
  for (int i = 0; i < n; ++i) {
    const double t = n == 1 ? unit(rng) : (i == 0 ? 0.0 : i == 1 ? 1.0 : unit(rng));
    eigenvalues(i) = std::pow(condition, t);
  }
  QpData qp;
  qp.h = q * eigenvalues.asDiagonal() * q.transpose();
  qp.h = 0.5 * (qp.h + qp.h.transpose()).eval();
  VectorXd target(n);
  for (int i = 0; i < n; ++i) target(i) = 4.0 * unit(rng) - 2.0;
  qp.g = -qp.h * target;
  qp.lower.resize(n);
  qp.upper.resize(n);
  for (int i = 0; i < n; ++i) {
    const int kind = static_cast<int>(unit(rng) * 10.0);
    const double a = 2.0 * unit(rng) - 1.0;
    switch (kind) {
      case 0: qp.lower(i) = -kInf, qp.upper(i) = kInf; break;
      case 1: qp.lower(i) = -kInf, qp.upper(i) = a; break;
      case 2: qp.lower(i) = a, qp.upper(i) = kInf; break;
      case 3: qp.lower(i) = qp.upper(i) = a; break;
      default: qp.lower(i) = a - 0.5, qp.upper(i) = a - 0.4 + 2.0 * unit(rng); break;
    }
  }
  return qp;
}

/// Copies `qp` into the solver: the lower triangle of H only, NaN above it (never read).
void load(BoxQp& solver, const QpData& qp) {
  ASSERT_TRUE(solver.resize(qp.size()));
  auto h = solver.hessian();
  h.setConstant(std::numeric_limits<double>::quiet_NaN());
  h.triangularView<Eigen::Lower>() = qp.h;
  solver.lower() = qp.lower;
  solver.upper() = qp.upper;
}

/// Scale of the stationarity residual: |H|_inf |z|_inf + |g|_inf, at least 1.
double residual_scale(const QpData& qp, const VectorXd& z) {
  return std::max(1.0, qp.h.cwiseAbs().rowwise().sum().maxCoeff() * z.lpNorm<Eigen::Infinity>() +
                           qp.g.lpNorm<Eigen::Infinity>());
}

/// Worst relative violation of the KKT conditions of (z, multipliers) for `qp`: stationarity
/// Hz + g - nu_lower + nu_upper = 0, feasibility, nu >= 0, complementarity.
double kkt_violation(const QpData& qp, const VectorXd& z, const VectorXd& nu_lower,
                     const VectorXd& nu_upper) {
  const double scale = residual_scale(qp, z);
  const VectorXd stationarity = qp.h * z + qp.g - nu_lower + nu_upper;
  double worst = stationarity.lpNorm<Eigen::Infinity>() / scale;
  for (int i = 0; i < qp.size(); ++i) {
    // Feasibility is exact: the solver projects onto the box.
    if (!(z(i) >= qp.lower(i) && z(i) <= qp.upper(i))) return kInf;
    worst = std::max({worst, -nu_lower(i) / scale, -nu_upper(i) / scale});
    // A multiplier of an infinite bound must be exactly 0; of a finite one, 0 or at the bound.
    if (!std::isfinite(qp.lower(i)) && nu_lower(i) != 0.0) return kInf;
    if (!std::isfinite(qp.upper(i)) && nu_upper(i) != 0.0) return kInf;
    if (std::isfinite(qp.lower(i))) {
      worst = std::max(worst, std::abs(nu_lower(i)) * (z(i) - qp.lower(i)) / scale);
    }
    if (std::isfinite(qp.upper(i))) {
      worst = std::max(worst, std::abs(nu_upper(i)) * (qp.upper(i) - z(i)) / scale);
    }
  }
  return worst;
}

double kkt_violation(const QpData& qp, const VectorXd& z, const BoxQp& solver) {
  return kkt_violation(qp, z, solver.lower_multipliers(), solver.upper_multipliers());
}

TEST(BoxQp, RandomProblemsMatchIpoptAndSatisfyKkt) {
  std::mt19937 rng(20240611);
  const std::vector<int> sizes = {1, 1, 2, 2, 3, 4, 5, 7, 10, 13, 17, 24, 30, 41, 60, 80};
  const std::vector<double> conditions = {1.0, 1e2, 1e4, 1e6};
  BoxQp solver(80);
  double worst_kkt = 0.0;
  int active_total = 0;
  for (int size : sizes) {
    for (double condition : conditions) {
      SCOPED_TRACE(::testing::Message() << "n = " << size << ", condition = " << condition);
      const QpData qp = random_qp(rng, size, condition);
      load(solver, qp);
      ASSERT_EQ(solver.prepare(), SolveStatus::kConverged);
      VectorXd z = VectorXd::Zero(size);
      const BoxQpSummary summary = solver.solve(qp.g, z);
      ASSERT_EQ(summary.status, SolveStatus::kConverged);
      active_total += summary.active_count;
      EXPECT_LE(summary.iterations, 3 * size);

      const double kkt = kkt_violation(qp, z, solver);
      EXPECT_LE(kkt, 1e-9);
      worst_kkt = std::max(worst_kkt, kkt);

      int fixed = 0;
      for (int i = 0; i < size; ++i) fixed += qp.lower(i) == qp.upper(i) ? 1 : 0;
      if (fixed == size) {  // Ipopt has nothing to solve; the solution is the bounds
        EXPECT_EQ(z, qp.lower);
        continue;
      }
      const VectorXd reference = solve_with_ipopt(qp);
      ASSERT_EQ(reference.size(), size);
      EXPECT_LE((z - reference).lpNorm<Eigen::Infinity>(), 1e-6);
      // The exact minimiser is never worse than Ipopt's (up to rounding of the objective).
      EXPECT_LE(objective(qp, z), objective(qp, reference) + 1e-12 * residual_scale(qp, z));
    }
  }
  // The problems exercise the active set, and the residual is at rounding level throughout.
  EXPECT_GT(active_total, 200);
  EXPECT_LE(worst_kkt, 1e-12);
}

TEST(BoxQp, DegenerateBoundsDoNotCycle) {
  // Half of the unconstrained minimiser sits exactly on an upper bound, so those multipliers
  // are 0 and their computed values are +-rounding. With tolerances far below rounding, a
  // rounding-negative multiplier gets its variable released, and its own bound blocks the next
  // step at once; releasing it again would cycle until max_iterations.
  BoxQpOptions options;
  options.optimality_tolerance = 1e-300;
  options.feasibility_tolerance = 1e-300;
  const int size = 20;
  BoxQp solver(size, options);
  for (unsigned seed = 0; seed < 40; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    std::mt19937 rng(seed);
    std::normal_distribution<double> normal;
    MatrixXd a(size, size);
    for (int c = 0; c < size; ++c) {
      for (int r = 0; r < size; ++r) a(r, c) = normal(rng);
    }
    QpData qp;
    qp.h = a * a.transpose() + MatrixXd::Identity(size, size);
    VectorXd target(size);
    for (int i = 0; i < size; ++i) target(i) = i % 2 == 1 ? 1.0 : 0.3 * normal(rng);
    qp.g = -qp.h * target;
    qp.lower = VectorXd::Constant(size, -1.0);
    qp.upper = VectorXd::Constant(size, 1.0);
    load(solver, qp);
    ASSERT_EQ(solver.prepare(), SolveStatus::kConverged);
    VectorXd z(size);
    const BoxQpSummary summary = solver.solve(qp.g, z);
    ASSERT_EQ(summary.status, SolveStatus::kConverged);
    EXPECT_LE(summary.iterations, 2 * size);
    EXPECT_LE(kkt_violation(qp, z, solver), 1e-12);
    EXPECT_LE((z - target).lpNorm<Eigen::Infinity>(), 1e-9);
  }
}

TEST(BoxQp, OneVariableAtItsUpperBound) {
  BoxQp solver(1);
  solver.hessian()(0, 0) = 2.0;
  solver.lower()(0) = -1.0;
  solver.upper()(0) = 1.0;
  ASSERT_EQ(solver.prepare(), SolveStatus::kConverged);
  VectorXd z(1);
  const BoxQpSummary summary = solver.solve(VectorXd::Constant(1, -4.0), z);  // min at z = 2
  ASSERT_EQ(summary.status, SolveStatus::kConverged);
  EXPECT_EQ(z(0), 1.0);
  EXPECT_EQ(summary.iterations, 1);
  EXPECT_EQ(summary.active_count, 1);
  EXPECT_EQ(solver.working_set()[0], BoundState::kAtUpper);
  EXPECT_DOUBLE_EQ(solver.upper_multipliers()(0), 2.0);  // -(2 * 1 - 4)
  EXPECT_EQ(solver.lower_multipliers()(0), 0.0);
}

TEST(BoxQp, WithoutBoundsSolvesTheLinearSystem) {
  std::mt19937 rng(3);
  QpData qp = random_qp(rng, 12, 1e3);
  qp.lower.setConstant(-kInf);
  qp.upper.setConstant(kInf);
  BoxQp solver(12);
  load(solver, qp);
  // A guess at an infinite bound is treated as free.
  solver.working_set()[4] = BoundState::kAtLower;
  solver.working_set()[5] = BoundState::kAtUpper;
  ASSERT_EQ(solver.prepare(), SolveStatus::kConverged);
  EXPECT_EQ(solver.working_set()[4], BoundState::kFree);
  EXPECT_EQ(solver.working_set()[5], BoundState::kFree);
  VectorXd z(12);
  const BoxQpSummary summary = solver.solve(qp.g, z);
  ASSERT_EQ(summary.status, SolveStatus::kConverged);
  EXPECT_EQ(summary.iterations, 0);
  EXPECT_EQ(summary.active_count, 0);
  const VectorXd expected = qp.h.llt().solve(-qp.g);
  EXPECT_LE((z - expected).lpNorm<Eigen::Infinity>(), 1e-9 * expected.lpNorm<Eigen::Infinity>());
  EXPECT_TRUE(solver.lower_multipliers().isZero(0.0));
  EXPECT_TRUE(solver.upper_multipliers().isZero(0.0));
}

TEST(BoxQp, EqualBoundsFixEveryVariable) {
  std::mt19937 rng(5);
  QpData qp = random_qp(rng, 5, 10.0);
  qp.lower << -1.0, 0.0, 0.5, 2.0, -3.0;
  qp.upper = qp.lower;
  BoxQp solver(8);
  load(solver, qp);
  ASSERT_EQ(solver.prepare(), SolveStatus::kConverged);
  VectorXd z(5);
  const BoxQpSummary summary = solver.solve(qp.g, z);
  ASSERT_EQ(summary.status, SolveStatus::kConverged);
  EXPECT_EQ(z, qp.lower);
  EXPECT_EQ(summary.iterations, 0);
  EXPECT_EQ(summary.active_count, 5);
  // Each equality reports its multiplier on the side where it is >= 0.
  const VectorXd gradient = qp.h * z + qp.g;
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(solver.lower_multipliers()(i), std::max(gradient(i), 0.0)) << i;
    EXPECT_EQ(solver.upper_multipliers()(i), std::max(-gradient(i), 0.0)) << i;
    EXPECT_EQ(solver.working_set()[i],
              gradient(i) >= 0.0 ? BoundState::kAtLower : BoundState::kAtUpper);
  }
  EXPECT_LE(kkt_violation(qp, z, solver), 1e-12);
}

TEST(BoxQp, EmptyProblemConverges) {
  BoxQp solver(3);
  ASSERT_TRUE(solver.resize(0));
  ASSERT_EQ(solver.prepare(), SolveStatus::kConverged);
  VectorXd z(0);
  const BoxQpSummary summary = solver.solve(VectorXd(0), z);
  EXPECT_EQ(summary.status, SolveStatus::kConverged);
  EXPECT_EQ(summary.active_count, 0);
}

/// A problem of size 40 with about a third of the variables at a bound.
QpData warm_start_problem() {
  std::mt19937 rng(11);
  QpData qp = random_qp(rng, 40, 1e3);
  for (int i = 0; i < 40; ++i) {
    qp.lower(i) = -1.0;
    qp.upper(i) = 1.0;
  }
  return qp;
}

TEST(BoxQp, WarmStartNeedsFewerChangesAndFindsTheSameSolution) {
  const QpData qp = warm_start_problem();
  BoxQp warm(40);
  load(warm, qp);
  ASSERT_EQ(warm.prepare(), SolveStatus::kConverged);
  VectorXd z_first(40);
  const BoxQpSummary first = warm.solve(qp.g, z_first);
  ASSERT_EQ(first.status, SolveStatus::kConverged);
  ASSERT_GE(first.active_count, 5);

  // The next sample: a slightly different gradient, H unchanged. Refactorise for the kept
  // working set (what a real-time iteration does) and solve from there.
  std::mt19937 rng(12);
  std::normal_distribution<double> normal;
  VectorXd g = qp.g;
  for (int i = 0; i < 40; ++i) g(i) += 1e-3 * normal(rng);
  ASSERT_EQ(warm.prepare(), SolveStatus::kConverged);
  VectorXd z_warm(40);
  const BoxQpSummary warm_summary = warm.solve(g, z_warm);
  ASSERT_EQ(warm_summary.status, SolveStatus::kConverged);

  BoxQp cold(40);  // working set all free
  load(cold, qp);
  ASSERT_EQ(cold.prepare(), SolveStatus::kConverged);
  VectorXd z_cold(40);
  const BoxQpSummary cold_summary = cold.solve(g, z_cold);
  ASSERT_EQ(cold_summary.status, SolveStatus::kConverged);

  EXPECT_LT(warm_summary.iterations, cold_summary.iterations);
  EXPECT_GE(cold_summary.iterations, cold_summary.active_count);
  EXPECT_LE((z_warm - z_cold).lpNorm<Eigen::Infinity>(), 1e-12);
  QpData perturbed = qp;
  perturbed.g = g;
  EXPECT_LE(kkt_violation(perturbed, z_warm, warm), 1e-12);
}

TEST(BoxQp, RepeatedSolvesOnUpdatedFactorStayExact) {
  // Without prepare() in between, every solve continues on the factor that the previous ones
  // updated: rounding must not accumulate.
  const QpData qp = warm_start_problem();
  BoxQp solver(40);
  load(solver, qp);
  ASSERT_EQ(solver.prepare(), SolveStatus::kConverged);
  std::mt19937 rng(13);
  std::normal_distribution<double> normal;
  QpData changing = qp;
  VectorXd z(40);
  int changes = 0;
  for (int sample = 0; sample < 400; ++sample) {
    for (int i = 0; i < 40; ++i) changing.g(i) = qp.g(i) + 2.0 * normal(rng);
    const BoxQpSummary summary = solver.solve(changing.g, z);
    ASSERT_EQ(summary.status, SolveStatus::kConverged) << sample;
    changes += summary.iterations;
    ASSERT_LE(kkt_violation(changing, z, solver), 1e-11) << sample;
  }
  EXPECT_GT(changes, 300);  // the factor really was updated many times
}

TEST(BoxQp, ShiftWorkingSetMovesEntriesAndRepeatsTheLastBlock) {
  BoxQp solver(6);
  solver.lower().setConstant(-1.0);
  solver.upper().setConstant(1.0);
  solver.hessian().setIdentity();
  using S = BoundState;
  const std::vector<S> initial = {S::kAtLower, S::kAtUpper, S::kFree,
                                  S::kAtLower, S::kAtUpper, S::kFree};
  std::copy(initial.begin(), initial.end(), solver.working_set().begin());
  ASSERT_EQ(solver.prepare(), SolveStatus::kConverged);

  solver.shift_working_set(2);
  const std::vector<S> shifted(solver.working_set().begin(), solver.working_set().end());
  EXPECT_EQ(shifted,
            (std::vector<S>{S::kFree, S::kAtLower, S::kAtUpper, S::kFree, S::kAtUpper, S::kFree}));
  // The factor belongs to the old working set: solve() refuses until prepare().
  VectorXd z = VectorXd::Constant(6, 7.0);
  const VectorXd g = VectorXd::LinSpaced(6, -3.0, 3.0);
  EXPECT_EQ(solver.solve(g, z).status, SolveStatus::kNumericalFailure);
  EXPECT_EQ(z, VectorXd::Constant(6, 7.0));
  ASSERT_EQ(solver.prepare(), SolveStatus::kConverged);
  ASSERT_EQ(solver.solve(g, z).status, SolveStatus::kConverged);
  EXPECT_TRUE(z.isApprox(VectorXd(-g).cwiseMax(-1.0).cwiseMin(1.0), 1e-15));

  // No-ops: nothing to shift, or nothing left to take entries from.
  const std::vector<S> before(solver.working_set().begin(), solver.working_set().end());
  for (int block : {0, -1, 6, 7}) {
    solver.shift_working_set(block);
    EXPECT_EQ(std::vector<S>(solver.working_set().begin(), solver.working_set().end()), before)
        << block;
  }
  EXPECT_EQ(solver.solve(g, z).status, SolveStatus::kConverged);  // still prepared
}

TEST(BoxQp, WorkingSetGuessIsSanitisedByPrepare) {
  BoxQp solver(3);
  solver.hessian().setIdentity();
  solver.lower() << -kInf, 0.5, -1.0;
  solver.upper() << 1.0, 0.5, kInf;
  using S = BoundState;
  solver.working_set()[0] = S::kAtLower;  // infinite: becomes free
  solver.working_set()[1] = S::kFree;     // equality: becomes fixed
  solver.working_set()[2] = S::kAtUpper;  // infinite: becomes free
  ASSERT_EQ(solver.prepare(), SolveStatus::kConverged);
  EXPECT_EQ(solver.working_set()[0], S::kFree);
  EXPECT_EQ(solver.working_set()[1], S::kAtLower);
  EXPECT_EQ(solver.working_set()[2], S::kFree);
  VectorXd z(3);
  ASSERT_EQ(solver.solve(Eigen::Vector3d(-2.0, 0.0, -2.0), z).status, SolveStatus::kConverged);
  EXPECT_EQ(z, Eigen::Vector3d(1.0, 0.5, 2.0));
}

TEST(BoxQp, NonFiniteOrMisSizedGradientIsInvalidAndLeavesZ) {
  BoxQp solver(3);
  solver.hessian().setIdentity();
  ASSERT_EQ(solver.prepare(), SolveStatus::kConverged);
  const VectorXd untouched = VectorXd::Constant(3, 42.0);
  VectorXd z = untouched;
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), kInf, -kInf}) {
    const BoxQpSummary summary = solver.solve(Eigen::Vector3d(1.0, bad, 0.0), z);
    EXPECT_EQ(summary.status, SolveStatus::kInvalidInput) << bad;
    EXPECT_EQ(z, untouched);
  }
  EXPECT_EQ(solver.solve(VectorXd::Zero(2), z).status, SolveStatus::kInvalidInput);
  VectorXd short_z(2);
  EXPECT_EQ(solver.solve(VectorXd::Zero(3), short_z).status, SolveStatus::kInvalidInput);
  EXPECT_EQ(solver.solve(VectorXd::Ones(3), z).status, SolveStatus::kConverged);
  EXPECT_EQ(z, VectorXd::Constant(3, -1.0));
}

TEST(BoxQp, BadBoundsAreInvalidInPrepare) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::pair<double, double>> bad = {
      {1.0, 0.0}, {nan, 1.0}, {0.0, nan}, {kInf, kInf}, {-kInf, -kInf}};
  for (const auto& [lo, up] : bad) {
    BoxQp solver(2);
    solver.hessian().setIdentity();
    solver.lower() << 0.0, lo;
    solver.upper() << 1.0, up;
    EXPECT_EQ(solver.prepare(), SolveStatus::kInvalidInput) << lo << " " << up;
    VectorXd z = VectorXd::Constant(2, 42.0);
    EXPECT_EQ(solver.solve(VectorXd::Zero(2), z).status, SolveStatus::kNumericalFailure);
    EXPECT_EQ(z, VectorXd::Constant(2, 42.0));
  }
}

TEST(BoxQp, IndefiniteHessianIsANumericalFailure) {
  BoxQp solver(2);
  solver.hessian() << 1.0, 0.0, 2.0, 1.0;  // eigenvalues 3 and -1
  solver.lower().setConstant(-1.0);
  solver.upper().setConstant(1.0);
  EXPECT_EQ(solver.prepare(), SolveStatus::kNumericalFailure);
  VectorXd z = VectorXd::Constant(2, 42.0);
  EXPECT_EQ(solver.solve(VectorXd::Zero(2), z).status, SolveStatus::kNumericalFailure);

  // With variable 1 fixed, H_FF = [1] is positive definite; the failure shows only when the
  // solve frees variable 1 (its multiplier at the lower bound is 0 + 2 * 0 - 1 = -1).
  solver.working_set()[1] = BoundState::kAtLower;
  ASSERT_EQ(solver.prepare(), SolveStatus::kConverged);
  const BoxQpSummary summary = solver.solve(Eigen::Vector2d(2.0, 0.0), z);
  EXPECT_EQ(summary.status, SolveStatus::kNumericalFailure);
  EXPECT_EQ(z, VectorXd::Constant(2, 42.0));
}

TEST(BoxQp, IterationLimitLeavesZAndKeepsProgress) {
  // H = I, minimiser at 10 in every coordinate, box [-1, 1]: from z = 0 with all variables
  // free, each working-set change fixes one variable at its upper bound.
  BoxQpOptions options;
  options.max_iterations = 1;
  BoxQp solver(4, options);
  solver.hessian().setIdentity();
  solver.lower().setConstant(-1.0);
  solver.upper().setConstant(1.0);
  ASSERT_EQ(solver.prepare(), SolveStatus::kConverged);
  const VectorXd g = VectorXd::Constant(4, -10.0);
  const VectorXd untouched = VectorXd::Constant(4, 42.0);
  VectorXd z = untouched;
  const BoxQpSummary summary = solver.solve(g, z);
  EXPECT_EQ(summary.status, SolveStatus::kMaxIterations);
  EXPECT_EQ(summary.iterations, 1);
  EXPECT_EQ(z, untouched);
  // The working set is kept, so repeated solves finish the job (one change each).
  int calls = 1;
  BoxQpSummary last;
  do {
    last = solver.solve(g, z);
    ++calls;
  } while (last.status == SolveStatus::kMaxIterations && calls < 10);
  EXPECT_EQ(last.status, SolveStatus::kConverged);
  EXPECT_EQ(calls, 4);
  EXPECT_EQ(z, VectorXd::Ones(4));
  EXPECT_EQ(solver.upper_multipliers(), VectorXd::Constant(4, 9.0));
}

TEST(BoxQp, SolveNeedsPrepareAfterConstructionResizeOrNewData) {
  BoxQp solver(3);
  VectorXd z = VectorXd::Constant(3, 42.0);
  EXPECT_EQ(solver.solve(VectorXd::Zero(3), z).status, SolveStatus::kNumericalFailure);
  solver.hessian().setIdentity();
  ASSERT_EQ(solver.prepare(), SolveStatus::kConverged);
  EXPECT_EQ(solver.solve(VectorXd::Zero(3), z).status, SolveStatus::kConverged);
  // Write access to H or the bounds counts as a change.
  solver.hessian()(0, 0) = 4.0;
  EXPECT_EQ(solver.solve(VectorXd::Zero(3), z).status, SolveStatus::kNumericalFailure);
  ASSERT_EQ(solver.prepare(), SolveStatus::kConverged);
  solver.lower()(0) = -1.0;
  EXPECT_EQ(solver.solve(VectorXd::Zero(3), z).status, SolveStatus::kNumericalFailure);
  ASSERT_EQ(solver.prepare(), SolveStatus::kConverged);
  solver.upper()(0) = 1.0;
  EXPECT_EQ(solver.solve(VectorXd::Zero(3), z).status, SolveStatus::kNumericalFailure);
  ASSERT_EQ(solver.prepare(), SolveStatus::kConverged);
  ASSERT_TRUE(solver.resize(2));
  VectorXd z2(2);
  EXPECT_EQ(solver.solve(VectorXd::Zero(2), z2).status, SolveStatus::kNumericalFailure);
  // Editing the working set after prepare(): variable 0 is in the factor, so it cannot be fixed
  // without a new prepare().
  solver.hessian().setIdentity();
  ASSERT_EQ(solver.prepare(), SolveStatus::kConverged);
  solver.working_set()[0] = BoundState::kAtUpper;
  EXPECT_EQ(solver.solve(VectorXd::Zero(2), z2).status, SolveStatus::kNumericalFailure);
}

TEST(BoxQp, ResizeWithinCapacityOnly) {
  BoxQp solver(5);
  EXPECT_EQ(solver.capacity(), 5);
  EXPECT_EQ(solver.size(), 5);
  EXPECT_FALSE(solver.resize(6));
  EXPECT_FALSE(solver.resize(-1));
  EXPECT_EQ(solver.size(), 5);
  EXPECT_TRUE(solver.resize(3));
  EXPECT_EQ(solver.size(), 3);
  EXPECT_EQ(solver.hessian().rows(), 3);
  EXPECT_EQ(solver.lower().size(), 3);
  EXPECT_EQ(solver.working_set().size(), 3u);
  EXPECT_EQ(solver.lower_multipliers().size(), 3);
  // resize() forgets the working set.
  solver.working_set()[1] = BoundState::kAtLower;
  EXPECT_TRUE(solver.resize(5));
  EXPECT_EQ(solver.working_set()[1], BoundState::kFree);
}

TEST(BoxQp, ConstructorAndOptionsValidation) {
  using hitch::testing::invalid_argument_message;
  EXPECT_EQ(invalid_argument_message([] { BoxQp(0); }), "box_qp.capacity must be > 0");
  EXPECT_EQ(invalid_argument_message([] { BoxQp(-3); }), "box_qp.capacity must be > 0");
  EXPECT_EQ(invalid_argument_message([] { BoxQpOptions{}.validate(); }), "");

  BoxQpOptions options;
  options.max_iterations = 0;
  EXPECT_EQ(invalid_argument_message([&] { options.validate(); }),
            "box_qp.max_iterations must be > 0");
  EXPECT_EQ(invalid_argument_message([&] { BoxQp(4, options); }),
            "box_qp.max_iterations must be > 0");
  for (double bad : {0.0, -1e-9, std::numeric_limits<double>::quiet_NaN(), kInf}) {
    options = {};
    options.feasibility_tolerance = bad;
    EXPECT_EQ(invalid_argument_message([&] { options.validate(); }),
              "box_qp.feasibility_tolerance must be finite and > 0")
        << bad;
    options = {};
    options.optimality_tolerance = bad;
    EXPECT_EQ(invalid_argument_message([&] { options.validate(); }),
              "box_qp.optimality_tolerance must be finite and > 0")
        << bad;
  }
}

TEST(BoxQp, HotPathDoesNotAllocate) {
  std::mt19937 rng(17);
  const QpData qp = random_qp(rng, 60, 1e4);
  std::normal_distribution<double> normal;
  VectorXd g2 = qp.g;
  for (int i = 0; i < 60; ++i) g2(i) += normal(rng);
  BoxQp solver(80);
  VectorXd z(60);
  const MatrixXd lower_h = qp.h.triangularView<Eigen::Lower>();

  const long before = g_new_calls.load();
  const bool resized = solver.resize(60);
  solver.hessian() = lower_h;
  solver.lower() = qp.lower;
  solver.upper() = qp.upper;
  const SolveStatus prepared = solver.prepare();
  const BoxQpSummary cold = solver.solve(qp.g, z);
  solver.shift_working_set(6);
  const SolveStatus prepared_again = solver.prepare();
  const BoxQpSummary warm = solver.solve(g2, z);
  const long after = g_new_calls.load();

  EXPECT_EQ(after, before);
  EXPECT_TRUE(resized);
  EXPECT_EQ(prepared, SolveStatus::kConverged);
  EXPECT_EQ(prepared_again, SolveStatus::kConverged);
  EXPECT_EQ(cold.status, SolveStatus::kConverged);
  EXPECT_EQ(warm.status, SolveStatus::kConverged);
  EXPECT_GT(cold.iterations + warm.iterations, 10);  // the factor updates ran too
}

}  // namespace
}  // namespace hitch::control

// Prediction model values, the coupling sign, RK4 order and AD sensitivities.
#include <gtest/gtest.h>

#include <cmath>

#include "hitch/control/model/actuator_lag.hpp"
#include "hitch/control/model/rk4.hpp"
#include "hitch/control/model/tractor_trailer_model.hpp"
#include "hitch/control/sim/plant.hpp"

namespace hitch::control {
namespace {

ModelParameters nominal() { return ModelParameters{}; }

TEST(FullDynamics, StraightAlignedMovesAtMuV) {
  ModelParameters m = nominal();
  m.slip.mu = 0.8;
  State x = State::Zero();
  x(kXi) = -2.4;
  Input u = Input::Zero();
  State xdot;
  FullDynamics::rhs<double>(x, u, {}, m, xdot);
  EXPECT_DOUBLE_EQ(xdot(kXt), 0.8);
  EXPECT_DOUBLE_EQ(xdot(kYt), 0.0);
  EXPECT_DOUBLE_EQ(xdot(kPsiT), 0.0);
  EXPECT_DOUBLE_EQ(xdot(kXi), 0.8);
  EXPECT_DOUBLE_EQ(xdot(kPsiI), 0.0);
}

TEST(FullDynamics, HandComputedYawRatesAndCouplingSign) {
  // Tractor steers left 10 deg, trailer aligned, trailer unsteered: psi_t' = v tan(10deg)/1.4.
  // The hitch 1.1 m behind the rear axle swings right, so the trailer yaw rate starts negative:
  // psi_i' = -(1.1/1.3) * psi_t' (beta = 0, delta_i = 0), the "-" sign of eq. (20).
  const ModelParameters m = nominal();
  State x = State::Zero();
  Input u(deg_to_rad(10.0), 0.0);
  State xdot;
  FullDynamics::rhs<double>(x, u, {}, m, xdot);
  const double psi_t_rate = std::tan(deg_to_rad(10.0)) / 1.4;
  EXPECT_NEAR(xdot(kPsiT), 0.12595, 1e-5);
  EXPECT_DOUBLE_EQ(xdot(kPsiT), psi_t_rate);
  EXPECT_DOUBLE_EQ(xdot(kPsiI), -(1.1 / 1.3) * psi_t_rate);
  EXPECT_LT(xdot(kPsiI), 0.0);

  // Articulated: beta = 20 deg, trailer steer 5 deg, eta = 0.9, kappa = 0.8, mu = 0.9.
  ModelParameters s = nominal();
  s.slip = {0.9, 0.8, 0.9};
  x(kPsiT) = deg_to_rad(30.0);
  x(kPsiI) = deg_to_rad(10.0);
  u << deg_to_rad(-15.0), deg_to_rad(5.0);
  FullDynamics::rhs<double>(x, u, {}, s, xdot);
  const double a = 0.9 * deg_to_rad(5.0) + deg_to_rad(20.0);
  const double yt = 0.9 * std::tan(0.8 * deg_to_rad(-15.0)) / 1.4;
  EXPECT_DOUBLE_EQ(xdot(kPsiT), yt);
  EXPECT_NEAR(xdot(kPsiI), 0.9 / 1.3 * std::sin(a) - 1.1 / 1.3 * yt * std::cos(a), 1e-15);
  EXPECT_NEAR(xdot(kXt), 0.9 * std::cos(deg_to_rad(30.0)), 1e-15);
  EXPECT_NEAR(xdot(kYi), 0.9 * std::sin(deg_to_rad(10.0)), 1e-15);
}

TEST(AgentDynamics, SubsystemModelsAgreeWithTheFullModel) {
  ModelParameters m = nominal();
  m.slip = {0.95, 0.9, 0.85};
  State x;
  x << 1.0, 2.0, 0.3, -1.0, 1.5, 0.1;
  const Input u(0.2, -0.1);
  State full;
  FullDynamics::rhs<double>(x, u, {}, m, full);

  Eigen::Vector3d tractor;
  TractorDynamics::rhs<double>(x.head<3>(), u.head<1>(), {}, m, tractor);
  EXPECT_TRUE(tractor.isApprox(full.head<3>()));

  Eigen::Matrix<double, 6, 1> coop;
  CooperativeDynamics::rhs<double>(x, u.head<1>(), Eigen::Matrix<double, 1, 1>(u(1)), m, coop);
  EXPECT_TRUE(coop.isApprox(full));

  Eigen::Vector4d xi(x(kXi), x(kYi), x(kPsiI), x(kPsiT));
  Eigen::Vector4d indep;
  IndependentTrailerDynamics::rhs<double>(xi, u.tail<1>(), Eigen::Matrix<double, 1, 1>(u(0)), m,
                                          indep);
  EXPECT_NEAR(indep(2), full(kPsiI), 1e-15);
  EXPECT_NEAR(indep(3), full(kPsiT), 1e-15);
  EXPECT_NEAR(indep(0), full(kXi), 1e-15);

  // Decoupled trailer: the coupling term is gone, only (mu v / L_i) sin(eta delta_i + beta).
  Eigen::Vector3d dec;
  DecoupledTrailerDynamics::rhs<double>(xi.head<3>(), u.tail<1>(),
                                        Eigen::Matrix<double, 1, 1>(x(kPsiT)), m, dec);
  EXPECT_NEAR(dec(2), 0.95 / 1.3 * std::sin(0.85 * -0.1 + 0.3 - 0.1), 1e-15);
}

TEST(Rk4, FourthOrderConvergence) {
  // Error against a very fine solution shrinks by ~2^4 when the step halves.
  const ModelParameters m = nominal();
  State x0;
  x0 << 0.0, 0.0, 0.2, -2.4, 0.0, -0.1;
  const Input u(0.4, -0.3);
  using I = Rk4<FullDynamics>;
  const State ref = I::step(x0, u, {}, m, 2.0, 4096);
  const double e1 = (I::step(x0, u, {}, m, 2.0, 8) - ref).norm();
  const double e2 = (I::step(x0, u, {}, m, 2.0, 16) - ref).norm();
  const double e3 = (I::step(x0, u, {}, m, 2.0, 32) - ref).norm();
  EXPECT_NEAR(std::log2(e1 / e2), 4.0, 0.3);
  EXPECT_NEAR(std::log2(e2 / e3), 4.0, 0.3);
}

template <class Dyn>
void check_jacobians_against_finite_differences(const typename Rk4<Dyn>::StateVec& x,
                                                const typename Rk4<Dyn>::InputVec& u,
                                                const typename Rk4<Dyn>::ParamVec& p) {
  using I = Rk4<Dyn>;
  ModelParameters m = nominal();
  m.slip = {0.9, 0.85, 0.95};
  typename I::StateVec xn;
  typename I::StateJac a;
  typename I::InputJac b;
  I::step_with_jacobians(x, u, p, m, 0.1, 2, xn, a, b);
  EXPECT_TRUE(xn.isApprox(I::step(x, u, p, m, 0.1, 2), 1e-14));
  const double h = 1e-6;
  for (int j = 0; j < I::kNx; ++j) {
    typename I::StateVec xp = x, xm = x;
    xp(j) += h;
    xm(j) -= h;
    const typename I::StateVec col =
        (I::step(xp, u, p, m, 0.1, 2) - I::step(xm, u, p, m, 0.1, 2)) / (2 * h);
    EXPECT_LT((col - a.col(j)).cwiseAbs().maxCoeff(), 1e-8) << "dF/dx column " << j;
  }
  for (int j = 0; j < I::kNu; ++j) {
    typename I::InputVec up = u, um = u;
    up(j) += h;
    um(j) -= h;
    const typename I::StateVec col =
        (I::step(x, up, p, m, 0.1, 2) - I::step(x, um, p, m, 0.1, 2)) / (2 * h);
    EXPECT_LT((col - b.col(j)).cwiseAbs().maxCoeff(), 1e-8) << "dF/du column " << j;
  }
  // Hessian of lambda^T F against central differences of lambda^T [A B].
  typename I::StateVec lambda;
  for (int i = 0; i < I::kNx; ++i) lambda(i) = 0.3 * (i + 1) * (i % 2 ? -1.0 : 1.0);
  typename I::Hessian hess;
  I::weighted_hessian(x, u, p, m, 0.1, 2, lambda, hess);
  EXPECT_LT((hess - hess.transpose()).cwiseAbs().maxCoeff(), 1e-12);
  auto gradient = [&](const typename I::StateVec& xx, const typename I::InputVec& uu) {
    typename I::StateVec n;
    typename I::StateJac aa;
    typename I::InputJac bb;
    I::step_with_jacobians(xx, uu, p, m, 0.1, 2, n, aa, bb);
    Eigen::Matrix<double, I::kNz, 1> g;
    g << aa.transpose() * lambda, bb.transpose() * lambda;
    return g;
  };
  for (int j = 0; j < I::kNz; ++j) {
    typename I::StateVec xp = x, xm = x;
    typename I::InputVec up = u, um = u;
    if (j < I::kNx) {
      xp(j) += h;
      xm(j) -= h;
    } else {
      up(j - I::kNx) += h;
      um(j - I::kNx) -= h;
    }
    const auto col = ((gradient(xp, up) - gradient(xm, um)) / (2 * h)).eval();
    EXPECT_LT((col - hess.col(j)).cwiseAbs().maxCoeff(), 1e-7) << "Hessian column " << j;
  }
}

TEST(Rk4, FullModelSensitivitiesMatchFiniteDifferences) {
  State x;
  x << 3.0, -1.0, 0.7, 1.2, -2.5, 0.2;
  check_jacobians_against_finite_differences<FullDynamics>(x, Input(0.3, -0.2), {});
}

TEST(Rk4, AgentModelSensitivitiesMatchFiniteDifferences) {
  const Eigen::Matrix<double, 1, 1> p(0.25);
  check_jacobians_against_finite_differences<TractorDynamics>(Eigen::Vector3d(1, 2, 0.4),
                                                              Eigen::Matrix<double, 1, 1>(0.3), {});
  check_jacobians_against_finite_differences<DecoupledTrailerDynamics>(
      Eigen::Vector3d(1, 2, 0.4), Eigen::Matrix<double, 1, 1>(-0.2), p);
  Eigen::Matrix<double, 6, 1> x6;
  x6 << 3.0, -1.0, 0.7, 1.2, -2.5, 0.2;
  check_jacobians_against_finite_differences<CooperativeDynamics>(
      x6, Eigen::Matrix<double, 1, 1>(0.3), p);
  check_jacobians_against_finite_differences<IndependentTrailerDynamics>(
      Eigen::Vector4d(1, 2, 0.4, 0.9), Eigen::Matrix<double, 1, 1>(-0.2), p);
}

TEST(Rk4, SteeredAxleAndLaggedModelSensitivitiesMatchFiniteDifferences) {
  const Eigen::Matrix<double, 1, 1> p(0.25);
  Eigen::Matrix<double, 6, 1> x6;
  x6 << 3.0, -1.0, 0.7, 1.2, -2.5, 0.2;
  check_jacobians_against_finite_differences<SteeredFullDynamics>(x6, Input(0.3, -0.2), {});
  check_jacobians_against_finite_differences<SteeredDecoupledTrailerDynamics>(
      Eigen::Vector3d(1, 2, 0.4), Eigen::Matrix<double, 1, 1>(-0.2), p);
  check_jacobians_against_finite_differences<SteeredCooperativeDynamics>(
      x6, Eigen::Matrix<double, 1, 1>(0.3), p);
  check_jacobians_against_finite_differences<SteeredIndependentTrailerDynamics>(
      Eigen::Vector4d(1, 2, 0.4, 0.9), Eigen::Matrix<double, 1, 1>(-0.2), p);
  Eigen::Matrix<double, 8, 1> x8;
  x8 << x6, 0.1, -0.05;
  check_jacobians_against_finite_differences<
      LaggedFullDynamicsT<PredictionKinematics::kSteeredAxle>>(x8, Input(0.3, -0.2), {});
  check_jacobians_against_finite_differences<LaggedTractorDynamics>(
      Eigen::Vector4d(1, 2, 0.4, 0.1), Eigen::Matrix<double, 1, 1>(0.3), {});
  check_jacobians_against_finite_differences<
      LaggedDecoupledTrailerDynamicsT<PredictionKinematics::kSteeredAxle>>(
      Eigen::Vector4d(1, 2, 0.4, 0.1), Eigen::Matrix<double, 1, 1>(-0.2), p);
  check_jacobians_against_finite_differences<
      LaggedCooperativeDynamicsT<PredictionKinematics::kSteeredAxle>>(
      x8, Eigen::Matrix<double, 1, 1>(0.3), p);
  Eigen::Matrix<double, 6, 1> xi6;
  xi6 << 1, 2, 0.4, 0.9, 0.1, -0.05;
  check_jacobians_against_finite_differences<
      LaggedIndependentTrailerDynamicsT<PredictionKinematics::kSteeredAxle>>(
      xi6, Eigen::Matrix<double, 1, 1>(-0.2), p);
}

TEST(SteeredAxle, IsThePlantsExactChainWithoutBumps) {
  ModelParameters m = nominal();
  m.slip = {0.9, 0.85, 0.8};
  State x;
  x << 3.0, -1.0, 0.7, 0.0, 0.0, 0.3;
  const Input u(0.25, -0.3);
  State model;
  SteeredFullDynamics::rhs<double>(x, u, {}, m, model);
  const State plant = plant_state_derivative(PlantKinematics::kExactChain, m.geometry, m.speed_mps,
                                             x, u, m.slip, Eigen::Vector2d::Zero());
  EXPECT_LT((model - plant).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(SteeredAxle, SubsystemModelsAgreeWithTheFullModel) {
  ModelParameters m = nominal();
  m.slip = {0.95, 0.9, 0.85};
  State x;
  x << 1.0, 2.0, 0.3, -1.0, 1.5, 0.1;
  const Input u(0.2, -0.1);
  State full;
  SteeredFullDynamics::rhs<double>(x, u, {}, m, full);
  Eigen::Matrix<double, 6, 1> coop;
  SteeredCooperativeDynamics::rhs<double>(x, u.head<1>(), Eigen::Matrix<double, 1, 1>(u(1)), m,
                                          coop);
  EXPECT_LT((coop - full).cwiseAbs().maxCoeff(), 1e-15);
  Eigen::Vector4d xi(x(kXi), x(kYi), x(kPsiI), x(kPsiT));
  Eigen::Vector4d indep;
  SteeredIndependentTrailerDynamics::rhs<double>(xi, u.tail<1>(), Eigen::Matrix<double, 1, 1>(u(0)),
                                                 m, indep);
  EXPECT_NEAR(indep(0), full(kXi), 1e-15);
  EXPECT_NEAR(indep(1), full(kYi), 1e-15);
  EXPECT_NEAR(indep(2), full(kPsiI), 1e-15);
  EXPECT_NEAR(indep(3), full(kPsiT), 1e-15);
  // Decoupled: the full model with the tractor driving straight (delta_t = 0).
  Eigen::Vector3d dec;
  SteeredDecoupledTrailerDynamics::rhs<double>(xi.head<3>(), u.tail<1>(),
                                               Eigen::Matrix<double, 1, 1>(x(kPsiT)), m, dec);
  SteeredFullDynamics::rhs<double>(x, Input(0.0, u(1)), {}, m, full);
  EXPECT_LT((dec - full.segment<3>(kXi)).cwiseAbs().maxCoeff(), 1e-15);
}

/// Drives the model straight ahead for `duration_s` with the trailer steered at delta_i;
/// returns the trailer axle's lateral offset from the tractor's line y = 0 (+ left), m.
template <class Dyn>
double trailer_offset_after(double delta_i, double duration_s) {
  const ModelParameters m = nominal();
  State x;
  x << 0.0, 0.0, 0.0, -2.4, 0.0, 0.0;
  const Input u(0.0, delta_i);
  for (int k = 0; k < static_cast<int>(duration_s / 0.1); ++k) {
    x = Rk4<Dyn>::step(x, u, {}, m, 0.1, 4);
  }
  return x(kYi);
}

TEST(SteeredAxle, AHeldTrailerAngleOffsetsTheAxleWhereEquationOneDriftsTheOtherWay) {
  // The steered axle settles L_i sin(delta_i) to the right of the track (the trailer body yaws
  // by delta_i, its wheels roll parallel to the tractor); eq. (1) moves the trailer point along
  // psi_i = psi_t + delta_i, a drift to the left without bound.
  const double delta_i = 0.05;
  const double settled = trailer_offset_after<SteeredFullDynamics>(delta_i, 30.0);
  EXPECT_NEAR(settled, -1.3 * std::sin(delta_i), 1e-3);
  EXPECT_NEAR(trailer_offset_after<SteeredFullDynamics>(delta_i, 60.0), settled, 1e-6);
  const double paper_9s = trailer_offset_after<FullDynamics>(delta_i, 9.0);
  EXPECT_GT(paper_9s, 0.3);
  EXPECT_GT(trailer_offset_after<FullDynamics>(delta_i, 18.0), 1.8 * paper_9s);
}

TEST(ActuatorLag, TheLagStatesFollowTheCommandWithTheirTimeConstants) {
  using Lagged = LaggedFullDynamicsT<PredictionKinematics::kSteeredAxle>;
  ModelParameters m = nominal();
  m.lag = {0.3, 0.6};
  Eigen::Matrix<double, 8, 1> x = Eigen::Matrix<double, 8, 1>::Zero();
  x(kXi) = -2.4;
  const Input command(0.2, -0.1);
  const double t_s = 0.6;
  for (int k = 0; k < 6; ++k) x = Rk4<Lagged>::step(x, command, {}, m, 0.1, 4);
  EXPECT_NEAR(x(6), 0.2 * (1.0 - std::exp(-t_s / 0.3)), 1e-6);
  EXPECT_NEAR(x(7), -0.1 * (1.0 - std::exp(-t_s / 0.6)), 1e-6);
  // The kinematics run on the lag states, not on the command.
  Eigen::Matrix<double, 8, 1> xdot;
  Lagged::rhs<double>(x, command, {}, m, xdot);
  State plain;
  SteeredFullDynamics::rhs<double>(x.head<6>(), Input(x(6), x(7)), {}, m, plain);
  EXPECT_LT((xdot.head<6>() - plain).cwiseAbs().maxCoeff(), 1e-15);
}

}  // namespace
}  // namespace hitch::control

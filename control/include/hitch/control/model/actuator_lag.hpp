#pragma once
/// \file
/// The five agent models of tractor_trailer_model.hpp with the steering actuators' first-order
/// lag as states. The steering actuators do not take the commanded angle at once: each follows
/// it with a first-order lag (the virtual vehicle's tractor 0.3 s, trailer 0.6 s; the paper
/// notes the trailer actuator is the slower one and that this made its CeNMPC oscillate with
/// large trailer weights). A controller that predicts with the command as the actual angle
/// expects the trailer to react within one sample, while it needs about two time constants.
/// With the lag as states, the decision input is the COMMANDED angle c and the model steers with
/// the ACTUAL angle delta:
///
///     delta' = (c - delta) / tau         (tau: ActuatorLag, per actuator, > 0)
///
/// and the kinematics of the wrapped model run on delta. Each agent gets one lag state per
/// actuator whose angle it predicts: its own decision inputs and, in the distributed structure,
/// the other agent's planned command (a stage parameter) that moves the other actuator. The
/// actuator states come after the kinematic states, start at the measured angles, and carry no
/// weight. Rate limits are not modelled (they would be state-input constraints, which the box
/// QP does not have); the lag is what shapes the response below the rate limit.

#include <Eigen/Core>

#include "hitch/control/model/tractor_trailer_model.hpp"

namespace hitch::control {

/// Lag states of the centralized model: x = (x_t, y_t, psi_t, x_i, y_i, psi_i, delta_t,
/// delta_i), u = commanded (c_t, c_i).
template <PredictionKinematics K>
struct LaggedFullDynamicsT {
  static constexpr int kNx = 8, kNu = 2, kNp = 0;
  static constexpr int kKinematicStates = 6;  ///< x.head(6) are the kinematic states.
  template <class T>
  static void rhs(const Eigen::Matrix<T, kNx, 1>& x, const Eigen::Matrix<T, kNu, 1>& u,
                  const Eigen::Matrix<double, kNp, 1>& /*p*/, const ModelParameters& m,
                  Eigen::Matrix<T, kNx, 1>& xdot) {
    Eigen::Matrix<T, kStateDim, 1> chain;
    detail::chain_rhs<K, T, T, double>(x.template head<kStateDim>(), x(6), x(7), m.slip.mu,
                                       m.slip.kappa, m.slip.eta, m.geometry, m.speed_mps, chain);
    xdot.template head<kStateDim>() = chain;
    xdot(6) = (u(0) - x(6)) / m.lag.tractor_time_constant_s;
    xdot(7) = (u(1) - x(7)) / m.lag.trailer_time_constant_s;
  }
};

/// Decentralized tractor: x = (x_t, y_t, psi_t, delta_t), u = (c_t).
struct LaggedTractorDynamics {
  static constexpr int kNx = 4, kNu = 1, kNp = 0;
  static constexpr int kKinematicStates = 3;
  template <class T>
  static void rhs(const Eigen::Matrix<T, kNx, 1>& x, const Eigen::Matrix<T, kNu, 1>& u,
                  const Eigen::Matrix<double, kNp, 1>& p, const ModelParameters& m,
                  Eigen::Matrix<T, kNx, 1>& xdot) {
    Eigen::Matrix<T, 3, 1> body;
    TractorDynamics::rhs<T>(x.template head<3>(), Eigen::Matrix<T, 1, 1>(x(3)), p, m, body);
    xdot.template head<3>() = body;
    xdot(3) = (u(0) - x(3)) / m.lag.tractor_time_constant_s;
  }
};

/// Decentralized trailer: x = (x_i, y_i, psi_i, delta_i), u = (c_i), p = (psi_t) held.
template <PredictionKinematics K>
struct LaggedDecoupledTrailerDynamicsT {
  static constexpr int kNx = 4, kNu = 1, kNp = 1;
  static constexpr int kKinematicStates = 3;
  template <class T>
  static void rhs(const Eigen::Matrix<T, kNx, 1>& x, const Eigen::Matrix<T, kNu, 1>& u,
                  const Eigen::Matrix<double, kNp, 1>& p, const ModelParameters& m,
                  Eigen::Matrix<T, kNx, 1>& xdot) {
    Eigen::Matrix<T, 3, 1> body;
    DecoupledTrailerDynamicsT<K>::template rhs<T>(x.template head<3>(),
                                                  Eigen::Matrix<T, 1, 1>(x(3)), p, m, body);
    xdot.template head<3>() = body;
    xdot(3) = (u(0) - x(3)) / m.lag.trailer_time_constant_s;
  }
};

/// Cooperative distributed tractor: x = (six states, delta_t, delta_i), u = (c_t),
/// p = (c_i*), the trailer agent's planned command, which moves delta_i through its lag.
template <PredictionKinematics K>
struct LaggedCooperativeDynamicsT {
  static constexpr int kNx = 8, kNu = 1, kNp = 1;
  static constexpr int kKinematicStates = 6;
  template <class T>
  static void rhs(const Eigen::Matrix<T, kNx, 1>& x, const Eigen::Matrix<T, kNu, 1>& u,
                  const Eigen::Matrix<double, kNp, 1>& p, const ModelParameters& m,
                  Eigen::Matrix<T, kNx, 1>& xdot) {
    Eigen::Matrix<T, kStateDim, 1> chain;
    detail::chain_rhs<K, T, T, double>(x.template head<kStateDim>(), x(6), x(7), m.slip.mu,
                                       m.slip.kappa, m.slip.eta, m.geometry, m.speed_mps, chain);
    xdot.template head<kStateDim>() = chain;
    xdot(6) = (u(0) - x(6)) / m.lag.tractor_time_constant_s;
    xdot(7) = (T(p(0)) - x(7)) / m.lag.trailer_time_constant_s;
  }
};

/// Independent distributed trailer: x = (x_i, y_i, psi_i, psi_t, delta_i, delta_t), u = (c_i),
/// p = (c_t*), the tractor agent's planned command, which moves delta_t through its lag.
template <PredictionKinematics K>
struct LaggedIndependentTrailerDynamicsT {
  static constexpr int kNx = 6, kNu = 1, kNp = 1;
  static constexpr int kKinematicStates = 4;
  template <class T>
  static void rhs(const Eigen::Matrix<T, kNx, 1>& x, const Eigen::Matrix<T, kNu, 1>& u,
                  const Eigen::Matrix<double, kNp, 1>& p, const ModelParameters& m,
                  Eigen::Matrix<T, kNx, 1>& xdot) {
    using std::cos;
    using std::sin;
    const double mu_v = m.slip.mu * m.speed_mps;
    const T w_t = detail::yaw_rate_of_tractor<T, double, T>(mu_v, m.slip.kappa, x(5), m.geometry);
    const T s = m.slip.eta * x(4);
    xdot(2) = detail::yaw_rate_of_trailer<K, T, double>(x(3) - x(2), s, mu_v, w_t, m.geometry);
    detail::trailer_point_velocity<K, T, double>(x(3), x(2), mu_v, w_t, xdot(2), m.geometry,
                                                 xdot(0), xdot(1));
    xdot(3) = w_t;
    xdot(4) = (u(0) - x(4)) / m.lag.trailer_time_constant_s;
    xdot(5) = (T(p(0)) - x(5)) / m.lag.tractor_time_constant_s;
  }
};

}  // namespace hitch::control

#pragma once
/// \file
/// Continuous-time prediction models of the tractor-trailer (paper, eq. 1, 12 and 20, and the
/// steered-axle chain that a real steered trailer follows), written once as scalar templates so
/// that the same code gives values (double) and derivatives (Eigen::AutoDiffScalar) for the
/// integrator in rk4.hpp.
///
/// State x = (x_t, y_t, psi_t, x_i, y_i, psi_i), input u = (delta_t, delta_i). Notation:
/// e(a) = (cos a, sin a), n(a) = (-sin a, cos a), beta = psi_t - psi_i, s = eta delta_i and
/// w_t = mu v tan(kappa delta_t) / L_t, the tractor's yaw rate. Both kinematics share the
/// tractor:
///
///     P_t' = mu v e(psi_t),   psi_t' = w_t
///
/// PredictionKinematics::kSteeredAxle (the default; derived in docs/plant-model.md). The hitch
/// H = P_t - L_d e(psi_t) moves with v_H = mu v e(psi_t) - L_d w_t n(psi_t); the trailer axle
/// P_i = H - L_i e(psi_i) is steered by s against the drawbar and rolls without side slip along
/// psi_i - s, i.e. v_Pi . n(psi_i - s) = 0 with v_Pi = v_H - L_i psi_i' n(psi_i):
///
///     psi_i' = [mu v sin(beta + s) - L_d w_t cos(beta + s)] / (L_i cos s)
///     P_i'   = mu v e(psi_t) - L_d w_t n(psi_t) - L_i psi_i' n(psi_i)
///
/// PredictionKinematics::kPaper, eq. (1) as printed, with the "-" coupling sign:
///
///     psi_i' = [mu v sin(beta + s) - L_d w_t cos(beta + s)] / L_i,   P_i' = mu v e(psi_i)
///
/// Why the steered-axle chain is the default: eq. (1) moves the trailer point along psi_i, the
/// real steered axle along psi_i - s. Held straight at delta_i = 0.05 rad, the real axle settles
/// L_i sin(eta delta_i) = 0.065 m to the right of the tractor's track (the body yaws by s, the
/// axle moves parallel), while eq. (1) predicts a drift without bound to the left: the trailer
/// input's effect on the trailer's position has the wrong sign, and a controller predicting
/// with it steers the trailer against itself. Eq. (1) is kept to reproduce the paper and for a
/// plant that follows it (the `ideal` scenario). Both are the same at s = 0 and cos s = 1.
///
/// Sign of the coupling term: eq. (1) prints "+", the interaction term g2 of eq. (20) prints
/// "-". We use "-": the hitch sits L_d behind the rear axle, so when the tractor yaws left
/// (w_t > 0) the hitch swings right, with velocity -L_d w_t n(psi_t); its component normal to
/// the trailer, divided by L_i, is the term above. Positive delta_i turns the trailer
/// counter-clockwise.
///
/// The five agent models of the three NMPC structures are below, each a template on the
/// kinematics. Each is a struct with the compile-time sizes kNx (states), kNu (decision inputs),
/// kNp (per-stage parameters: inputs of the other agent or quantities held constant) and a
/// templated rhs().

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "hitch/control/types.hpp"

namespace hitch::control {

/// Which kinematics the prediction models (and the estimator) follow. See the file comment.
enum class PredictionKinematics : std::uint8_t {
  kSteeredAxle,  ///< The chain with a steered trailer axle rolling along psi_i - s (default).
  kPaper,        ///< The paper's eq. (1): the trailer point moves along psi_i.
};

/// First-order time constants of the steering actuators, s, for the models that predict the
/// actuators' lag (model/actuator_lag.hpp). Defaults: the virtual vehicle's actuators.
struct ActuatorLag {
  double tractor_time_constant_s = 0.3;  ///< delta_t follows its command with this lag; > 0.
  double trailer_time_constant_s = 0.6;  ///< delta_i follows its command with this lag; > 0.
};

/// Everything the prediction model needs besides state and input.
struct ModelParameters {
  VehicleGeometry geometry;
  double speed_mps = 1.0;  ///< Commanded longitudinal speed v (fixed during a run).
  SlipParameters slip;     ///< Current estimate of mu, kappa, eta.
  ActuatorLag lag;         ///< Read only by the models with lag states.
};

namespace detail {
/// Tractor yaw rate w_t = mu v tan(kappa delta_t) / L_t, eq. (1), as type T; mu v and kappa of
/// type S (double, or a slip variable of the estimator), the angle of type U (an input of the
/// controllers, or measured data for the estimator).
template <class T, class S, class U>
T yaw_rate_of_tractor(const S& mu_v, const S& kappa, const U& delta_t, const VehicleGeometry& g) {
  using std::tan;
  return T(mu_v * tan(kappa * delta_t) / g.tractor_wheelbase_m);
}

/// Trailer yaw rate for kinematics K: [mu v sin(beta + s) - L_d w_t cos(beta + s)] / L_i,
/// divided by cos s for the steered axle. `w_t` = 0 drops the coupling (eq. 12).
template <PredictionKinematics K, class T, class S>
T yaw_rate_of_trailer(const T& beta, const T& s, const S& mu_v, const T& w_t,
                      const VehicleGeometry& g) {
  using std::cos;
  using std::sin;
  const T angle = beta + s;
  T rate = (mu_v * sin(angle) - g.hitch_offset_m * w_t * cos(angle)) / g.trailer_drawbar_m;
  if constexpr (K == PredictionKinematics::kSteeredAxle) rate /= cos(s);
  return rate;
}

/// Velocity of the trailer axle point for kinematics K, m/s: mu v e(psi_i) (eq. 1), or the
/// chain's mu v e(psi_t) - L_d w_t n(psi_t) - L_i psi_i' n(psi_i).
template <PredictionKinematics K, class T, class S>
void trailer_point_velocity(const T& psi_t, const T& psi_i, const S& mu_v, const T& w_t,
                            const T& psi_i_dot, const VehicleGeometry& g, T& vx, T& vy) {
  using std::cos;
  using std::sin;
  if constexpr (K == PredictionKinematics::kPaper) {
    vx = mu_v * cos(psi_i);
    vy = mu_v * sin(psi_i);
  } else {
    const T st = sin(psi_t), ct = cos(psi_t);
    const T si = sin(psi_i), ci = cos(psi_i);
    vx = mu_v * ct + g.hitch_offset_m * w_t * st + g.trailer_drawbar_m * psi_i_dot * si;
    vy = mu_v * st - g.hitch_offset_m * w_t * ct - g.trailer_drawbar_m * psi_i_dot * ci;
  }
}

/// The six-state right-hand side for kinematics K with slip (mu, kappa, eta) of type S and
/// inputs of type U (the estimator differentiates with respect to slip and state, the
/// controllers with respect to state and input). Shared by every agent and the estimator.
template <PredictionKinematics K, class T, class U, class S>
void chain_rhs(const Eigen::Matrix<T, kStateDim, 1>& x, const U& delta_t, const U& delta_i,
               const S& mu, const S& kappa, const S& eta, const VehicleGeometry& g,
               double speed_mps, Eigen::Matrix<T, kStateDim, 1>& xdot) {
  using std::cos;
  using std::sin;
  const S mu_v = mu * speed_mps;
  const T w_t = yaw_rate_of_tractor<T, S, U>(mu_v, kappa, delta_t, g);
  const T s = T(eta * delta_i);
  const T psi_i_dot = yaw_rate_of_trailer<K, T, S>(x(kPsiT) - x(kPsiI), s, mu_v, w_t, g);
  xdot(kXt) = mu_v * cos(x(kPsiT));
  xdot(kYt) = mu_v * sin(x(kPsiT));
  xdot(kPsiT) = w_t;
  trailer_point_velocity<K, T, S>(x(kPsiT), x(kPsiI), mu_v, w_t, psi_i_dot, g, xdot(kXi),
                                  xdot(kYi));
  xdot(kPsiI) = psi_i_dot;
}
}  // namespace detail

/// Centralized model: 6 states, inputs (delta_t, delta_i), no stage parameters.
template <PredictionKinematics K>
struct FullDynamicsT {
  static constexpr int kNx = 6, kNu = 2, kNp = 0;
  template <class T>
  static void rhs(const Eigen::Matrix<T, kNx, 1>& x, const Eigen::Matrix<T, kNu, 1>& u,
                  const Eigen::Matrix<double, kNp, 1>& /*p*/, const ModelParameters& m,
                  Eigen::Matrix<T, kNx, 1>& xdot) {
    detail::chain_rhs<K, T, T, double>(x, u(kDeltaT), u(kDeltaI), m.slip.mu, m.slip.kappa,
                                       m.slip.eta, m.geometry, m.speed_mps, xdot);
  }
};

/// Decentralized tractor (f1 of eq. 20): x = (x_t, y_t, psi_t), u = (delta_t). The tractor is
/// the same in both kinematics.
struct TractorDynamics {
  static constexpr int kNx = 3, kNu = 1, kNp = 0;
  template <class T>
  static void rhs(const Eigen::Matrix<T, kNx, 1>& x, const Eigen::Matrix<T, kNu, 1>& u,
                  const Eigen::Matrix<double, kNp, 1>& /*p*/, const ModelParameters& m,
                  Eigen::Matrix<T, kNx, 1>& xdot) {
    using std::cos;
    using std::sin;
    const double mu_v = m.slip.mu * m.speed_mps;
    xdot(0) = mu_v * cos(x(2));
    xdot(1) = mu_v * sin(x(2));
    xdot(2) = detail::yaw_rate_of_tractor<T, double, T>(mu_v, m.slip.kappa, u(0), m.geometry);
  }
};

/// Decentralized trailer (f2 of eq. 20 with the coupling dropped, eq. 12): x = (x_i, y_i,
/// psi_i), u = (delta_i), p = (psi_t): the tractor yaw estimate held constant over the horizon,
/// which is how beta = psi_t - psi_i enters without the tractor's states. With the steered
/// axle, the hitch then moves at mu v e(psi_t) (w_t = 0).
template <PredictionKinematics K>
struct DecoupledTrailerDynamicsT {
  static constexpr int kNx = 3, kNu = 1, kNp = 1;
  template <class T>
  static void rhs(const Eigen::Matrix<T, kNx, 1>& x, const Eigen::Matrix<T, kNu, 1>& u,
                  const Eigen::Matrix<double, kNp, 1>& p, const ModelParameters& m,
                  Eigen::Matrix<T, kNx, 1>& xdot) {
    const double mu_v = m.slip.mu * m.speed_mps;
    const T psi_t(p(0));
    const T zero(0.0);
    const T s = m.slip.eta * u(0);
    xdot(2) = detail::yaw_rate_of_trailer<K, T, double>(psi_t - x(2), s, mu_v, zero, m.geometry);
    detail::trailer_point_velocity<K, T, double>(psi_t, x(2), mu_v, zero, xdot(2), m.geometry,
                                                 xdot(0), xdot(1));
  }
};

/// Cooperative distributed tractor agent (cDiNMPC, eq. 29): both subsystems predicted with the
/// full model; decision u = (delta_t); p = (delta_i*), the trailer's plan from the last sample.
template <PredictionKinematics K>
struct CooperativeDynamicsT {
  static constexpr int kNx = 6, kNu = 1, kNp = 1;
  template <class T>
  static void rhs(const Eigen::Matrix<T, kNx, 1>& x, const Eigen::Matrix<T, kNu, 1>& u,
                  const Eigen::Matrix<double, kNp, 1>& p, const ModelParameters& m,
                  Eigen::Matrix<T, kNx, 1>& xdot) {
    detail::chain_rhs<K, T, T, double>(x, u(0), T(p(0)), m.slip.mu, m.slip.kappa, m.slip.eta,
                                       m.geometry, m.speed_mps, xdot);
  }
};

/// Independent distributed trailer agent (iDiNMPC, eq. 31): x = (x_i, y_i, psi_i, psi_t),
/// u = (delta_i), p = (delta_t*), the tractor's plan from the last sample. The tractor yaw is
/// carried as a state, driven by delta_t*, because the coupled trailer yaw rate needs beta
/// along the horizon; the tractor's position is not needed and not predicted.
template <PredictionKinematics K>
struct IndependentTrailerDynamicsT {
  static constexpr int kNx = 4, kNu = 1, kNp = 1;
  template <class T>
  static void rhs(const Eigen::Matrix<T, kNx, 1>& x, const Eigen::Matrix<T, kNu, 1>& u,
                  const Eigen::Matrix<double, kNp, 1>& p, const ModelParameters& m,
                  Eigen::Matrix<T, kNx, 1>& xdot) {
    const double mu_v = m.slip.mu * m.speed_mps;
    const T w_t(
        detail::yaw_rate_of_tractor<double, double, double>(mu_v, m.slip.kappa, p(0), m.geometry));
    const T s = m.slip.eta * u(0);
    xdot(2) = detail::yaw_rate_of_trailer<K, T, double>(x(3) - x(2), s, mu_v, w_t, m.geometry);
    detail::trailer_point_velocity<K, T, double>(x(3), x(2), mu_v, w_t, xdot(2), m.geometry,
                                                 xdot(0), xdot(1));
    xdot(3) = w_t;
  }
};

/// The paper's eq. (1) agents.
using FullDynamics = FullDynamicsT<PredictionKinematics::kPaper>;
using DecoupledTrailerDynamics = DecoupledTrailerDynamicsT<PredictionKinematics::kPaper>;
using CooperativeDynamics = CooperativeDynamicsT<PredictionKinematics::kPaper>;
using IndependentTrailerDynamics = IndependentTrailerDynamicsT<PredictionKinematics::kPaper>;
/// The steered-axle chain agents (the default on the vehicle).
using SteeredFullDynamics = FullDynamicsT<PredictionKinematics::kSteeredAxle>;
using SteeredDecoupledTrailerDynamics =
    DecoupledTrailerDynamicsT<PredictionKinematics::kSteeredAxle>;
using SteeredCooperativeDynamics = CooperativeDynamicsT<PredictionKinematics::kSteeredAxle>;
using SteeredIndependentTrailerDynamics =
    IndependentTrailerDynamicsT<PredictionKinematics::kSteeredAxle>;

}  // namespace hitch::control

#pragma once
/// \file
/// The estimator's kinematic model, with the slip parameters as variables instead of constants.
/// It is the controllers' model (model/tractor_trailer_model.hpp, detail::chain_rhs) in the
/// same kinematics (PredictionKinematics; MheOptions::model): by default the steered-axle
/// chain, which is the plant's kExactChain (sim/plant.hpp, derived in docs/plant-model.md):
///
///     P_t'   = mu v e(psi_t),                 psi_t' = w_t = mu v tan(kappa delta_t) / L_t
///     psi_i' = [mu v sin(beta + s) - L_d w_t cos(beta + s)] / (L_i cos s),   s = eta delta_i
///     P_i'   = mu v e(psi_t) - L_d w_t n(psi_t) - L_i psi_i' n(psi_i)
///
/// with e(a) = (cos a, sin a), n(a) = (-sin a, cos a), beta = psi_t - psi_i. Why not eq. (1)
/// against a steered trailer: its axle rolls along psi_i - s, while eq. (1) moves the trailer
/// point along psi_i. An estimator on eq. (1) explains the trailer's GNSS track with psi_i + s
/// instead of the body yaw psi_i, and in closed loop that bias drives the trailer steering into
/// its limit (measured: trailer yaw error 9.7 deg mean, eta pinned at its 0.5 bound, trailer
/// errors 0.25 m on straights). Without bumps this is exactly plant_state_derivative(
/// kExactChain, ...) (tested). mu, kappa, eta and the state are scalars of type T (double or
/// Eigen::AutoDiffScalar); the steering angles are data.
///
/// SlipAsInputDynamics wraps it in the Dyn interface of model/rk4.hpp with the roles swapped:
/// the "decision input" is (mu, kappa, eta), the "stage parameter" is the measured steering
/// (delta_t, delta_i). Rk4<SlipAsInputDynamics>::step_with_jacobians then gives the discrete
/// x+ = F(x, delta, p), A = dF/dx and B = dF/dp (p = (mu, kappa, eta)) by forward AD.

#include <Eigen/Core>
#include <cmath>

#include "hitch/control/model/tractor_trailer_model.hpp"
#include "hitch/control/types.hpp"

namespace hitch::control {

/// Right-hand side of the steered-axle chain (model/tractor_trailer_model.hpp) with slip
/// variables of type T. `steer_rad` = (delta_t, delta_i), rad; lengths from `geometry` in m,
/// `speed_mps` = v in m/s; xdot in m/s and rad/s. x_i, y_i of `x` are not read (the trailer
/// point's velocity follows from the yaws).
template <class T>
void slip_model_rhs(const Eigen::Matrix<T, kStateDim, 1>& x, const Input& steer_rad, const T& mu,
                    const T& kappa, const T& eta, const VehicleGeometry& geometry, double speed_mps,
                    Eigen::Matrix<T, kStateDim, 1>& xdot) {
  detail::chain_rhs<PredictionKinematics::kSteeredAxle, T, double, T>(
      x, steer_rad(kDeltaT), steer_rad(kDeltaI), mu, kappa, eta, geometry, speed_mps, xdot);
}

/// The paper's eq. (1) (FullDynamics) with slip variables of type T: for a plant that follows
/// eq. (1) itself (the `ideal` scenario). x_i, y_i move along psi_i. For equal numbers exactly
/// FullDynamics::rhs (tested).
template <class T>
void slip_paper_model_rhs(const Eigen::Matrix<T, kStateDim, 1>& x, const Input& steer_rad,
                          const T& mu, const T& kappa, const T& eta,
                          const VehicleGeometry& geometry, double speed_mps,
                          Eigen::Matrix<T, kStateDim, 1>& xdot) {
  detail::chain_rhs<PredictionKinematics::kPaper, T, double, T>(
      x, steer_rad(kDeltaT), steer_rad(kDeltaI), mu, kappa, eta, geometry, speed_mps, xdot);
}

/// Dyn interface for model/rk4.hpp: x = the six states, u = (mu, kappa, eta) (differentiated),
/// p = (delta_t, delta_i) in rad (held over the step). ModelParameters::slip is not read.
/// kExactChain picks slip_model_rhs, else slip_paper_model_rhs.
template <bool kExactChain>
struct SlipAsInput {
  static constexpr int kNx = kStateDim, kNu = 3, kNp = kInputDim;
  template <class T>
  static void rhs(const Eigen::Matrix<T, kNx, 1>& x, const Eigen::Matrix<T, kNu, 1>& u,
                  const Eigen::Matrix<double, kNp, 1>& p, const ModelParameters& m,
                  Eigen::Matrix<T, kNx, 1>& xdot) {
    if constexpr (kExactChain) {
      slip_model_rhs<T>(x, p, u(0), u(1), u(2), m.geometry, m.speed_mps, xdot);
    } else {
      slip_paper_model_rhs<T>(x, p, u(0), u(1), u(2), m.geometry, m.speed_mps, xdot);
    }
  }
};
using SlipAsInputDynamics = SlipAsInput<true>;        ///< The exact chain (the default).
using SlipAsInputPaperDynamics = SlipAsInput<false>;  ///< Eq. (1).

}  // namespace hitch::control

#pragma once
/// \file
/// The estimator's kinematic model, with the slip parameters as variables instead of constants
/// (SPEC 5). It is the geometrically exact tractor-hitch-trailer chain of the plant (sim/plant.hpp
/// kExactChain, derived in docs/plant-model.md), not the controllers' eq. (1):
///
///     P_t'   = mu v e(psi_t),                 psi_t' = w_t = mu v tan(kappa delta_t) / L_t
///     psi_i' = [mu v sin(beta + s) - L_d w_t cos(beta + s)] / (L_i cos s),   s = eta delta_i
///     P_i'   = mu v e(psi_t) - L_d w_t n(psi_t) - L_i psi_i' n(psi_i)
///
/// with e(a) = (cos a, sin a), n(a) = (-sin a, cos a), beta = psi_t - psi_i. Why not eq. (1):
/// a steered trailer axle rolls along psi_i - s, while eq. (1) moves the trailer point along
/// psi_i. An estimator on eq. (1) explains the trailer's GNSS track with psi_i + s instead of
/// the body yaw psi_i, and in closed loop that bias drives the trailer steering into its
/// limit (measured: trailer yaw error 9.7 deg mean, eta pinned at its 0.5 bound, trailer
/// errors 0.25 m on straights). The controllers keep the paper's eq. (1) as their prediction
/// model; they need the body yaws, which this model estimates. Without bumps this is exactly
/// plant_state_derivative(kExactChain, ...) (tested). mu, kappa, eta and the state are scalars of
/// type T (double or Eigen::AutoDiffScalar); the steering angles are data.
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

namespace detail {
/// Tractor yaw rate w_t = mu v tan(kappa delta_t) / L_t (eq. 1) with mu v and kappa of type T.
template <class T>
T slip_tractor_yaw_rate(const T& mu_v, const T& kappa, double delta_t_rad,
                        const VehicleGeometry& geometry) {
  using std::tan;
  return mu_v * tan(kappa * delta_t_rad) / geometry.tractor_wheelbase_m;
}
}  // namespace detail

/// Right-hand side of the exact chain with slip variables of type T. `steer_rad` =
/// (delta_t, delta_i), rad; lengths from `geometry` in m, `speed_mps` = v in m/s; xdot in m/s
/// and rad/s. x_i, y_i of `x` are not read (the trailer point's velocity follows from the yaws).
template <class T>
void slip_model_rhs(const Eigen::Matrix<T, kStateDim, 1>& x, const Input& steer_rad, const T& mu,
                    const T& kappa, const T& eta, const VehicleGeometry& geometry, double speed_mps,
                    Eigen::Matrix<T, kStateDim, 1>& xdot) {
  using std::cos;
  using std::sin;
  const T mu_v = mu * speed_mps;
  const T tractor_rate = detail::slip_tractor_yaw_rate(mu_v, kappa, steer_rad(kDeltaT), geometry);
  const T s = eta * steer_rad(kDeltaI);
  const T angle = s + (x(kPsiT) - x(kPsiI));
  const T trailer_rate = (mu_v * sin(angle) - geometry.hitch_offset_m * tractor_rate * cos(angle)) /
                         (geometry.trailer_drawbar_m * cos(s));
  const T ct = cos(x(kPsiT)), st = sin(x(kPsiT));
  const T ci = cos(x(kPsiI)), si = sin(x(kPsiI));
  xdot(kXt) = mu_v * ct;
  xdot(kYt) = mu_v * st;
  xdot(kPsiT) = tractor_rate;
  // P_i' = v_Pt - L_d w_t n(psi_t) - L_i psi_i' n(psi_i), n(a) = (-sin a, cos a).
  xdot(kXi) = mu_v * ct + geometry.hitch_offset_m * tractor_rate * st +
              geometry.trailer_drawbar_m * trailer_rate * si;
  xdot(kYi) = mu_v * st - geometry.hitch_offset_m * tractor_rate * ct -
              geometry.trailer_drawbar_m * trailer_rate * ci;
  xdot(kPsiI) = trailer_rate;
}

/// The controllers' eq. (1) (FullDynamics) with slip variables of type T: for a plant that
/// follows eq. (1) itself (the `ideal` scenario, MheModel::kPaperModel). x_i, y_i move along
/// psi_i. For equal numbers exactly FullDynamics::rhs (tested).
template <class T>
void slip_paper_model_rhs(const Eigen::Matrix<T, kStateDim, 1>& x, const Input& steer_rad,
                          const T& mu, const T& kappa, const T& eta,
                          const VehicleGeometry& geometry, double speed_mps,
                          Eigen::Matrix<T, kStateDim, 1>& xdot) {
  using std::cos;
  using std::sin;
  const T mu_v = mu * speed_mps;
  const T tractor_rate = detail::slip_tractor_yaw_rate(mu_v, kappa, steer_rad(kDeltaT), geometry);
  const T angle = eta * steer_rad(kDeltaI) + (x(kPsiT) - x(kPsiI));
  xdot(kXt) = mu_v * cos(x(kPsiT));
  xdot(kYt) = mu_v * sin(x(kPsiT));
  xdot(kPsiT) = tractor_rate;
  xdot(kXi) = mu_v * cos(x(kPsiI));
  xdot(kYi) = mu_v * sin(x(kPsiI));
  xdot(kPsiI) = mu_v * sin(angle) / geometry.trailer_drawbar_m -
                tractor_rate * cos(angle) * (geometry.hitch_offset_m / geometry.trailer_drawbar_m);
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

#pragma once
/// \file
/// Continuous-time prediction models of the tractor-trailer (paper, eq. 1, 12 and 20), written
/// once as scalar templates so that the same code gives values (double) and derivatives
/// (Eigen::AutoDiffScalar) for the integrator in rk4.hpp.
///
/// Full model, state x = (x_t, y_t, psi_t, x_i, y_i, psi_i), input u = (delta_t, delta_i):
///
///     x_t'   = mu v cos(psi_t)              x_i' = mu v cos(psi_i)
///     y_t'   = mu v sin(psi_t)              y_i' = mu v sin(psi_i)
///     psi_t' = mu v tan(kappa delta_t) / L_t
///     psi_i' = (mu v / L_i) sin(eta delta_i + beta)
///              - (L_d / L_i) (mu v / L_t) tan(kappa delta_t) cos(eta delta_i + beta)
///
/// with beta = psi_t - psi_i (SPEC 1). Sign of the coupling term: eq. (1) prints "+", the
/// interaction term g2 of eq. (20) prints "-". We use "-": the hitch point sits L_d behind the
/// rear axle, so when the tractor yaws left (psi_t' > 0) the hitch swings right, with velocity
/// -L_d psi_t' n(psi_t); its component normal to the trailer, divided by L_i, is the term above
/// (derivation in docs/plant-model.md). Positive delta_i turns the trailer counter-clockwise.
///
/// The five agent models of the three NMPC structures are below. Each is a struct with the
/// compile-time sizes kNx (states), kNu (decision inputs), kNp (per-stage parameters: inputs of
/// the other agent or quantities held constant) and a templated rhs().

#include <Eigen/Core>
#include <cmath>

#include "hitch/control/types.hpp"

namespace hitch::control {

/// Everything the prediction model needs besides state and input.
struct ModelParameters {
  VehicleGeometry geometry;
  double speed_mps = 1.0;  ///< Commanded longitudinal speed v (fixed during a run).
  SlipParameters slip;     ///< Current estimate of mu, kappa, eta.
};

namespace detail {
/// Tractor yaw rate psi_t' = mu v tan(kappa delta_t) / L_t, eq. (1).
template <class T>
T tractor_yaw_rate(const T& delta_t, const ModelParameters& m) {
  using std::tan;
  return m.slip.mu * m.speed_mps * tan(m.slip.kappa * delta_t) / m.geometry.tractor_wheelbase_m;
}
/// Trailer yaw rate of eq. (1) with the "-" coupling sign; `coupled = false` drops the
/// interaction term as the decentralized trailer model does, eq. (12).
template <class T>
T trailer_yaw_rate(const T& psi_t, const T& psi_i, const T& delta_t, const T& delta_i,
                   const ModelParameters& m, bool coupled) {
  using std::cos;
  using std::sin;
  const T angle = m.slip.eta * delta_i + (psi_t - psi_i);
  const double mu_v = m.slip.mu * m.speed_mps;
  T rate = (mu_v / m.geometry.trailer_drawbar_m) * sin(angle);
  if (coupled) {
    rate -= (m.geometry.hitch_offset_m / m.geometry.trailer_drawbar_m) *
            tractor_yaw_rate(delta_t, m) * cos(angle);
  }
  return rate;
}
}  // namespace detail

/// Centralized model: eq. (1), 6 states, inputs (delta_t, delta_i), no stage parameters.
struct FullDynamics {
  static constexpr int kNx = 6, kNu = 2, kNp = 0;
  template <class T>
  static void rhs(const Eigen::Matrix<T, kNx, 1>& x, const Eigen::Matrix<T, kNu, 1>& u,
                  const Eigen::Matrix<double, kNp, 1>& /*p*/, const ModelParameters& m,
                  Eigen::Matrix<T, kNx, 1>& xdot) {
    using std::cos;
    using std::sin;
    const double mu_v = m.slip.mu * m.speed_mps;
    xdot(kXt) = mu_v * cos(x(kPsiT));
    xdot(kYt) = mu_v * sin(x(kPsiT));
    xdot(kPsiT) = detail::tractor_yaw_rate(u(kDeltaT), m);
    xdot(kXi) = mu_v * cos(x(kPsiI));
    xdot(kYi) = mu_v * sin(x(kPsiI));
    xdot(kPsiI) = detail::trailer_yaw_rate(x(kPsiT), x(kPsiI), u(kDeltaT), u(kDeltaI), m, true);
  }
};

/// Decentralized tractor (f1 of eq. 20): x = (x_t, y_t, psi_t), u = (delta_t).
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
    xdot(2) = detail::tractor_yaw_rate(u(0), m);
  }
};

/// Decentralized trailer (f2 of eq. 20, coupling dropped, eq. 12): x = (x_i, y_i, psi_i),
/// u = (delta_i), p = (psi_t): the tractor yaw estimate held constant over the horizon, which
/// is how beta = psi_t - psi_i enters without the tractor's states (SPEC 4).
struct DecoupledTrailerDynamics {
  static constexpr int kNx = 3, kNu = 1, kNp = 1;
  template <class T>
  static void rhs(const Eigen::Matrix<T, kNx, 1>& x, const Eigen::Matrix<T, kNu, 1>& u,
                  const Eigen::Matrix<double, kNp, 1>& p, const ModelParameters& m,
                  Eigen::Matrix<T, kNx, 1>& xdot) {
    using std::cos;
    using std::sin;
    const double mu_v = m.slip.mu * m.speed_mps;
    xdot(0) = mu_v * cos(x(2));
    xdot(1) = mu_v * sin(x(2));
    xdot(2) = detail::trailer_yaw_rate(T(p(0)), x(2), T(0.0), u(0), m, false);
  }
};

/// Cooperative distributed tractor agent (cDiNMPC, eq. 29): both subsystems predicted with the
/// full model; decision u = (delta_t); p = (delta_i*), the trailer's plan from the last sample.
struct CooperativeDynamics {
  static constexpr int kNx = 6, kNu = 1, kNp = 1;
  template <class T>
  static void rhs(const Eigen::Matrix<T, kNx, 1>& x, const Eigen::Matrix<T, kNu, 1>& u,
                  const Eigen::Matrix<double, kNp, 1>& p, const ModelParameters& m,
                  Eigen::Matrix<T, kNx, 1>& xdot) {
    const Eigen::Matrix<T, 2, 1> full_u(u(0), T(p(0)));
    FullDynamics::rhs<T>(x, full_u, Eigen::Matrix<double, 0, 1>(), m, xdot);
  }
};

/// Independent distributed trailer agent (iDiNMPC, eq. 31): x = (x_i, y_i, psi_i, psi_t),
/// u = (delta_i), p = (delta_t*), the tractor's plan from the last sample. The tractor yaw is
/// carried as a state, driven by delta_t*, because the coupled trailer yaw rate needs beta
/// along the horizon; the tractor's position is not needed and not predicted.
struct IndependentTrailerDynamics {
  static constexpr int kNx = 4, kNu = 1, kNp = 1;
  template <class T>
  static void rhs(const Eigen::Matrix<T, kNx, 1>& x, const Eigen::Matrix<T, kNu, 1>& u,
                  const Eigen::Matrix<double, kNp, 1>& p, const ModelParameters& m,
                  Eigen::Matrix<T, kNx, 1>& xdot) {
    using std::cos;
    using std::sin;
    const double mu_v = m.slip.mu * m.speed_mps;
    const T delta_t(p(0));
    xdot(0) = mu_v * cos(x(2));
    xdot(1) = mu_v * sin(x(2));
    xdot(2) = detail::trailer_yaw_rate(x(3), x(2), delta_t, u(0), m, true);
    xdot(3) = detail::tractor_yaw_rate(delta_t, m);
  }
};

}  // namespace hitch::control

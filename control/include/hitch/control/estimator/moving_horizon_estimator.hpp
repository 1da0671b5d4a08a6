#pragma once
/// \file
/// Nonlinear moving horizon estimator (NMHE) of the six states and the slip parameters (mu, kappa,
/// eta) from the two GNSS positions and the measured steering angles; yaws are not measured.
/// Formulation after Rao, Rawlings & Mayne (2003, "Constrained state estimation for nonlinear
/// discrete-time systems", IEEE TAC 48(2)) with the real-time Gauss-Newton iteration and
/// arrival-cost update of Kuehl, Diehl, Kraus, Schloeder & Bock (2011, "A real-time algorithm for
/// moving horizon state and parameter estimation", Comput. Chem. Eng. 35(1)).
///
/// Window of L <= N + 1 nodes t_0 .. t_{L-1} (t_{L-1} the newest measurement). Node "state"
/// s_k = (x_k, p_k), p_k = (mu, kappa, eta)_k. Decision variables (n = 9 + 5 (L - 1)):
///
///     z = (x_0, p_0, [w_0, p_1], [w_1, p_2], ..., [w_{L-2}, p_{L-1}])
///
/// Dynamics (eliminated: single shooting, x_k are functions of z), one RK4 step per sample:
///
///     x_{k+1} = F(x_k, u_k, p_{k+1}) + E w_k,   E = [e_psi_t, e_psi_i] (6 x 2)
///
/// p_{k+1} is the slip acting on the interval that ends at node k+1, so the newest node's
/// p_{L-1} is fitted to the newest data; w_k is a yaw-rate noise on both yaws (positions follow
/// from yaw and mu exactly in eq. 1). u_k from the measured steering (MheSteerHold). Cost:
///
///     V(z) = 1/2 sum_{k=0}^{L-1} ( |P_t,k - (x_t, y_t)_k|^2 / s_t^2
///                                + |P_i,k - (x_i, y_i)_k|^2 / s_i^2 )        (valid GNSS)
///          + 1/2 sum_{k=1}^{L-1} sum_j (p_k - p_{k-1})_j^2 / s_p,j^2        (random walk)
///          + 1/2 sum_{k=0}^{L-2} |w_k|^2 / s_w^2                            (yaw noise)
///          + 1/2 (s_0 - s_bar)^T P (s_0 - s_bar)                            (arrival cost)
///     s.t. slip_min <= p_k <= slip_max (all k)
///
/// Every bound is a box on z, so the Gauss-Newton QP in the step dz,
///     min 1/2 dz^T J^T J dz + (J^T r)^T dz,  slip_min - p <= dp <= slip_max - p,
/// is a BoxQp (J, r: Jacobian and residuals of the weighted least squares above).
///
/// Real-time iteration (Kuehl et al. 2011, sec. 3): prepare() shifts the window, updates the
/// arrival cost, simulates, linearises, builds and factorises J^T J (independent of the new
/// measurement: the newest node's GNSS weight enters H, its residual does not) and the
/// gradient of everything but the newest residual. feedback() stores the measurement,
/// re-simulates the newest node with the final steering, adds the newest residual's gradient,
/// solves the QP and takes the step.
///
/// Arrival cost (EKF-style, Kuehl et al. 2011 sec. 3.3; Rao et al. 2003 sec. IV): when node 0
/// is dropped, its prior (s_bar, P) is updated with its GNSS (linear: I0 = P + C^T R^-1 C,
/// m0 = I0^-1 (P s_bar + C^T R^-1 y_0)) and propagated with the chain linearised at the
/// current window estimate (x_0, p_1):
///     s_bar+ = (F + A (m0_x - x_0) + B (m0_p - p_1),  m0_p)
///     S+ = Phi I0^-1 Phi^T + Gamma Q Gamma^T + S_min,   P+ = S+^-1,
///     Phi = [A B; 0 I], Gamma = [E B; 0 I], Q = diag(s_w^2 I_2, s_p^2)
/// A = dF/dx, B = dF/dp. S_min = diag((1 mm)^2, (1 mm)^2, (1e-4 rad)^2, ..., (1e-4)^2 (slip))
/// bounds P from above; S+ is positive definite, so P+ is. Non-finite or indefinite results
/// restore the reset() weight around the current estimate. s_bar's slip part is clamped to
/// the bounds.
///
/// Before the window is full the estimator runs on the shorter window (L = 1, 2, ...): node 0
/// keeps the reset() prior, nothing is dropped. The estimate refers to the time of the newest
/// measurement (predict it to "now" for the controller).
///
/// Real-time rules (kRti): all storage sized in the constructor; prepare(), feedback(),
/// update() neither allocate, throw, lock, nor read clocks (timing via the injected Clock).
/// kIpopt allocates inside Ipopt and holds the process-wide Ipopt mutex; it is the converged
/// reference (RTI iterated to convergence matches it to 1e-6, tests), not a real-time path.
/// Note its interior point stops with active slip bounds up to a few 1e-5 inside them.
///
/// Model validity: eq. (1) moves the trailer axle along psi_i. The exact-chain plant moves a
/// steered trailer axle along psi_i - eta delta_i, which eq. (1) cannot represent: against it
/// eta runs into its bound and yaw errors reach several degrees. Constant steering-sensor
/// biases are not modelled either (they bias kappa and eta).

#include <Eigen/Core>
#include <memory>

#include "hitch/control/controllers/clock.hpp"
#include "hitch/control/estimator/mhe_options.hpp"
#include "hitch/control/model/tractor_trailer_model.hpp"
#include "hitch/control/solvers/solve_status.hpp"
#include "hitch/control/types.hpp"

namespace hitch::control {

/// One sample of the sensors the estimator uses (positions in the local frame, m).
struct MheMeasurement {
  Eigen::Vector2d tractor_position_m = Eigen::Vector2d::Zero();  ///< GNSS at P_t, m.
  Eigen::Vector2d trailer_position_m = Eigen::Vector2d::Zero();  ///< GNSS at P_i, m.
  Input steer_rad = Input::Zero();  ///< Measured (delta_t, delta_i), rad.
};

/// The estimate at the newest node of the window.
struct MheEstimate {
  State state = State::Zero();  ///< (x_t, y_t, psi_t, x_i, y_i, psi_i), m and rad.
  SlipParameters slip;          ///< (mu, kappa, eta), always within [slip_min, slip_max].
  /// kConverged: the QP (kRti, 1 GN iteration) or the GN loop / Ipopt converged.
  /// kAcceptable: gn_iterations > 1 reached without meeting gn_step_tolerance (the iterate is
  /// still an improved estimate). kInvalidInput: non-finite measurement (GNSS of this node is
  /// ignored, a non-finite steering angle is replaced by the previous one). Other failures:
  /// the QP's / Ipopt's status. On anything but kConverged/kAcceptable the estimate is the
  /// previous one propagated by the model.
  SolveStatus status = SolveStatus::kNotRun;
  int iterations = 0;          ///< GN iterations (kRti) or Ipopt iterations of this sample.
  int window_nodes = 0;        ///< L, nodes in the window (N + 1 when full).
  double preparation_s = 0.0;  ///< Duration of the last prepare(), s (0 without a clock).
  double feedback_s = 0.0;     ///< Duration of the last feedback(), s (0 without a clock).
  /// True once the window is full (N + 1 measurements since reset()) and status succeeded.
  bool ready = false;
};

class MovingHorizonEstimator {
 public:
  /// `nominal`: geometry and speed v (its slip is not read). Validates `options`
  /// (std::invalid_argument naming the field) and `nominal` (lengths, speed > 0), allocates all
  /// storage and resets to the nominal geometry's straight pose at the origin, slip 1.
  MovingHorizonEstimator(const ModelParameters& nominal, const MheOptions& options);
  ~MovingHorizonEstimator();
  MovingHorizonEstimator(const MovingHorizonEstimator&) = delete;
  MovingHorizonEstimator& operator=(const MovingHorizonEstimator&) = delete;

  /// Empties the window. The next measurement is node 0 with the arrival cost centred at
  /// (prior_state, prior_slip) (yaw is not observable from one fix: give the planned start
  /// pose) with the prior_* sigmas of MheOptions. Slip is clamped to the bounds; non-finite
  /// entries are replaced by the nominal straight pose / slip 1.
  void reset(const State& prior_state, const SlipParameters& prior_slip) noexcept;

  /// Adds the node of the coming measurement (shifting out the oldest when full, with the
  /// arrival-cost update) and does all work that does not need the measurement.
  void prepare(const Clock* clock = nullptr) noexcept;
  /// Fits the window to the new measurement and returns the estimate at it. Calls prepare()
  /// first when it has not been called since the last feedback().
  const MheEstimate& feedback(const MheMeasurement& measurement,
                              const Clock* clock = nullptr) noexcept;
  /// prepare() then feedback().
  const MheEstimate& update(const MheMeasurement& measurement,
                            const Clock* clock = nullptr) noexcept;

  const MheEstimate& estimate() const noexcept;
  const MheOptions& options() const noexcept;
  /// Window cost V(z) of the current iterate, after feedback() (for tests and reports).
  double window_cost() const noexcept;
  /// State x_k and slip p_k at window node k (0 <= k < window_nodes; clamped otherwise).
  State window_state(int k) const noexcept;
  SlipParameters window_slip(int k) const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hitch::control

#pragma once
/// \file
/// Configuration of the moving horizon estimator (moving_horizon_estimator.hpp). Every sigma is a
/// standard deviation; the estimator's weights are their inverse squares.

#include <cstdint>

#include "hitch/control/model/tractor_trailer_model.hpp"
#include "hitch/control/solvers/box_qp.hpp"
#include "hitch/control/types.hpp"

namespace hitch::control {

/// Which solver minimises the window cost.
enum class MheSolverKind : std::uint8_t {
  /// Real-time iteration: gn_iterations Gauss-Newton steps per sample, each a dense box QP
  /// (BoxQp) on the condensed variables. Allocation-free, the on-vehicle path.
  kRti,
  /// Ipopt on the same NLP (same variables, cost and bounds, Gauss-Newton Hessian), solved to
  /// convergence every sample. The reference; allocates inside Ipopt.
  kIpopt,
};

/// How the steering angle over interval [t_k, t_k+1] is formed from the measured angles.
enum class MheSteerHold : std::uint8_t {
  /// u_k = (delta_k + delta_{k+1}) / 2: the mean of a continuously moving actuator angle, the
  /// right choice for first-order actuators. The newest interval's angle is extrapolated
  /// (1.5 delta_k - 0.5 delta_{k-1}) in prepare() and replaced by the mean in feedback().
  kTrapezoidal,
  /// u_k = delta_k: the angle measured at the start of the interval, held.
  kZeroOrder,
};

struct MheOptions {
  /// N: a full window spans N intervals, i.e. N + 1 measurement nodes t_{k-N} .. t_k. >= 2.
  int horizon_samples = 10;
  double sample_time_s = 0.1;          ///< dt between measurements (the control period), s; > 0.
  double tractor_gnss_sigma_m = 0.02;  ///< Per-axis GNSS noise at P_t, m; > 0.
  double trailer_gnss_sigma_m = 0.02;  ///< Per-axis GNSS noise at P_i, m; > 0.
  /// sigma_w: additive noise on psi_t and psi_i per sample (bumps, model error), rad; > 0.
  /// Default: wet-grass's yaw-rate bumps (0.01 rad/s, correlated over 0.5 s) integrated over
  /// dt = 0.1 s, rounded up.
  double yaw_noise_sigma_rad = 0.002;
  /// sigma_p: random walk of (mu, kappa, eta) per sample (dimensionless); each > 0. Default:
  /// wet-grass's true drift, 0.01 / sqrt(s) over 0.1 s = 0.0032. Smaller is smoother and
  /// slower (0.001 gives 1-2 % on a constant slip, the acceptance test uses 0.0005). Chosen on
  /// the wet-grass lap (docs/benchmarks.md, "Estimator"): of (sigma_w, sigma_p) in
  /// {0.0005, 0.001, 0.002} x {0.001, 0.003}, (0.002, 0.003) gave the smallest yaw errors
  /// (0.5 deg mean) and tracking errors.
  SlipParameters slip_walk_sigma{0.003, 0.003, 0.003};
  double slip_min = 0.5;  ///< Lower bound of mu, kappa, eta; > 0.
  double slip_max = 1.2;  ///< Upper bound; > slip_min.
  /// Arrival-cost weight at reset(): prior standard deviations of the start pose and slip.
  double prior_position_sigma_m = 0.5;           ///< > 0
  double prior_yaw_sigma_rad = deg_to_rad(5.0);  ///< > 0
  double prior_slip_sigma = 0.2;                 ///< > 0
  MheSteerHold steer_hold = MheSteerHold::kTrapezoidal;
  /// The kinematics the estimator assumes (estimator/slip_model.hpp): the steered-axle chain
  /// of the real vehicle, or eq. (1) for a plant that follows it (the `ideal` scenario). The
  /// runtime sets it to the controllers' choice, so that both predict with the same model.
  PredictionKinematics model = PredictionKinematics::kSteeredAxle;
  MheSolverKind solver = MheSolverKind::kRti;
  /// Gauss-Newton iterations per sample (RTI: 1). More re-linearise inside feedback(). >= 1.
  int gn_iterations = 1;
  /// With gn_iterations > 1: stop when max |step| <= this (units of the variables). >= 0.
  double gn_step_tolerance = 1e-10;
  BoxQpOptions qp;                 ///< The RTI's box-QP solver.
  int ipopt_max_iterations = 100;  ///< kIpopt: Ipopt `max_iter`; >= 1.
  double ipopt_tolerance = 1e-8;   ///< kIpopt: Ipopt `tol` (no NLP scaling); > 0.

  /// Throws std::invalid_argument naming the first bad field, e.g.
  /// "mhe.horizon_samples must be >= 2".
  void validate() const;
};

}  // namespace hitch::control

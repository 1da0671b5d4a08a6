#pragma once
/// \file
/// The OCP definitions of the five NMPC agents (paper, section III) from typed options.

#include <array>

#include "hitch/control/ocp/ocp_problem.hpp"
#include "hitch/control/types.hpp"

namespace hitch::control {

/// Horizon and discretisation shared by all agents (3 s horizon as in the paper: Ts = 0.1 s,
/// N = 30).
struct HorizonOptions {
  int horizon_steps = 30;       ///< N
  double dt_s = 0.1;            ///< Ts, also the control period.
  int integrator_substeps = 1;  ///< RK4 substeps per shooting interval.
  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// The vehicle model every agent predicts with: kinematics, geometry, speed and the actuators.
struct PredictionModelOptions {
  /// model/tractor_trailer_model.hpp: the steered-axle chain of a steered trailer, or the
  /// paper's eq. (1) for a vehicle (or a simulated plant) that follows it.
  PredictionKinematics kinematics = PredictionKinematics::kSteeredAxle;
  VehicleGeometry geometry;  ///< L_t, L_i, L_d, m; all > 0.
  double speed_mps = 1.0;    ///< Nominal forward speed v, m/s; > 0.
  /// Predict the steering actuators' first-order lag as states (model/actuator_lag.hpp); the
  /// decision inputs are then the commanded angles. false (the default): the command is taken
  /// as the actual angle. Measured on wet grass (docs/tuning.md): with the lag states the
  /// trailer's errors are about 10 % lower, at twice the solver's cost (eight states instead of
  /// six for the centralized agent) and larger command steps at a mode switch.
  bool actuator_lag = false;
  ActuatorLag lag;  ///< The actuators' time constants, s; > 0 (used with actuator_lag).
  /// Throws std::invalid_argument naming the field (prefix "model.").
  void validate() const;
  /// Geometry, speed and lag as the models' constant parameters (slip nominal).
  [[nodiscard]] ModelParameters parameters() const noexcept;
};

/// Weights of all agents, tuned for the steered-axle model on the wet-grass figure-8 (seeds
/// 1-10) and checked on a field pattern (docs/tuning.md has the tables: what was varied, over
/// which seeds). The paper's (eq. 11 for CeNMPC, eq. 22 for the subsystems; its S has a 7th
/// entry for a speed state) are paper_weights() below. Against the paper: the tractor's R is 5
/// instead of 10 (Q/R = 0.2, S = 10 Q); the trailer's Q/R is 3 instead of 0.1, i.e. its
/// position weighs 30 times more against its input. The paper had to keep the trailer weights
/// small because its CeNMPC oscillated otherwise; that came from eq. (1), whose trailer-input
/// gain has the wrong sign for a steered axle (model/tractor_trailer_model.hpp), and it does
/// not happen with the steered-axle model. Still larger trailer weights lower the trailer's
/// error a little more but move its actuator much more (three times these: 12 % lower error,
/// 56 % more steering motion). rho_2 = 0.01 makes the cooperative tractor weigh the trailer's
/// error as CeNMPC does (rho_2 Q_2 = the centralized trailer weights); measured, rho_2 from
/// 0.001 to 1 moves the mean errors by less than 1 mm with these weights.
struct NmpcWeights {
  std::array<double, 6> centralized_q{1, 1, 0, 0.03, 0.03, 0};
  std::array<double, 2> centralized_r{5, 0.01};
  std::array<double, 6> centralized_s{10, 10, 0, 0.3, 0.3, 0};
  std::array<double, 3> tractor_q{1, 1, 0};  ///< Q_1, on (x_t, y_t, psi_t)
  double tractor_r = 5.0;                    ///< R_1, on delta_t
  std::array<double, 3> tractor_s{10, 10, 0};
  std::array<double, 3> trailer_q{3, 3, 0};  ///< Q_2, on (x_i, y_i, psi_i)
  double trailer_r = 1.0;                    ///< R_2, on delta_i
  std::array<double, 3> trailer_s{30, 30, 0};
  double rho_tractor = 1.0;   ///< rho_1 of eq. (28)
  double rho_trailer = 0.01;  ///< rho_2 of eq. (28)
  /// Throws std::invalid_argument naming the field (NaN, negative, R not > 0, rho not > 0).
  void validate() const;
};

// Every agent predicts with model.kinematics, and with model.actuator_lag its actuators' lag
// states follow its kinematic states (model/actuator_lag.hpp; zero weight), the inputs being the
// commanded angles.

/// The paper's weights (eq. 11 and 22) with rho_1 = rho_2 = 1, for reproducing it.
NmpcWeights paper_weights() noexcept;

/// CeNMPC: FullDynamicsT<kinematics>, u = (delta_t, delta_i).
OcpDefinition make_centralized_ocp(const HorizonOptions& h, const PredictionModelOptions& model,
                                   const NmpcWeights& w, const SteeringLimits& limits);
/// DeNMPC tractor: TractorDynamics, x = (x_t, y_t, psi_t), u = delta_t.
OcpDefinition make_decentralized_tractor_ocp(const HorizonOptions& h,
                                             const PredictionModelOptions& model,
                                             const NmpcWeights& w, const SteeringLimits& limits);
/// DeNMPC trailer: DecoupledTrailerDynamicsT<kinematics>, x = (x_i, y_i, psi_i), u = delta_i, p =
/// psi_t.
OcpDefinition make_decentralized_trailer_ocp(const HorizonOptions& h,
                                             const PredictionModelOptions& model,
                                             const NmpcWeights& w, const SteeringLimits& limits);
/// cDiNMPC tractor (eq. 29): CooperativeDynamicsT<kinematics>, x = full state, u = delta_t, p =
/// delta_i*; cost rho_1 V_1 + rho_2 V_2 (V_2's input term is on delta_i*, a constant, and drops
/// out).
OcpDefinition make_distributed_tractor_ocp(const HorizonOptions& h,
                                           const PredictionModelOptions& model,
                                           const NmpcWeights& w, const SteeringLimits& limits);
/// iDiNMPC trailer (eq. 31): IndependentTrailerDynamicsT<kinematics>, x = (x_i, y_i, psi_i, psi_t),
/// u = delta_i, p = delta_t*; cost V_2 only (no weight on psi_t).
OcpDefinition make_distributed_trailer_ocp(const HorizonOptions& h,
                                           const PredictionModelOptions& model,
                                           const NmpcWeights& w, const SteeringLimits& limits);

}  // namespace hitch::control

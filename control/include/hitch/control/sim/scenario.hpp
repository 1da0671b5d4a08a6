#pragma once
/// \file
/// Configuration of the plant simulator: which kinematics the "real vehicle" follows, its steering
/// actuators, how the slip parameters drift, yaw-rate bumps, and sensor noise. Named, documented
/// scenarios (every number in docs/plant-model.md): `ideal`, `wet-grass`, `constant-slip`.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "hitch/control/ocp/agent_ocps.hpp"
#include "hitch/control/types.hpp"

namespace hitch::control {

/// Kinematics integrated by the plant (derivations in docs/plant-model.md).
enum class PlantKinematics : std::uint8_t {
  /// The prediction model itself: the paper's eq. (1) with the "-" coupling sign and
  /// beta = psi_t - psi_i; the trailer position is integrated on its own as
  /// x_i' = mu v cos(psi_i), y_i' = mu v sin(psi_i).
  kPredictionModel,
  /// The geometrically exact chain: hitch H = P_t - L_d e(psi_t), trailer axle
  /// P_i = H - L_i e(psi_i) at all times, and the steered trailer axle rolls without side slip:
  /// psi_i' = [mu v sin(beta + s) - L_d psi_t' cos(beta + s)] / (L_i cos s), s = eta delta_i.
  kExactChain,
};

/// One steering actuator: saturation, then a first-order lag with a rate limit,
///     delta' = clamp((clamp(cmd, -max, max) - delta) / tau, -rate, +rate).
struct ActuatorOptions {
  /// true: the angle equals the saturated command instantly (tau and rate are not used).
  bool ideal = false;
  double time_constant_s = 0.3;                ///< tau, s; > 0.
  double rate_limit_radps = deg_to_rad(30.0);  ///< Slew-rate limit, rad/s; > 0.
  double max_angle_rad = deg_to_rad(35.0);     ///< Saturation |delta| <= max, rad; in (0, pi/2).
};

/// Ornstein-Uhlenbeck drift of the three slip parameters (each independently),
///     dp = -(p - mean) / T dt + sigma dW,  clamped to [min, max] after every substep,
/// discretised exactly. Stationary standard deviation sigma * sqrt(T / 2).
struct SlipProcessOptions {
  SlipParameters mean;             ///< Long-run mean of (mu, kappa, eta); within [min, max].
  SlipParameters initial;          ///< Value at reset(); within [min, max].
  double reversion_time_s = 20.0;  ///< T, s; > 0.
  /// sigma, 1/sqrt(s); >= 0. 0 = the parameters stay at `initial` (no reversion either).
  double sigma_per_sqrt_s = 0.0;
  double min = 0.5;  ///< Lower clamp of every parameter; > 0.
  double max = 1.2;  ///< Upper clamp of every parameter; >= min.
};

/// Everything that defines a plant scenario. Angles in rad, lengths in m, times in s.
struct ScenarioOptions {
  std::string name;                                           ///< Scenario name, for reports.
  PlantKinematics kinematics = PlantKinematics::kExactChain;  ///< Plant kinematics.
  VehicleGeometry geometry;                                   ///< L_t, L_i, L_d, m; all > 0.
  double speed_mps = 1.0;  ///< Commanded longitudinal speed v, m/s; > 0 (forward).
  /// Tractor front-wheel actuator (delta_t).
  ActuatorOptions tractor_actuator{false, 0.3, deg_to_rad(30.0), deg_to_rad(35.0)};
  /// Trailer axle actuator (delta_i).
  ActuatorOptions trailer_actuator{false, 0.6, deg_to_rad(15.0), deg_to_rad(25.0)};
  SlipProcessOptions slip;  ///< Drift of mu, kappa, eta.
  /// Stationary standard deviation of each additive yaw-rate disturbance (tractor, trailer;
  /// independent Ornstein-Uhlenbeck processes starting at 0), rad/s; >= 0.
  double bump_yaw_rate_sigma_radps = 0.0;
  double bump_correlation_time_s = 0.5;  ///< Correlation time of the bumps, s; > 0.
  double gnss_sigma_m = 0.0;             ///< GNSS position noise per axis (both antennas), m.
  double yaw_sigma_rad = 0.0;            ///< Measured yaw noise (tractor and trailer), rad.
  double tractor_steer_bias_rad = 0.0;   ///< Constant bias of the measured delta_t, rad.
  double trailer_steer_bias_rad = 0.0;   ///< Constant bias of the measured delta_i, rad.
  double steer_noise_sigma_rad = 0.0;    ///< Noise of both steering-angle sensors, rad.
  double max_substep_s = 0.01;           ///< Longest integration substep, s; > 0.

  /// Throws std::invalid_argument naming the first bad field, e.g.
  /// "scenario.gnss_sigma_m must be finite and >= 0". Checks finiteness and signs, slip bounds,
  /// and that max_angle * slip.max < pi/2 for both actuators (tan and 1/cos stay finite).
  void validate() const;
};

/// The scenario called `name` (one of scenario_names()), with every number documented in
/// docs/plant-model.md. Throws std::invalid_argument("unknown scenario 'x' (known: ideal,
/// wet-grass, constant-slip)") for any other name.
ScenarioOptions scenario_by_name(std::string_view name);

/// The prediction model of a controller that knows this simulated vehicle: its kinematics (eq. 1
/// for kPredictionModel, the steered-axle chain for kExactChain), geometry and speed, and its
/// actuators' time constants (used if actuator_lag is turned on; it stays at its default, off).
/// What the offline commands predict with by default (the plant's slip, noise and bumps stay
/// unknown).
PredictionModelOptions prediction_model_for(const ScenarioOptions& scenario);

/// Names accepted by scenario_by_name(), in a fixed order: ideal, wet-grass, constant-slip.
std::vector<std::string> scenario_names();

}  // namespace hitch::control

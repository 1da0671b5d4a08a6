#pragma once
/// \file
/// The plant simulator: the "real vehicle" the NMPC controllers are tested against. Derivation and
/// every scenario number: docs/plant-model.md. Notation: e(a) = (cos a, sin a),
/// n(a) = (-sin a, cos a), beta = psi_t - psi_i, s = eta delta_i, b_t and b_i the bump yaw rates.
///
/// Tractor (both kinematics), rear-axle centre P_t:
///     P_t' = mu v e(psi_t),   psi_t' = mu v tan(kappa delta_t) / L_t + b_t
/// kPredictionModel (the paper's eq. 1, "-" coupling sign, trailer point integrated on its own):
///     P_i' = mu v e(psi_i)
///     psi_i' = [mu v sin(beta + s) - L_d w_t cos(beta + s)] / L_i + b_i,
///     w_t = mu v tan(kappa delta_t) / L_t   (the steering part of psi_t', bumps excluded)
/// kExactChain (hitch H = P_t - L_d e(psi_t), trailer axle P_i = H - L_i e(psi_i), trailer
/// wheels along w = psi_i - s rolling without side slip, v_Pi . n(w) = 0):
///     psi_i' = [mu v sin(beta + s) - L_d psi_t' cos(beta + s)] / (L_i cos s) + b_i
///     (psi_t' including b_t; without bumps: eq. 1's trailer yaw rate divided by cos s), and
///     P_i'   = mu v e(psi_t) - L_d psi_t' n(psi_t) - L_i psi_i' n(psi_i)
/// Yaw angles are continuous (never wrapped).

#include <Eigen/Core>
#include <cstdint>

#include "hitch/control/sim/random.hpp"
#include "hitch/control/sim/scenario.hpp"
#include "hitch/control/types.hpp"

namespace hitch::control {

/// Hitch point H = P_t - L_d e(psi_t), m. `tractor_m` is the tractor rear-axle centre.
Eigen::Vector2d hitch_position_m(const VehicleGeometry& geometry, const Eigen::Vector2d& tractor_m,
                                 double tractor_yaw_rad) noexcept;

/// Geometric trailer axle centre P_i = P_t - L_d e(psi_t) - L_i e(psi_i), m.
Eigen::Vector2d trailer_axle_position_m(const VehicleGeometry& geometry,
                                        const Eigen::Vector2d& tractor_m, double tractor_yaw_rad,
                                        double trailer_yaw_rad) noexcept;

/// Time derivative of the six-state x = (x_t, y_t, psi_t, x_i, y_i, psi_i) (m/s, rad/s) under
/// the plant kinematics in the file comment, at actual steering angles `steer_rad`, slip `slip`
/// and bump yaw rates `bump_yaw_rate_radps` = (b_t, b_i) in rad/s. For kExactChain the trailer
/// rows are the velocity of the geometric trailer point (x_i, y_i of `x` are not read).
/// Allocation-free.
State plant_state_derivative(PlantKinematics kinematics, const VehicleGeometry& geometry,
                             double speed_mps, const State& x, const Input& steer_rad,
                             const SlipParameters& slip,
                             const Eigen::Vector2d& bump_yaw_rate_radps) noexcept;

/// Full state of the simulated vehicle.
struct PlantState {
  /// (x_t, y_t, psi_t, x_i, y_i, psi_i), m and rad. In kExactChain the trailer position is
  /// always the geometric one, trailer_axle_position_m(...).
  State x = State::Zero();
  Input steer_rad = Input::Zero();  ///< Actual actuator angles (delta_t, delta_i), rad.
  SlipParameters slip;              ///< Current true mu, kappa, eta.
  /// Current bump yaw-rate disturbances (tractor b_t, trailer b_i), rad/s.
  Eigen::Vector2d bump_yaw_rate_radps = Eigen::Vector2d::Zero();
  double time_s = 0.0;  ///< Simulated time since reset(), s.
};

/// What the sensors report at one instant.
struct PlantMeasurement {
  double time_s = 0.0;                                           ///< Time of the sample, s.
  Eigen::Vector2d tractor_position_m = Eigen::Vector2d::Zero();  ///< GNSS at P_t, m.
  Eigen::Vector2d trailer_position_m = Eigen::Vector2d::Zero();  ///< GNSS at P_i, m.
  double tractor_yaw_rad = 0.0;     ///< psi_t + noise, rad (continuous, not wrapped).
  double trailer_yaw_rad = 0.0;     ///< psi_i + noise, rad (continuous, not wrapped).
  Input steer_rad = Input::Zero();  ///< Actual angles + constant bias + noise, rad.
};

/// Simulated tractor-trailer. Deterministic given (scenario, seed): two xoshiro256** streams
/// are derived from the seed, one for the process (slip drift, bumps) and one for the sensors,
/// so the vehicle's motion does not depend on how often measure() is called.
/// step() and measure() do not allocate, throw, lock or do I/O.
class PlantSimulator {
 public:
  /// Validates `scenario` (std::invalid_argument on bad values, see ScenarioOptions::validate)
  /// and resets to the origin: tractor at (0, 0) heading east, trailer aligned behind it.
  PlantSimulator(const ScenarioOptions& scenario, std::uint64_t seed);

  /// Places the tractor rear-axle centre at `tractor` (m, rad) with trailer heading
  /// `trailer_yaw_rad`; the trailer position follows from the geometry (also for
  /// kPredictionModel, so both start consistent). Steering at 0, slip at the scenario's
  /// initial value, bumps at 0, time 0. Resets both random streams to the seed.
  void reset(const Pose2& tractor, double trailer_yaw_rad) noexcept;

  /// Advances by dt_s (> 0, s; otherwise nothing happens) holding `command` (rad), in
  /// ceil(dt_s / max_substep_s) equal substeps. Per substep: the actuators advance by their
  /// exact rate-limited first-order response; RK4 integrates the kinematics with the angle
  /// interpolated linearly over the substep and slip and bumps held; then slip and bumps take
  /// one exact Ornstein-Uhlenbeck step (slip clamped to [min, max]). A non-finite command
  /// component holds that actuator's current actual angle (NaN never propagates).
  void step(const SteeringCommand& command, double dt_s) noexcept;

  /// Sensor readings of the current state, drawing noise from the measurement stream (draws
  /// eight normals per call, whatever the sigmas).
  PlantMeasurement measure() noexcept;

  /// Sets the longitudinal speed v (m/s) used by the following step() calls instead of
  /// scenario().speed_mps (the constructor starts at scenario().speed_mps; reset() keeps the
  /// current value: speed is an input, like the steering command). 0 is allowed and means
  /// standstill: positions and yaws stop changing (the bump yaw rates b_t, b_i act in proportion
  /// to v / scenario().speed_mps, since bumps come from driving over uneven ground; exactly as
  /// before at the scenario speed), while the actuators, slip drift and the random streams go on
  /// as usual. A negative (reversing is not modelled) or non-finite value is ignored.
  void set_speed_mps(double speed_mps) noexcept;
  /// The speed v the next step() uses, m/s (>= 0).
  double speed_mps() const noexcept { return speed_mps_; }

  /// Current true state.
  const PlantState& state() const noexcept { return state_; }
  /// The validated scenario this plant runs.
  const ScenarioOptions& scenario() const noexcept { return scenario_; }
  /// The seed given to the constructor.
  std::uint64_t seed() const noexcept { return seed_; }

 private:
  /// Exact OU coefficients for substep h: x+ = m + decay (x - m) + gain N(0, 1).
  struct OuStep {
    double decay = 1.0;
    double gain = 0.0;
  };
  void update_coefficients(double substep_s) noexcept;
  void advance_processes() noexcept;

  ScenarioOptions scenario_;
  std::uint64_t seed_;
  Random process_rng_;
  Random measurement_rng_;
  PlantState state_;
  double speed_mps_;
  double cached_substep_s_ = -1.0;
  OuStep slip_ou_;
  OuStep bump_ou_;
};

}  // namespace hitch::control

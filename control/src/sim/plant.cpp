#include "hitch/control/sim/plant.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace hitch::control {
namespace {

/// Decorrelates the sensor stream from the process stream (both go through splitmix64).
constexpr std::uint64_t kMeasurementStreamSalt = 0x6D6561737572654DULL;  // "measureM"

Eigen::Vector2d heading(double angle_rad) noexcept {
  return {std::cos(angle_rad), std::sin(angle_rad)};
}

Eigen::Vector2d normal_of(double angle_rad) noexcept {
  return {-std::sin(angle_rad), std::cos(angle_rad)};
}

/// Exact solution over h of delta' = clamp((target - delta) / tau, -rate, rate) for a constant
/// target: slew at the rate limit until |target - delta| = rate * tau, then decay exponentially.
double advance_actuator(double angle_rad, double target_rad, const ActuatorOptions& a,
                        double h_s) noexcept {
  double error = target_rad - angle_rad;
  double linear_time_s = h_s;
  const double band_rad = a.rate_limit_radps * a.time_constant_s;
  if (std::abs(error) > band_rad) {
    const double slew_time_s = (std::abs(error) - band_rad) / a.rate_limit_radps;
    if (slew_time_s >= h_s) return angle_rad + std::copysign(a.rate_limit_radps * h_s, error);
    error = std::copysign(band_rad, error);
    linear_time_s = h_s - slew_time_s;
  }
  return target_rad - error * std::exp(-linear_time_s / a.time_constant_s);
}

/// Saturated target of one actuator; a non-finite command holds the current angle.
double actuator_target(double command_rad, double current_rad, const ActuatorOptions& a) noexcept {
  if (!std::isfinite(command_rad)) return current_rad;
  return std::clamp(command_rad, -a.max_angle_rad, a.max_angle_rad);
}

}  // namespace

Eigen::Vector2d hitch_position_m(const VehicleGeometry& geometry, const Eigen::Vector2d& tractor_m,
                                 double tractor_yaw_rad) noexcept {
  return tractor_m - geometry.hitch_offset_m * heading(tractor_yaw_rad);
}

Eigen::Vector2d trailer_axle_position_m(const VehicleGeometry& geometry,
                                        const Eigen::Vector2d& tractor_m, double tractor_yaw_rad,
                                        double trailer_yaw_rad) noexcept {
  return hitch_position_m(geometry, tractor_m, tractor_yaw_rad) -
         geometry.trailer_drawbar_m * heading(trailer_yaw_rad);
}

State plant_state_derivative(PlantKinematics kinematics, const VehicleGeometry& geometry,
                             double speed_mps, const State& x, const Input& steer_rad,
                             const SlipParameters& slip,
                             const Eigen::Vector2d& bump_yaw_rate_radps) noexcept {
  const double mu_v = slip.mu * speed_mps;
  const double psi_t = x(kPsiT);
  const double psi_i = x(kPsiI);
  const double l_t = geometry.tractor_wheelbase_m;
  const double l_i = geometry.trailer_drawbar_m;
  const double l_d = geometry.hitch_offset_m;
  const double steer_yaw_rate = mu_v * std::tan(slip.kappa * steer_rad(kDeltaT)) / l_t;
  const double psi_t_dot = steer_yaw_rate + bump_yaw_rate_radps(0);
  const double s = slip.eta * steer_rad(kDeltaI);
  const double phase = psi_t - psi_i + s;  // beta + s

  State xdot;
  xdot(kXt) = mu_v * std::cos(psi_t);
  xdot(kYt) = mu_v * std::sin(psi_t);
  xdot(kPsiT) = psi_t_dot;
  if (kinematics == PlantKinematics::kPredictionModel) {
    // Eq. (1): the coupling uses the model's tractor yaw rate; bumps enter additively.
    xdot(kPsiI) = (mu_v * std::sin(phase) - l_d * steer_yaw_rate * std::cos(phase)) / l_i +
                  bump_yaw_rate_radps(1);
    xdot(kXi) = mu_v * std::cos(psi_i);
    xdot(kYi) = mu_v * std::sin(psi_i);
  } else {
    // The hitch moves with the whole tractor yaw rate, bumps included.
    const double psi_i_dot =
        (mu_v * std::sin(phase) - l_d * psi_t_dot * std::cos(phase)) / (l_i * std::cos(s)) +
        bump_yaw_rate_radps(1);
    const Eigen::Vector2d v_trailer = mu_v * heading(psi_t) - l_d * psi_t_dot * normal_of(psi_t) -
                                      l_i * psi_i_dot * normal_of(psi_i);
    xdot(kPsiI) = psi_i_dot;
    xdot(kXi) = v_trailer(0);
    xdot(kYi) = v_trailer(1);
  }
  return xdot;
}

PlantSimulator::PlantSimulator(const ScenarioOptions& scenario, std::uint64_t seed)
    : scenario_((scenario.validate(), scenario)),
      seed_(seed),
      process_rng_(seed),
      measurement_rng_(seed ^ kMeasurementStreamSalt),
      speed_mps_(scenario_.speed_mps) {
  reset(Pose2{}, 0.0);
}

void PlantSimulator::set_speed_mps(double speed_mps) noexcept {
  if (std::isfinite(speed_mps) && speed_mps >= 0.0) speed_mps_ = speed_mps;
}

void PlantSimulator::reset(const Pose2& tractor, double trailer_yaw_rad) noexcept {
  process_rng_ = Random(seed_);
  measurement_rng_ = Random(seed_ ^ kMeasurementStreamSalt);
  const Eigen::Vector2d p_t(tractor.x_m, tractor.y_m);
  const Eigen::Vector2d p_i =
      trailer_axle_position_m(scenario_.geometry, p_t, tractor.yaw_rad, trailer_yaw_rad);
  state_ = PlantState{};
  state_.x << p_t(0), p_t(1), tractor.yaw_rad, p_i(0), p_i(1), trailer_yaw_rad;
  state_.slip = scenario_.slip.initial;
}

void PlantSimulator::update_coefficients(double substep_s) noexcept {
  if (substep_s == cached_substep_s_) return;
  cached_substep_s_ = substep_s;
  const SlipProcessOptions& sp = scenario_.slip;
  slip_ou_.decay = std::exp(-substep_s / sp.reversion_time_s);
  slip_ou_.gain = sp.sigma_per_sqrt_s *
                  std::sqrt(0.5 * sp.reversion_time_s * (1.0 - slip_ou_.decay * slip_ou_.decay));
  bump_ou_.decay = std::exp(-substep_s / scenario_.bump_correlation_time_s);
  bump_ou_.gain =
      scenario_.bump_yaw_rate_sigma_radps * std::sqrt(1.0 - bump_ou_.decay * bump_ou_.decay);
}

void PlantSimulator::advance_processes() noexcept {
  // Always five draws per substep, so the stream does not depend on which sigmas are zero.
  const SlipProcessOptions& sp = scenario_.slip;
  const std::array<double*, 3> params = {&state_.slip.mu, &state_.slip.kappa, &state_.slip.eta};
  const std::array<double, 3> means = {sp.mean.mu, sp.mean.kappa, sp.mean.eta};
  for (std::size_t k = 0; k < params.size(); ++k) {
    const double draw = process_rng_.normal();
    if (sp.sigma_per_sqrt_s > 0.0) {
      const double next =
          means[k] + slip_ou_.decay * (*params[k] - means[k]) + slip_ou_.gain * draw;
      *params[k] = std::clamp(next, sp.min, sp.max);
    }
  }
  for (int k = 0; k < 2; ++k) {
    const double draw = process_rng_.normal();
    state_.bump_yaw_rate_radps(k) =
        bump_ou_.decay * state_.bump_yaw_rate_radps(k) + bump_ou_.gain * draw;
  }
}

void PlantSimulator::step(const SteeringCommand& command, double dt_s) noexcept {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return;
  // The small tolerance keeps e.g. 0.1 / 0.01 at 10 substeps despite rounding.
  const double ratio = dt_s / scenario_.max_substep_s;
  const double substeps = std::max(1.0, std::ceil(ratio * (1.0 - 1e-12)));
  const long count = static_cast<long>(substeps);
  const double h = dt_s / substeps;
  update_coefficients(h);

  const ActuatorOptions& at = scenario_.tractor_actuator;
  const ActuatorOptions& ai = scenario_.trailer_actuator;
  Input& steer = state_.steer_rad;
  const double target_t = actuator_target(command.tractor_rad, steer(kDeltaT), at);
  const double target_i = actuator_target(command.trailer_rad, steer(kDeltaI), ai);
  if (at.ideal) steer(kDeltaT) = target_t;
  if (ai.ideal) steer(kDeltaI) = target_i;

  const PlantKinematics kin = scenario_.kinematics;
  const VehicleGeometry& g = scenario_.geometry;
  const double v = speed_mps_;
  // Bumps scale with the distance driven (exactly 1 at the scenario speed: x / x == 1).
  const double bump_scale = v / scenario_.speed_mps;
  State& x = state_.x;
  for (long n = 0; n < count; ++n) {
    const Input u0 = steer;
    Input u1 = steer;
    if (!at.ideal) u1(kDeltaT) = advance_actuator(u0(kDeltaT), target_t, at, h);
    if (!ai.ideal) u1(kDeltaI) = advance_actuator(u0(kDeltaI), target_i, ai, h);
    const Input u_mid = 0.5 * (u0 + u1);
    const SlipParameters& p = state_.slip;
    const Eigen::Vector2d b = bump_scale * state_.bump_yaw_rate_radps;
    const State k1 = plant_state_derivative(kin, g, v, x, u0, p, b);
    const State k2 = plant_state_derivative(kin, g, v, x + 0.5 * h * k1, u_mid, p, b);
    const State k3 = plant_state_derivative(kin, g, v, x + 0.5 * h * k2, u_mid, p, b);
    const State k4 = plant_state_derivative(kin, g, v, x + h * k3, u1, p, b);
    x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    if (kin == PlantKinematics::kExactChain) {
      const Eigen::Vector2d p_i = trailer_axle_position_m(g, x.head<2>(), x(kPsiT), x(kPsiI));
      x(kXi) = p_i(0);
      x(kYi) = p_i(1);
    }
    steer = u1;
    advance_processes();
  }
  state_.time_s += dt_s;
}

PlantMeasurement PlantSimulator::measure() noexcept {
  Random& rng = measurement_rng_;
  const double gnss = scenario_.gnss_sigma_m;
  const double yaw = scenario_.yaw_sigma_rad;
  const double steer = scenario_.steer_noise_sigma_rad;
  const State& x = state_.x;
  PlantMeasurement m;
  m.time_s = state_.time_s;
  m.tractor_position_m(0) = x(kXt) + gnss * rng.normal();
  m.tractor_position_m(1) = x(kYt) + gnss * rng.normal();
  m.trailer_position_m(0) = x(kXi) + gnss * rng.normal();
  m.trailer_position_m(1) = x(kYi) + gnss * rng.normal();
  m.tractor_yaw_rad = x(kPsiT) + yaw * rng.normal();
  m.trailer_yaw_rad = x(kPsiI) + yaw * rng.normal();
  m.steer_rad(kDeltaT) =
      state_.steer_rad(kDeltaT) + scenario_.tractor_steer_bias_rad + steer * rng.normal();
  m.steer_rad(kDeltaI) =
      state_.steer_rad(kDeltaI) + scenario_.trailer_steer_bias_rad + steer * rng.normal();
  return m;
}

}  // namespace hitch::control

#include "hitch/control/sim/scenario.hpp"

#include <cmath>
#include <stdexcept>

namespace hitch::control {
namespace {

[[noreturn]] void fail(const std::string& field, const char* requirement) {
  throw std::invalid_argument("scenario." + field + " must be " + requirement);
}

void require_finite(double value, const std::string& field) {
  if (!std::isfinite(value)) fail(field, "finite");
}

void require_non_negative(double value, const std::string& field) {
  if (!std::isfinite(value) || value < 0.0) fail(field, "finite and >= 0");
}

void require_positive(double value, const std::string& field) {
  if (!std::isfinite(value) || value <= 0.0) fail(field, "finite and > 0");
}

void validate_actuator(const ActuatorOptions& a, const std::string& prefix, double slip_max) {
  require_positive(a.time_constant_s, prefix + ".time_constant_s");
  require_positive(a.rate_limit_radps, prefix + ".rate_limit_radps");
  require_positive(a.max_angle_rad, prefix + ".max_angle_rad");
  if (a.max_angle_rad * slip_max >= 0.5 * kPi) {
    fail(prefix + ".max_angle_rad", "such that max_angle_rad * slip.max < pi/2");
  }
}

void validate_slip_value(const SlipParameters& p, const std::string& prefix, double lo, double hi) {
  const auto check = [&](double value, const char* name) {
    if (!std::isfinite(value) || value < lo || value > hi) {
      fail(prefix + "." + name, "finite and within [slip.min, slip.max]");
    }
  };
  check(p.mu, "mu");
  check(p.kappa, "kappa");
  check(p.eta, "eta");
}

ScenarioOptions make_ideal() {
  ScenarioOptions s;
  s.name = "ideal";
  s.kinematics = PlantKinematics::kPredictionModel;
  s.speed_mps = 1.0;
  s.tractor_actuator = {true, 0.3, deg_to_rad(30.0), deg_to_rad(35.0)};
  s.trailer_actuator = {true, 0.6, deg_to_rad(15.0), deg_to_rad(25.0)};
  s.slip.mean = {1.0, 1.0, 1.0};
  s.slip.initial = {1.0, 1.0, 1.0};
  s.slip.reversion_time_s = 20.0;
  s.slip.sigma_per_sqrt_s = 0.0;
  s.bump_yaw_rate_sigma_radps = 0.0;
  s.bump_correlation_time_s = 0.5;
  s.gnss_sigma_m = 0.0;
  s.yaw_sigma_rad = 0.0;
  s.tractor_steer_bias_rad = 0.0;
  s.trailer_steer_bias_rad = 0.0;
  s.steer_noise_sigma_rad = 0.0;
  s.max_substep_s = 0.01;
  return s;
}

ScenarioOptions make_wet_grass() {
  ScenarioOptions s;
  s.name = "wet-grass";
  s.kinematics = PlantKinematics::kExactChain;
  s.speed_mps = 1.0;
  s.tractor_actuator = {false, 0.3, deg_to_rad(30.0), deg_to_rad(35.0)};
  s.trailer_actuator = {false, 0.6, deg_to_rad(15.0), deg_to_rad(25.0)};
  s.slip.mean = {0.90, 0.85, 0.85};
  s.slip.initial = s.slip.mean;
  s.slip.reversion_time_s = 20.0;
  s.slip.sigma_per_sqrt_s = 0.01;
  s.bump_yaw_rate_sigma_radps = 0.01;
  s.bump_correlation_time_s = 0.5;
  s.gnss_sigma_m = 0.02;
  s.yaw_sigma_rad = deg_to_rad(1.0);
  s.tractor_steer_bias_rad = deg_to_rad(0.3);
  s.trailer_steer_bias_rad = deg_to_rad(-0.2);
  s.steer_noise_sigma_rad = deg_to_rad(0.1);
  s.max_substep_s = 0.01;
  return s;
}

ScenarioOptions make_constant_slip() {
  ScenarioOptions s = make_wet_grass();
  s.name = "constant-slip";
  s.slip.mean = {0.85, 0.80, 0.90};
  s.slip.initial = s.slip.mean;
  s.slip.sigma_per_sqrt_s = 0.0;
  s.bump_yaw_rate_sigma_radps = 0.0;
  return s;
}

}  // namespace

void ScenarioOptions::validate() const {
  if (kinematics != PlantKinematics::kPredictionModel &&
      kinematics != PlantKinematics::kExactChain) {
    fail("kinematics", "kPredictionModel or kExactChain");
  }
  require_positive(geometry.tractor_wheelbase_m, "geometry.tractor_wheelbase_m");
  require_positive(geometry.trailer_drawbar_m, "geometry.trailer_drawbar_m");
  require_positive(geometry.hitch_offset_m, "geometry.hitch_offset_m");
  require_positive(speed_mps, "speed_mps");

  require_positive(slip.min, "slip.min");
  require_finite(slip.max, "slip.max");
  if (slip.max < slip.min) fail("slip.max", "finite and >= slip.min");
  validate_slip_value(slip.mean, "slip.mean", slip.min, slip.max);
  validate_slip_value(slip.initial, "slip.initial", slip.min, slip.max);
  require_positive(slip.reversion_time_s, "slip.reversion_time_s");
  require_non_negative(slip.sigma_per_sqrt_s, "slip.sigma_per_sqrt_s");

  validate_actuator(tractor_actuator, "tractor_actuator", slip.max);
  validate_actuator(trailer_actuator, "trailer_actuator", slip.max);

  require_non_negative(bump_yaw_rate_sigma_radps, "bump_yaw_rate_sigma_radps");
  require_positive(bump_correlation_time_s, "bump_correlation_time_s");
  require_non_negative(gnss_sigma_m, "gnss_sigma_m");
  require_non_negative(yaw_sigma_rad, "yaw_sigma_rad");
  require_finite(tractor_steer_bias_rad, "tractor_steer_bias_rad");
  require_finite(trailer_steer_bias_rad, "trailer_steer_bias_rad");
  require_non_negative(steer_noise_sigma_rad, "steer_noise_sigma_rad");
  require_positive(max_substep_s, "max_substep_s");
}

PredictionModelOptions prediction_model_for(const ScenarioOptions& scenario) {
  PredictionModelOptions m;
  m.kinematics = scenario.kinematics == PlantKinematics::kPredictionModel
                     ? PredictionKinematics::kPaper
                     : PredictionKinematics::kSteeredAxle;
  m.geometry = scenario.geometry;
  m.speed_mps = scenario.speed_mps;
  m.lag.tractor_time_constant_s = scenario.tractor_actuator.time_constant_s;
  m.lag.trailer_time_constant_s = scenario.trailer_actuator.time_constant_s;
  return m;
}

std::vector<std::string> scenario_names() { return {"ideal", "wet-grass", "constant-slip"}; }

ScenarioOptions scenario_by_name(std::string_view name) {
  if (name == "ideal") return make_ideal();
  if (name == "wet-grass") return make_wet_grass();
  if (name == "constant-slip") return make_constant_slip();
  std::string known;
  for (const std::string& n : scenario_names()) {
    if (!known.empty()) known += ", ";
    known += n;
  }
  throw std::invalid_argument("unknown scenario '" + std::string(name) + "' (known: " + known +
                              ")");
}

}  // namespace hitch::control

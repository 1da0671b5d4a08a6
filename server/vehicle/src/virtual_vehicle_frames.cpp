// The frames the virtual vehicle sends: GNSS positions, machine info, steering feedback.

#include <cmath>

#include "hitch/vehicle/virtual_vehicle.hpp"
#include "hitch/vio/guidance.hpp"
#include "hitch/vio/j1939.hpp"
#include "hitch/vio/position.hpp"

namespace hitch::vehicle {
namespace {

/// An actuator within this of its saturation counts as at its limit, rad.
constexpr double kAtLimitToleranceRad = 1e-4;

}  // namespace

bool VirtualVehicle::due(std::int64_t index, double period_s, double now_s) const noexcept {
  return static_cast<double>(index) * period_s <= now_s + kTimeEpsilonS;
}

std::int64_t VirtualVehicle::next_index(double period_s, double now_s) noexcept {
  return static_cast<std::int64_t>(std::floor(now_s / period_s + kTimeEpsilonS)) + 1;
}

double VirtualVehicle::measured_steer_rad(int axis) const noexcept {
  return plant_.state().steer_rad(axis) + steer_error_rad_[static_cast<std::size_t>(axis)];
}

std::size_t VirtualVehicle::poll_frames(double now_s, std::span<vio::CanFrame> out) noexcept {
  if (!std::isfinite(now_s)) return 0;
  advance(now_s);
  std::size_t n = 0;
  if (out.size() - n >= 2 && due(next_gnss_, options_.gnss_period_s, now_s)) {
    n += emit_gnss(out.subspan(n));
    take_tracking_sample();
    next_gnss_ = next_index(options_.gnss_period_s, now_s);
  }
  if (out.size() - n >= 1 && due(next_machine_info_, options_.machine_info_period_s, now_s)) {
    n += emit_machine_info(out.subspan(n));
    next_machine_info_ = next_index(options_.machine_info_period_s, now_s);
  }
  const std::size_t feedback_frames = options_.publish_tractor_angle_sensor ? 2 : 1;
  if (out.size() - n >= feedback_frames && due(next_feedback_, options_.feedback_period_s, now_s)) {
    n += emit_feedback(out.subspan(n));
    next_feedback_ = next_index(options_.feedback_period_s, now_s);
  }
  counters_.frames_emitted += n;
  return n;
}

std::size_t VirtualVehicle::emit_gnss(std::span<vio::CanFrame> out) noexcept {
  const control::PlantMeasurement m = plant_.measure();
  const control::PlantState& truth = plant_.state();
  for (int axis = 0; axis < 2; ++axis) {
    steer_error_rad_[static_cast<std::size_t>(axis)] = m.steer_rad(axis) - truth.steer_rad(axis);
  }
  std::size_t n = 0;
  const auto put = [&](const Eigen::Vector2d& east_north_m, std::uint8_t source) {
    const auto wgs84 = field_.to_geodetic(vio::EastNorth{east_north_m(0), east_north_m(1)});
    if (!wgs84) {
      ++counters_.encode_errors;
      return;
    }
    const vio::EncodeResult r =
        vio::encode(vio::PositionRapidUpdate{wgs84->latitude_deg, wgs84->longitude_deg}, source);
    if (!r.ok()) {
      ++counters_.encode_errors;
      return;
    }
    out[n++] = r.frame;
  };
  put(m.tractor_position_m, options_.addresses.tractor_gnss);
  put(m.trailer_position_m, options_.addresses.trailer_gnss);
  return n;
}

std::size_t VirtualVehicle::emit_machine_info(std::span<vio::CanFrame> out) noexcept {
  const bool lockout = operator_lockout();
  vio::GuidanceMachineInfo info;
  const double curvature_per_m = vio::curvature_per_m_from_steer(
      measured_steer_rad(control::kDeltaT), options_.scenario.geometry.tractor_wheelbase_m);
  if (std::isfinite(curvature_per_m)) info.estimated_curvature_per_m = curvature_per_m;
  info.mechanical_lockout =
      lockout ? vio::MechanicalLockout::kActive : vio::MechanicalLockout::kNotActive;
  info.steering_readiness = vio::SteeringReadiness::kReady;
  info.steering_input_position = vio::SteeringInputPosition::kCorrect;
  info.request_reset = vio::RequestReset::kNotRequired;
  info.limit_status =
      lockout ? vio::GuidanceLimitStatus::kOperatorLimited : vio::GuidanceLimitStatus::kNotLimited;
  info.exit_reason_code = 0;
  info.remote_engage_switch = vio::RemoteEngageSwitch::kOn;
  const vio::EncodeResult r =
      vio::encode(info, options_.addresses.tractor_steering, vio::kGlobalAddress);
  if (!r.ok()) {
    ++counters_.encode_errors;
    return 0;
  }
  out[0] = r.frame;
  return 1;
}

std::size_t VirtualVehicle::emit_feedback(std::span<vio::CanFrame> out) noexcept {
  std::size_t n = 0;
  const control::ActuatorOptions& trailer = options_.scenario.trailer_actuator;
  vio::TrailerSteeringFeedback feedback;
  feedback.angle_rad = measured_steer_rad(control::kDeltaI);
  feedback.mode = steering_.trailer_mode;
  feedback.manual_override = operator_lockout();
  feedback.at_limit = std::abs(plant_.state().steer_rad(control::kDeltaI)) >=
                      trailer.max_angle_rad - kAtLimitToleranceRad;
  feedback.counter = feedback_counter_.next();
  const vio::EncodeResult f = vio::encode(feedback, options_.addresses.trailer_steering);
  if (f.ok()) {
    out[n++] = f.frame;
  } else {
    ++counters_.encode_errors;
  }
  if (options_.publish_tractor_angle_sensor) {
    vio::TractorSteeringAngle angle;
    angle.angle_rad = measured_steer_rad(control::kDeltaT);
    angle.status = vio::AngleSensorStatus::kOk;
    angle.counter = angle_counter_.next();
    const vio::EncodeResult a = vio::encode(angle, options_.addresses.steering_angle_sensor);
    if (a.ok()) {
      out[n++] = a.frame;
    } else {
      ++counters_.encode_errors;
    }
  }
  return n;
}

}  // namespace hitch::vehicle

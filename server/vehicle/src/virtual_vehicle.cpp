#include "hitch/vehicle/virtual_vehicle.hpp"

#include <algorithm>
#include <cmath>
#include <new>
#include <stdexcept>

#include "hitch/control/path/figure_eight.hpp"
#include "hitch/vio/guidance.hpp"
#include "hitch/vio/j1939.hpp"

namespace hitch::vehicle {
namespace {

/// Tracking samples reserved up front: one hour at 10 Hz. Beyond, the storage grows amortised.
constexpr std::size_t kExpectedSamples = 36000;

const VirtualVehicleOptions& validated(const VirtualVehicleOptions& options) {
  options.validate();
  return options;
}

std::shared_ptr<const control::Path> path_or_default(const VirtualVehicleOptions& options) {
  return options.path ? options.path
                      : std::make_shared<const control::Path>(control::make_figure_eight());
}

}  // namespace

VirtualVehicle::VirtualVehicle(const VirtualVehicleOptions& options)
    : options_(validated(options)),
      path_(path_or_default(options_)),
      field_(options_.field_origin),
      plant_(options_.scenario, options_.seed),
      metrics_(control::SteeringLimits{options_.scenario.tractor_actuator.max_angle_rad,
                                       options_.scenario.trailer_actuator.max_angle_rad},
               kExpectedSamples),
      speed_mps_(options_.scenario.speed_mps) {
  place_at(options_.start_s_m);
  steer_error_rad_ = {options_.scenario.tractor_steer_bias_rad,
                      options_.scenario.trailer_steer_bias_rad};
}

void VirtualVehicle::place_at(double start_s_m) noexcept {
  // Aligned with the path, the trailer straight behind it.
  const control::PathPoint start = path_->at(start_s_m);
  const control::VehicleGeometry& g = options_.scenario.geometry;
  const double behind_m = g.hitch_offset_m + g.trailer_drawbar_m;
  plant_.reset(control::Pose2{start.x_m, start.y_m, start.tangent_rad}, start.tangent_rad);
  plant_.set_speed_mps(speed_mps_);
  tractor_truth_ = TruthTrack{start.s_m, {}};
  trailer_truth_ = TruthTrack{path_->wrap_s(start.s_m - behind_m), {}};
  project_truth();
}

void VirtualVehicle::relocate(std::shared_ptr<const control::Path> path, double start_s_m) {
  if (!path) throw std::invalid_argument("virtual vehicle: relocate to a null path");
  if (!std::isfinite(start_s_m)) {
    throw std::invalid_argument("virtual vehicle: relocate start_s_m must be finite");
  }
  path_ = std::move(path);
  steering_ = VehicleSteering{};  // the driver straightens the wheels and drives on
  stopped_at_end_ = false;
  place_at(start_s_m);
  progress_m_ = 0.0;  // the placement itself is no progress
}

double VirtualVehicle::time_s() const noexcept {
  return static_cast<double>(ticks_) * options_.tick_s;
}

double VirtualVehicle::laps() const noexcept { return progress_m_ / path_->length_m(); }

bool VirtualVehicle::controller_alive() const noexcept {
  return heard_controller_ &&
         time_s() - last_valid_s_ <= options_.command_timeout_s + kTimeEpsilonS;
}

bool VirtualVehicle::guided() const noexcept {
  return steering_.tractor_mode == TractorSteerMode::kGuided && !operator_lockout();
}

// ---------------------------------------------------------------------------------------------
// Received frames

void VirtualVehicle::on_frame(const vio::CanFrame& frame, double now_s) noexcept {
  ++counters_.frames_received;
  advance(now_s);  // the ticks before the frame's arrival run with the previous commands
  const vio::J1939Id id = vio::decode_id(frame.id);
  if (!frame.extended || id.source_address != options_.addresses.controller) {
    ++counters_.ignored_foreign_source;
    return;
  }
  switch (id.pgn) {
    case vio::pgn::kGuidanceSystemCommand:
      if (id.destination_address != options_.addresses.tractor_steering) {
        ++counters_.ignored_wrong_destination;
        return;
      }
      handle_guidance(frame, now_s);
      return;
    case vio::pgn::kTrailerSteeringCommand: handle_trailer(frame, now_s); return;
    case vio::pgn::kControllerHeartbeat: handle_heartbeat(frame, now_s); return;
    default: ++counters_.ignored_unknown_pgn; return;
  }
}

bool VirtualVehicle::accept_command(bool decoded_ok, double now_s,
                                    std::uint64_t& applied_counter) noexcept {
  if (!decoded_ok) {
    ++counters_.rejected_malformed;
    return false;
  }
  ++counters_.frames_accepted;
  mark_alive(now_s);  // a valid command proves the controller alive, even under lockout
  if (operator_lockout()) {
    ++counters_.commands_ignored_lockout;
    return false;
  }
  ++applied_counter;
  return true;
}

void VirtualVehicle::handle_guidance(const vio::CanFrame& frame, double now_s) noexcept {
  const auto decoded = vio::decode_guidance_system_command(frame);
  if (!accept_command(decoded.ok(), now_s, counters_.guidance_commands_applied)) return;
  const vio::GuidanceSystemCommand& cmd = decoded.message;
  if (cmd.status == vio::CurvatureCommandStatus::kIntendedToSteer && cmd.curvature_per_m) {
    const double steer_rad = vio::steer_rad_from_curvature(
        *cmd.curvature_per_m, options_.scenario.geometry.tractor_wheelbase_m);
    if (std::isfinite(steer_rad)) {
      steering_.tractor_mode = TractorSteerMode::kGuided;
      steering_.tractor_target_rad = steer_rad;
      return;
    }
  }
  hold_tractor();
}

bool VirtualVehicle::e2e_accept(const vio::CanFrame& frame) noexcept {
  const vio::E2eResult result = e2e_.check(frame);
  switch (result.status) {
    case vio::E2eStatus::kOk:
    case vio::E2eStatus::kFirst: return true;
    case vio::E2eStatus::kSkipped:
      ++counters_.e2e_counter_gaps;
      counters_.e2e_lost_frames += result.lost;
      return true;
    case vio::E2eStatus::kRepeated: ++counters_.rejected_repeated; return false;
    case vio::E2eStatus::kStale: ++counters_.rejected_stale; return false;
    case vio::E2eStatus::kChecksumMismatch: ++counters_.rejected_checksum; return false;
    case vio::E2eStatus::kNotProtected:
    case vio::E2eStatus::kTableFull: break;
  }
  ++counters_.rejected_e2e_other;
  return false;
}

void VirtualVehicle::handle_trailer(const vio::CanFrame& frame, double now_s) noexcept {
  if (!e2e_accept(frame)) return;
  const auto decoded = vio::decode_trailer_steering_command(frame);
  if (!accept_command(decoded.ok(), now_s, counters_.trailer_commands_applied)) return;
  const vio::TrailerSteeringCommand& cmd = decoded.message;
  switch (cmd.mode) {
    case vio::TrailerSteerMode::kSteer:
      steering_.trailer_mode = vio::TrailerSteerMode::kSteer;
      steering_.trailer_target_rad = cmd.angle_rad;
      return;
    case vio::TrailerSteerMode::kDisengaged:
      hold_trailer(vio::TrailerSteerMode::kDisengaged);
      return;
    case vio::TrailerSteerMode::kHold:
    case vio::TrailerSteerMode::kNotAvailable: hold_trailer(vio::TrailerSteerMode::kHold); return;
  }
}

void VirtualVehicle::handle_heartbeat(const vio::CanFrame& frame, double now_s) noexcept {
  if (!e2e_accept(frame)) return;
  const auto decoded = vio::decode_controller_heartbeat(frame);
  if (!decoded.ok()) {
    ++counters_.rejected_malformed;
    return;
  }
  ++counters_.frames_accepted;
  ++counters_.heartbeats;
  mark_alive(now_s);
  // The end of the path: the driver stops where guidance handed back, and drives on when it
  // engages again.
  const vio::ControllerHeartbeat& hb = decoded.message;
  if (hb.state == vio::ControllerState::kStandby &&
      hb.safe_state_reason == vio::kReasonPathComplete) {
    stopped_at_end_ = true;
  } else if (hb.state == vio::ControllerState::kEngaged) {
    stopped_at_end_ = false;
  }
}

void VirtualVehicle::mark_alive(double now_s) noexcept {
  if (!std::isfinite(now_s)) return;
  last_valid_s_ = heard_controller_ ? std::max(last_valid_s_, now_s) : now_s;
  heard_controller_ = true;
}

void VirtualVehicle::hold_tractor() noexcept {
  if (steering_.tractor_mode == TractorSteerMode::kHold) return;  // keep the angle first held
  steering_.tractor_mode = TractorSteerMode::kHold;
  steering_.tractor_target_rad = plant_.state().steer_rad(control::kDeltaT);
}

void VirtualVehicle::hold_trailer(vio::TrailerSteerMode reported) noexcept {
  const bool holding = steering_.trailer_mode != vio::TrailerSteerMode::kSteer;
  steering_.trailer_mode = reported;
  if (!holding) steering_.trailer_target_rad = plant_.state().steer_rad(control::kDeltaI);
}

// ---------------------------------------------------------------------------------------------
// Integration

void VirtualVehicle::apply_safety(double tick_end_s) noexcept {
  if (operator_lockout()) {
    hold_tractor();
    hold_trailer(vio::TrailerSteerMode::kHold);
  }
  if (!heard_controller_) return;
  const bool alive = tick_end_s - last_valid_s_ <= options_.command_timeout_s + kTimeEpsilonS;
  if (!alive && !silent_) {
    silent_ = true;
    ++counters_.command_timeouts;
    hold_tractor();
    hold_trailer(vio::TrailerSteerMode::kHold);
  } else if (alive) {
    silent_ = false;
  }
}

void VirtualVehicle::advance(double now_s) noexcept {
  if (!std::isfinite(now_s)) return;
  const double tick_s = options_.tick_s;
  const auto target_ticks = static_cast<std::int64_t>(std::floor(now_s / tick_s + kTimeEpsilonS));
  const double cruise_mps = options_.scenario.speed_mps;
  const double dv_mps = options_.stop_deceleration_mps2 * tick_s;
  while (ticks_ < target_ticks) {
    const double tick_end_s = static_cast<double>(ticks_ + 1) * tick_s;
    apply_safety(tick_end_s);
    const double wanted_mps = silent_ || stopped_at_end_ ? 0.0 : cruise_mps;
    speed_mps_ = speed_mps_ < wanted_mps ? std::min(wanted_mps, speed_mps_ + dv_mps)
                                         : std::max(wanted_mps, speed_mps_ - dv_mps);
    plant_.set_speed_mps(speed_mps_);
    plant_.step(
        control::SteeringCommand{steering_.tractor_target_rad, steering_.trailer_target_rad},
        tick_s);
    ++ticks_;
    project_truth();
  }
}

void VirtualVehicle::project_truth() noexcept {
  // Windows of 2 m back and 6 m ahead (the reference trackers'), evaluated every tick.
  const auto project = [this](TruthTrack& track, double x_m, double y_m) {
    track.last = path_->project_near(x_m, y_m, track.s_hint_m, 2.0, 6.0);
    track.s_hint_m = track.last.s_m;
  };
  const control::State& x = plant_.state().x;
  const double previous_s_m = tractor_truth_.last.s_m;
  project(tractor_truth_, x(control::kXt), x(control::kYt));
  project(trailer_truth_, x(control::kXi), x(control::kYi));
  if (ticks_ == 0) return;  // the start itself
  double ds_m = tractor_truth_.last.s_m - previous_s_m;
  if (path_->closed()) ds_m = std::remainder(ds_m, path_->length_m());
  progress_m_ += ds_m;
}

control::RunSummary VirtualVehicle::summary() const {
  control::RunSummary s;
  s.controller = "unknown";
  s.solver = "unknown";
  s.scenario = options_.scenario.name;
  s.seed = options_.seed;
  s.metrics = metrics_.summarize();
  return s;
}

void VirtualVehicle::take_tracking_sample() noexcept {
  if (!guided()) return;
  control::MetricsSample sample;
  sample.tractor_error_m = tractor_truth_.last.distance_m;
  sample.trailer_error_m = trailer_truth_.last.distance_m;
  sample.tractor_on_curve =
      std::abs(tractor_truth_.last.point.curvature_per_m) > control::kCurvedThresholdPerM;
  sample.trailer_on_curve =
      std::abs(trailer_truth_.last.point.curvature_per_m) > control::kCurvedThresholdPerM;
  sample.command = {steering_.tractor_target_rad, steering_.trailer_target_rad};
  try {
    metrics_.add(sample);
  } catch (const std::bad_alloc&) {
    ++counters_.metrics_dropped;
  }
}

}  // namespace hitch::vehicle

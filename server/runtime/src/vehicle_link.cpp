#include "hitch/runtime/vehicle_link.hpp"

#include <algorithm>
#include <cmath>

#include "hitch/vio/position.hpp"

namespace hitch::runtime {

VehicleLink::VehicleLink(const RuntimeOptions& options, const vio::FieldFrame& frame)
    : addresses_(options.addresses),
      field_(frame),
      angle_source_(options.tractor_angle_source),
      wheelbase_m_(control::VehicleGeometry{}.tractor_wheelbase_m),
      limits_(options.controller.limits) {}

void VehicleLink::note_e2e(const vio::E2eResult& r, std::int64_t t_ns) noexcept {
  switch (r.status) {
    case vio::E2eStatus::kChecksumMismatch: ++counters_.e2e_checksum; break;
    case vio::E2eStatus::kRepeated: ++counters_.e2e_repeated; break;
    case vio::E2eStatus::kStale: ++counters_.e2e_stale; break;
    case vio::E2eStatus::kSkipped: counters_.e2e_lost += r.lost; return;
    default: return;
  }
  error_ns_[static_cast<std::size_t>(error_next_)] = t_ns;
  error_next_ = (error_next_ + 1) % kErrorHistory;
}

bool VehicleLink::check_e2e(const vio::CanFrame& f) noexcept {
  const vio::E2eResult r = e2e_.check(f);
  note_e2e(r, f.timestamp_ns);
  return r.accept();
}

int VehicleLink::e2e_errors_since(std::int64_t since_ns) const noexcept {
  int n = 0;
  for (const std::int64_t t : error_ns_) {
    if (t != 0 && t >= since_ns) ++n;
  }
  return n;
}

void VehicleLink::on_frame(const vio::CanFrame& f) noexcept {
  ++counters_.received;
  if (!f.extended || f.remote || f.dlc != 8) {
    ++counters_.ignored;
    return;
  }
  const vio::J1939Id id = vio::decode_id(f.id);
  const std::int64_t t = f.timestamp_ns;
  const std::uint8_t sa = id.source_address;
  auto decode_failed = [this] { ++counters_.decode_errors; };

  if (id.pgn == vio::pgn::kPositionRapidUpdate &&
      (sa == addresses_.tractor_gnss || sa == addresses_.trailer_gnss)) {
    const auto r = vio::decode_position_rapid_update(f);
    if (!r.ok()) return decode_failed();
    const auto en = field_.to_east_north(r.message.latitude_deg, r.message.longitude_deg);
    if (!en) return decode_failed();
    GnssFix& fix = sa == addresses_.tractor_gnss ? m_.tractor_gnss : m_.trailer_gnss;
    fix = GnssFix{en->east_m, en->north_m, t};
  } else if (id.pgn == vio::pgn::kGuidanceMachineInfo && sa == addresses_.tractor_steering) {
    const auto r = vio::decode_guidance_machine_info(f);
    if (!r.ok()) return decode_failed();
    m_.machine_info = r.message;
    m_.machine_info_ns = t;
    if (angle_source_ == TractorAngleSource::kMachineInfo &&
        r.message.estimated_curvature_per_m.has_value()) {
      const double a =
          vio::steer_rad_from_curvature(*r.message.estimated_curvature_per_m, wheelbase_m_);
      if (std::isfinite(a)) m_.tractor_steer = SteerAngle{a, t};
    }
  } else if (id.pgn == vio::pgn::kTractorSteeringAngle && sa == addresses_.steering_angle_sensor) {
    if (!check_e2e(f)) return;
    const auto r = vio::decode_tractor_steering_angle(f);
    if (!r.ok()) return decode_failed();
    if (angle_source_ == TractorAngleSource::kAngleSensor &&
        r.message.status == vio::AngleSensorStatus::kOk) {
      m_.tractor_steer = SteerAngle{r.message.angle_rad, t};
    }
  } else if (id.pgn == vio::pgn::kTrailerSteeringFeedback && sa == addresses_.trailer_steering) {
    if (!check_e2e(f)) return;
    const auto r = vio::decode_trailer_steering_feedback(f);
    if (!r.ok()) return decode_failed();
    m_.trailer_feedback = r.message;
    m_.trailer_feedback_ns = t;
    m_.trailer_steer = SteerAngle{r.message.angle_rad, t};
  } else {
    ++counters_.ignored;
    return;
  }
  ++counters_.accepted;
}

namespace {
double clamp_abs(double v, double limit) noexcept { return std::clamp(v, -limit, limit); }
std::uint8_t next_counter(std::atomic<std::uint8_t>& c) noexcept {
  return static_cast<std::uint8_t>(c.fetch_add(1, std::memory_order_relaxed) &
                                   vio::kMaxRollingCounter);
}
}  // namespace

CommandFrames VehicleLink::encode(const CommandRequest& request) const noexcept {
  CommandRequest r = request;
  if (!std::isfinite(r.tractor_steer_rad) || !std::isfinite(r.trailer_steer_rad)) {
    r.steer = false;
    r.hold = true;
    r.tractor_steer_rad = 0.0;
    r.trailer_steer_rad = 0.0;
  }
  r.tractor_steer_rad = clamp_abs(r.tractor_steer_rad, limits_.tractor_max_rad);
  r.trailer_steer_rad = clamp_abs(r.trailer_steer_rad, limits_.trailer_max_rad);

  CommandFrames out;
  auto add = [&out](const vio::EncodeResult& e) {
    if (e.ok()) out.frames[static_cast<std::size_t>(out.count++)] = e.frame;
  };
  vio::GuidanceSystemCommand g;
  g.curvature_per_m = vio::curvature_per_m_from_steer(r.tractor_steer_rad, wheelbase_m_);
  g.status = r.steer ? vio::CurvatureCommandStatus::kIntendedToSteer
                     : vio::CurvatureCommandStatus::kNotIntendedToSteer;
  add(vio::encode(g, addresses_.controller, addresses_.tractor_steering));

  vio::TrailerSteeringCommand t;
  t.angle_rad = r.trailer_steer_rad;
  t.mode = r.steer  ? vio::TrailerSteerMode::kSteer
           : r.hold ? vio::TrailerSteerMode::kHold
                    : vio::TrailerSteerMode::kDisengaged;
  t.counter = next_counter(trailer_counter_);
  add(vio::encode(t, addresses_.controller));

  vio::ControllerHeartbeat h;
  h.state = r.state;
  h.mode = r.mode;
  h.cycle_count = r.cycle;
  h.e2e_error_count = r.e2e_errors;
  h.safe_state_reason = r.safe_state_reason;
  h.counter = next_counter(heartbeat_counter_);
  add(vio::encode(h, addresses_.controller));
  return out;
}

}  // namespace hitch::runtime

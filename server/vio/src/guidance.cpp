#include "hitch/vio/guidance.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "codec_detail.hpp"

namespace hitch::vio {
namespace {

// ISO 11783-7 curvature (SPN 5237/5238): 0.25 km^-1 per bit, offset -8032 km^-1, valid raw
// 0..0xFAFF; 0xFE00..0xFEFF error indicator, 0xFF00..0xFFFF not available (J1939-71, 5.1.4).
constexpr double kCurvatureScalePerKm = 0.25;
constexpr double kCurvatureOffsetPerKm = -8032.0;
constexpr std::int64_t kCurvatureRawMax = 0xFAFF;
constexpr std::uint16_t kCurvatureNotAvailable = 0xFFFF;

/// hitch curvature (1/m, + left) -> raw wire value (km^-1, + right).
CodecError encode_curvature(const std::optional<double>& curvature_per_m,
                            std::uint16_t& raw) noexcept {
  if (!curvature_per_m) {
    raw = kCurvatureNotAvailable;
    return CodecError::kNone;
  }
  const double wire_per_km = -*curvature_per_m * 1000.0;  // sign flip: ISO + is to the right
  std::int64_t value = 0;
  const CodecError error = detail::quantise(wire_per_km, kCurvatureScalePerKm,
                                            kCurvatureOffsetPerKm, 0, kCurvatureRawMax, value);
  if (error == CodecError::kNone) raw = static_cast<std::uint16_t>(value);
  return error;
}

std::optional<double> decode_curvature(std::uint16_t raw) noexcept {
  if (raw > kCurvatureRawMax) return std::nullopt;  // error indicator, not available, reserved
  const double wire_per_km = raw * kCurvatureScalePerKm + kCurvatureOffsetPerKm;
  return -wire_per_km / 1000.0;
}

template <class Enum>
bool fits(Enum value, unsigned bits) noexcept {
  return static_cast<unsigned>(value) < (1u << bits);
}

}  // namespace

double curvature_per_m_from_steer(double steer_rad, double wheelbase_m) noexcept {
  if (!std::isfinite(steer_rad) || !std::isfinite(wheelbase_m) || wheelbase_m <= 0.0 ||
      std::abs(steer_rad) >= std::numbers::pi / 2) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return std::tan(steer_rad) / wheelbase_m;
}

double steer_rad_from_curvature(double curvature_per_m, double wheelbase_m) noexcept {
  if (!std::isfinite(curvature_per_m) || !std::isfinite(wheelbase_m) || wheelbase_m <= 0.0) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return std::atan(curvature_per_m * wheelbase_m);
}

EncodeResult encode(const GuidanceSystemCommand& command, std::uint8_t source_address,
                    std::uint8_t destination_address) noexcept {
  if (!fits(command.status, 2)) return detail::encode_error(CodecError::kInvalidEnum);
  std::uint16_t raw = 0;
  if (const CodecError e = encode_curvature(command.curvature_per_m, raw); e != CodecError::kNone)
    return detail::encode_error(e);
  std::uint32_t can_id = 0;
  if (!detail::make_id(priority::kGuidance, pgn::kGuidanceSystemCommand, destination_address,
                       source_address, can_id)) {
    return detail::encode_error(CodecError::kInvalidAddress);
  }
  CanFrame frame = detail::blank_frame(can_id);
  detail::put_u16_le(frame, 0, raw);
  frame.data[2] = static_cast<std::uint8_t>(0xFCu | static_cast<unsigned>(command.status));
  return detail::encoded(frame);
}

DecodeResult<GuidanceSystemCommand> decode_guidance_system_command(const CanFrame& frame) noexcept {
  DecodeResult<GuidanceSystemCommand> result;
  result.error = detail::check_frame(frame, pgn::kGuidanceSystemCommand, result.id);
  if (!result.ok()) return result;
  result.message.curvature_per_m = decode_curvature(detail::get_u16_le(frame, 0));
  result.message.status = static_cast<CurvatureCommandStatus>(frame.data[2] & 0x03u);
  return result;
}

EncodeResult encode(const GuidanceMachineInfo& info, std::uint8_t source_address,
                    std::uint8_t destination_address) noexcept {
  if (!fits(info.mechanical_lockout, 2) || !fits(info.steering_readiness, 2) ||
      !fits(info.steering_input_position, 2) || !fits(info.request_reset, 2) ||
      !fits(info.limit_status, 3) || info.exit_reason_code > kExitReasonNotAvailable ||
      !fits(info.remote_engage_switch, 2)) {
    return detail::encode_error(CodecError::kInvalidEnum);
  }
  std::uint16_t raw = 0;
  if (const CodecError e = encode_curvature(info.estimated_curvature_per_m, raw);
      e != CodecError::kNone) {
    return detail::encode_error(e);
  }
  std::uint32_t can_id = 0;
  if (!detail::make_id(priority::kGuidance, pgn::kGuidanceMachineInfo, destination_address,
                       source_address, can_id)) {
    return detail::encode_error(CodecError::kInvalidAddress);
  }
  CanFrame frame = detail::blank_frame(can_id);
  detail::put_u16_le(frame, 0, raw);
  frame.data[2] =
      static_cast<std::uint8_t>(static_cast<unsigned>(info.mechanical_lockout) |
                                static_cast<unsigned>(info.steering_readiness) << 2 |
                                static_cast<unsigned>(info.steering_input_position) << 4 |
                                static_cast<unsigned>(info.request_reset) << 6);
  frame.data[3] = static_cast<std::uint8_t>(0x1Fu | static_cast<unsigned>(info.limit_status) << 5);
  frame.data[4] = static_cast<std::uint8_t>(info.exit_reason_code |
                                            static_cast<unsigned>(info.remote_engage_switch) << 6);
  return detail::encoded(frame);
}

DecodeResult<GuidanceMachineInfo> decode_guidance_machine_info(const CanFrame& frame) noexcept {
  DecodeResult<GuidanceMachineInfo> result;
  result.error = detail::check_frame(frame, pgn::kGuidanceMachineInfo, result.id);
  if (!result.ok()) return result;
  GuidanceMachineInfo& info = result.message;
  info.estimated_curvature_per_m = decode_curvature(detail::get_u16_le(frame, 0));
  const unsigned b2 = frame.data[2];
  info.mechanical_lockout = static_cast<MechanicalLockout>(b2 & 0x03u);
  info.steering_readiness = static_cast<SteeringReadiness>((b2 >> 2) & 0x03u);
  info.steering_input_position = static_cast<SteeringInputPosition>((b2 >> 4) & 0x03u);
  info.request_reset = static_cast<RequestReset>((b2 >> 6) & 0x03u);
  info.limit_status = static_cast<GuidanceLimitStatus>((frame.data[3] >> 5) & 0x07u);
  info.exit_reason_code = static_cast<std::uint8_t>(frame.data[4] & 0x3Fu);
  info.remote_engage_switch = static_cast<RemoteEngageSwitch>((frame.data[4] >> 6) & 0x03u);
  return result;
}

}  // namespace hitch::vio

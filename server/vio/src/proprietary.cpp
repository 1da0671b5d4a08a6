#include "hitch/vio/proprietary.hpp"

#include "codec_detail.hpp"
#include "hitch/vio/e2e.hpp"

namespace hitch::vio {
namespace {

// Layouts: see proprietary.hpp. Angles int16 LE, 0.0001 rad per bit, raw -15708..15708.
constexpr std::int64_t kAngleRawMax = 15708;

CodecError encode_angle(double angle_rad, CanFrame& frame) noexcept {
  std::int64_t raw = 0;
  const CodecError error =
      detail::quantise(angle_rad, kProprietaryAngleStepRad, 0.0, -kAngleRawMax, kAngleRawMax, raw);
  if (error == CodecError::kNone) {
    detail::put_u16_le(frame, 0, static_cast<std::uint16_t>(static_cast<std::int16_t>(raw)));
  }
  return error;
}

CodecError decode_angle(const CanFrame& frame, double& angle_rad) noexcept {
  const auto raw = static_cast<std::int16_t>(detail::get_u16_le(frame, 0));
  if (raw < -kAngleRawMax || raw > kAngleRawMax) return CodecError::kOutOfRange;
  angle_rad = raw * kProprietaryAngleStepRad;
  return CodecError::kNone;
}

/// Starts a protected frame: blank, with the identifier; kInvalidEnum for counter > 15.
CodecError begin(std::uint32_t pgn, std::uint8_t source_address, std::uint8_t counter,
                 CanFrame& frame) noexcept {
  if (counter > kMaxRollingCounter) return CodecError::kInvalidEnum;
  std::uint32_t can_id = 0;
  if (!detail::make_id(priority::kProprietary, pgn, kGlobalAddress, source_address, can_id)) {
    return CodecError::kInvalidAddress;
  }
  frame = detail::blank_frame(can_id);
  frame.data[6] = static_cast<std::uint8_t>(0xF0u | counter);
  return CodecError::kNone;
}

/// Writes the CRC (byte 7) and wraps the frame.
EncodeResult finish(CanFrame& frame) noexcept {
  frame.data[7] = e2e_crc(frame.id, frame.data);
  return detail::encoded(frame);
}

/// Receive side of the tail: format checks and CRC. Fills `id` and `counter`.
template <class Message>
DecodeResult<Message> open(const CanFrame& frame, std::uint32_t pgn) noexcept {
  DecodeResult<Message> result;
  result.error = detail::check_frame(frame, pgn, result.id);
  if (!result.ok()) return result;
  if (frame.data[7] != e2e_crc(frame.id, frame.data)) {
    result.error = CodecError::kChecksumMismatch;
    return result;
  }
  result.message.counter = static_cast<std::uint8_t>(frame.data[6] & 0x0Fu);
  return result;
}

template <class Enum>
bool fits(Enum value, unsigned bits) noexcept {
  return static_cast<unsigned>(value) < (1u << bits);
}

}  // namespace

EncodeResult encode(const TrailerSteeringCommand& message, std::uint8_t source_address) noexcept {
  if (!fits(message.mode, 2)) return detail::encode_error(CodecError::kInvalidEnum);
  CanFrame frame;
  if (const CodecError e =
          begin(pgn::kTrailerSteeringCommand, source_address, message.counter, frame);
      e != CodecError::kNone) {
    return detail::encode_error(e);
  }
  if (const CodecError e = encode_angle(message.angle_rad, frame); e != CodecError::kNone) {
    return detail::encode_error(e);
  }
  frame.data[2] = static_cast<std::uint8_t>(0xFCu | static_cast<unsigned>(message.mode));
  return finish(frame);
}

EncodeResult encode(const TrailerSteeringFeedback& message, std::uint8_t source_address) noexcept {
  if (!fits(message.mode, 2)) return detail::encode_error(CodecError::kInvalidEnum);
  CanFrame frame;
  if (const CodecError e =
          begin(pgn::kTrailerSteeringFeedback, source_address, message.counter, frame);
      e != CodecError::kNone) {
    return detail::encode_error(e);
  }
  if (const CodecError e = encode_angle(message.angle_rad, frame); e != CodecError::kNone) {
    return detail::encode_error(e);
  }
  frame.data[2] = static_cast<std::uint8_t>(
      0xE0u | static_cast<unsigned>(message.mode) | (message.fault ? 0x04u : 0u) |
      (message.manual_override ? 0x08u : 0u) | (message.at_limit ? 0x10u : 0u));
  frame.data[3] = message.fault_code;
  return finish(frame);
}

EncodeResult encode(const TractorSteeringAngle& message, std::uint8_t source_address) noexcept {
  if (!fits(message.status, 2)) return detail::encode_error(CodecError::kInvalidEnum);
  CanFrame frame;
  if (const CodecError e =
          begin(pgn::kTractorSteeringAngle, source_address, message.counter, frame);
      e != CodecError::kNone) {
    return detail::encode_error(e);
  }
  if (const CodecError e = encode_angle(message.angle_rad, frame); e != CodecError::kNone) {
    return detail::encode_error(e);
  }
  frame.data[2] = static_cast<std::uint8_t>(0xFCu | static_cast<unsigned>(message.status));
  return finish(frame);
}

EncodeResult encode(const ControllerHeartbeat& message, std::uint8_t source_address) noexcept {
  if (message.state > ControllerState::kFault || message.mode > ControlMode::kDistributed) {
    return detail::encode_error(CodecError::kInvalidEnum);
  }
  CanFrame frame;
  if (const CodecError e = begin(pgn::kControllerHeartbeat, source_address, message.counter, frame);
      e != CodecError::kNone) {
    return detail::encode_error(e);
  }
  frame.data[0] = static_cast<std::uint8_t>(message.state);
  frame.data[1] = static_cast<std::uint8_t>(message.mode);
  detail::put_u16_le(frame, 2, message.cycle_count);
  frame.data[4] = message.e2e_error_count;
  frame.data[5] = message.safe_state_reason;
  return finish(frame);
}

DecodeResult<TrailerSteeringCommand> decode_trailer_steering_command(
    const CanFrame& frame) noexcept {
  auto result = open<TrailerSteeringCommand>(frame, pgn::kTrailerSteeringCommand);
  if (!result.ok()) return result;
  if (const CodecError e = decode_angle(frame, result.message.angle_rad); e != CodecError::kNone) {
    return detail::decode_error<TrailerSteeringCommand>(e, result.id);
  }
  result.message.mode = static_cast<TrailerSteerMode>(frame.data[2] & 0x03u);
  return result;
}

DecodeResult<TrailerSteeringFeedback> decode_trailer_steering_feedback(
    const CanFrame& frame) noexcept {
  auto result = open<TrailerSteeringFeedback>(frame, pgn::kTrailerSteeringFeedback);
  if (!result.ok()) return result;
  if (const CodecError e = decode_angle(frame, result.message.angle_rad); e != CodecError::kNone) {
    return detail::decode_error<TrailerSteeringFeedback>(e, result.id);
  }
  const unsigned b2 = frame.data[2];
  result.message.mode = static_cast<TrailerSteerMode>(b2 & 0x03u);
  result.message.fault = (b2 & 0x04u) != 0;
  result.message.manual_override = (b2 & 0x08u) != 0;
  result.message.at_limit = (b2 & 0x10u) != 0;
  result.message.fault_code = frame.data[3];
  return result;
}

DecodeResult<TractorSteeringAngle> decode_tractor_steering_angle(const CanFrame& frame) noexcept {
  auto result = open<TractorSteeringAngle>(frame, pgn::kTractorSteeringAngle);
  if (!result.ok()) return result;
  if (const CodecError e = decode_angle(frame, result.message.angle_rad); e != CodecError::kNone) {
    return detail::decode_error<TractorSteeringAngle>(e, result.id);
  }
  result.message.status = static_cast<AngleSensorStatus>(frame.data[2] & 0x03u);
  return result;
}

DecodeResult<ControllerHeartbeat> decode_controller_heartbeat(const CanFrame& frame) noexcept {
  auto result = open<ControllerHeartbeat>(frame, pgn::kControllerHeartbeat);
  if (!result.ok()) return result;
  if (frame.data[0] > static_cast<std::uint8_t>(ControllerState::kFault) ||
      frame.data[1] > static_cast<std::uint8_t>(ControlMode::kDistributed)) {
    result.error = CodecError::kInvalidEnum;
    return result;
  }
  ControllerHeartbeat& hb = result.message;
  hb.state = static_cast<ControllerState>(frame.data[0]);
  hb.mode = static_cast<ControlMode>(frame.data[1]);
  hb.cycle_count = detail::get_u16_le(frame, 2);
  hb.e2e_error_count = frame.data[4];
  hb.safe_state_reason = frame.data[5];
  return result;
}

}  // namespace hitch::vio

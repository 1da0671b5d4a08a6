#pragma once
/// \file
/// hitch's proprietary frames: what has no standard message (trailer steering command and
/// feedback, a tractor steering-angle sensor, the controller heartbeat).
///
/// All are J1939 Proprietary B (PGNs 0xFF50..0xFF53, PDU2 broadcast, 8 bytes, priority 3; see
/// codec.hpp) and share an end-to-end protection tail (e2e.hpp):
///   byte 6  bits 0-3 rolling counter (0..15, +1 per frame, per message and sender),
///           bits 4-7 reserved (1)
///   byte 7  CRC-8/SAE-J1850 over the 29-bit identifier (4 bytes, little-endian) then bytes 0..6
/// Angles: int16 little-endian, 0.0001 rad per bit, + turns left (hitch::control sign), valid
/// -kMaxProprietaryAngleRad..+kMaxProprietaryAngleRad (raw -15708..15708); other raw values are
/// rejected. Unused bytes are 0xFF. The byte layouts:
///
/// TrailerSteeringCommand, 0xFF50, controller -> trailer ECU, every control period:
///   byte 0-1 commanded trailer steering angle; byte 2 bits 0-1 mode, bits 2-7 reserved (1);
///   byte 3-5 reserved.
/// TrailerSteeringFeedback, 0xFF51, trailer ECU -> controller:
///   byte 0-1 measured trailer steering angle; byte 2 bits 0-1 mode in effect, bit 2 fault,
///   bit 3 manual override, bit 4 at mechanical limit, bits 5-7 reserved (1);
///   byte 3 fault code (0 = none); byte 4-5 reserved.
/// TractorSteeringAngle, 0xFF52, steering-angle sensor -> controller (for tractors that do not
/// report their front-wheel angle):
///   byte 0-1 measured front-wheel angle; byte 2 bits 0-1 sensor status, bits 2-7 reserved (1);
///   byte 3-5 reserved.
/// ControllerHeartbeat, 0xFF53, controller -> all, every control period:
///   byte 0 controller state; byte 1 control mode; byte 2-3 cycle count (uint16 LE, wraps);
///   byte 4 E2E error count (saturates at 255); byte 5 reason guidance last stopped steering
///   (0 = none; kReasonPathComplete, or 1 + the lowest fault bit of a safe state).

#include <cstdint>

#include "hitch/vio/codec.hpp"

namespace hitch::vio {

/// Largest steering angle magnitude the proprietary frames accept, rad (pi/2, raw 15708).
inline constexpr double kMaxProprietaryAngleRad = 1.5708;
/// Angle quantum, rad.
inline constexpr double kProprietaryAngleStepRad = 0.0001;

/// What the trailer steering actuator is asked to do / is doing.
enum class TrailerSteerMode : std::uint8_t {
  kDisengaged = 0,  ///< Not steered by hitch (the trailer ECU's own behaviour applies).
  kSteer = 1,       ///< Follow the commanded angle.
  kHold = 2,        ///< Hold the present angle (the supervisor's safe state).
  kNotAvailable = 3,
};

struct TrailerSteeringCommand {
  double angle_rad = 0.0;  ///< Commanded trailer axle angle, + turns the trailer left.
  TrailerSteerMode mode = TrailerSteerMode::kDisengaged;
  std::uint8_t counter = 0;  ///< Rolling counter 0..15 (RollingCounter, e2e.hpp).
};

struct TrailerSteeringFeedback {
  double angle_rad = 0.0;  ///< Measured trailer axle angle, + left.
  TrailerSteerMode mode = TrailerSteerMode::kNotAvailable;  ///< Mode in effect.
  bool fault = false;            ///< The actuator reports a fault (details in fault_code).
  bool manual_override = false;  ///< An operator overrides the actuator.
  bool at_limit = false;         ///< The axle is at its mechanical limit.
  std::uint8_t fault_code = 0;   ///< Manufacturer fault code, 0 = none.
  std::uint8_t counter = 0;
};

/// Health of a steering-angle sensor.
enum class AngleSensorStatus : std::uint8_t {
  kOk = 0,
  kNotCalibrated = 1,
  kError = 2,
  kNotAvailable = 3,
};

struct TractorSteeringAngle {
  double angle_rad = 0.0;  ///< Measured front-wheel angle delta_t, + turns the tractor left.
  AngleSensorStatus status = AngleSensorStatus::kNotAvailable;
  std::uint8_t counter = 0;
};

enum class ControllerState : std::uint8_t {
  kInitialising = 0,
  kStandby = 1,    ///< Running, not steering.
  kEngaged = 2,    ///< Steering.
  kSafeState = 3,  ///< Steering held after a fault; needs an explicit re-engage.
  kFault = 4,
};

enum class ControlMode : std::uint8_t {
  kOff = 0,
  kCentralized = 1,
  kDecentralized = 2,
  kDistributed = 3,
};

/// ControllerHeartbeat::safe_state_reason when guidance handed the steering back at the end of an
/// open path (state standby). The other values: 0 none, and in the safe state 1 + the index of
/// the lowest fault bit that tripped it (1..32, hitch::runtime::fault; deploy/hitch.dbc names
/// them). 128 keeps it clear of every fault code.
inline constexpr std::uint8_t kReasonPathComplete = 128;

struct ControllerHeartbeat {
  ControllerState state = ControllerState::kInitialising;
  ControlMode mode = ControlMode::kOff;
  std::uint16_t cycle_count = 0;     ///< Control cycles, wraps at 65536.
  std::uint8_t e2e_error_count = 0;  ///< Counter/checksum errors seen, saturating.
  /// Why guidance last stopped steering: 0 none, 1 + the lowest trip fault bit in the safe
  /// state, kReasonPathComplete in standby after the end of the path.
  std::uint8_t safe_state_reason = 0;
  std::uint8_t counter = 0;
};

/// Encoders: `source_address` is the sender. Errors: kNotFinite, kOutOfRange (angle beyond
/// kMaxProprietaryAngleRad), kInvalidEnum (enumerator out of its field, counter > 15).
/// Real-time safe: no allocation, no exceptions.
[[nodiscard]] EncodeResult encode(const TrailerSteeringCommand& message,
                                  std::uint8_t source_address) noexcept;
[[nodiscard]] EncodeResult encode(const TrailerSteeringFeedback& message,
                                  std::uint8_t source_address) noexcept;
[[nodiscard]] EncodeResult encode(const TractorSteeringAngle& message,
                                  std::uint8_t source_address) noexcept;
[[nodiscard]] EncodeResult encode(const ControllerHeartbeat& message,
                                  std::uint8_t source_address) noexcept;

/// Decoders: check the frame format, the CRC (kChecksumMismatch) and the ranges (kOutOfRange
/// for angles, kInvalidEnum for an undefined state). They do not check the rolling counter:
/// pass every received frame through an E2eChecker first.
[[nodiscard]] DecodeResult<TrailerSteeringCommand> decode_trailer_steering_command(
    const CanFrame& frame) noexcept;
[[nodiscard]] DecodeResult<TrailerSteeringFeedback> decode_trailer_steering_feedback(
    const CanFrame& frame) noexcept;
[[nodiscard]] DecodeResult<TractorSteeringAngle> decode_tractor_steering_angle(
    const CanFrame& frame) noexcept;
[[nodiscard]] DecodeResult<ControllerHeartbeat> decode_controller_heartbeat(
    const CanFrame& frame) noexcept;

}  // namespace hitch::vio

#pragma once
/// \file
/// ISO 11783-7 agricultural guidance messages between this controller and the tractor.
///
/// Sources for the layouts: the ISOBUS data dictionary (isobus.net, PGN 44032 "Agricultural
/// Guidance Machine Info": SPN 5238 bytes 1-2, SPN 5243 at 3.1, 5242 at 3.3, 5241 at 3.5, 5240 at
/// 3.7, 5726 at 4.6, 5725 at 5.1, 9726 at 5.7; PGN 44288 command: SPN 5237 curvature bytes 1-2,
/// SPN 5239 command status at 3.1), cross-checked with the open AgIsoStack++ implementation
/// (isobus/src/isobus_guidance_interface.cpp) and Danfoss' PVED-CL protocol manual (11079551).
/// Positions "byte.bit" are 1-based as in J1939; the tables below use 0-based bytes.
///
/// Curvature: uint16 little-endian, 0.25 km^-1 per bit, offset -8032 km^-1, valid raw 0..0xFAFF
/// (-8032..8031.75 km^-1), 0xFE00.. "error", 0xFF00.. "not available" (J1939-71 ranges). On the
/// wire, curvature is positive when the machine drives forward and turns to the driver's RIGHT
/// (ISO 11783-7, as documented in AgIsoStack++). hitch's convention is the opposite (+ turns left,
/// counter-clockwise yaw, hitch::control): the structs below use hitch's sign and the codec
/// flips it.
///
/// Guidance System Command, PGN 0xAD00 (PDU1, DA = the steering ECU), 8 bytes:
///   byte 0-1  commanded curvature (see above)
///   byte 2    bits 0-1 curvature command status, bits 2-7 reserved (1)
///   byte 3-7  reserved (0xFF)
/// Guidance Machine Info, PGN 0xAC00 (PDU1, DA = the guidance system or global), 8 bytes:
///   byte 0-1  estimated curvature
///   byte 2    bits 0-1 mechanical system lockout, 2-3 steering system readiness,
///             4-5 steering input position status, 6-7 request reset command status
///   byte 3    bits 0-4 reserved (1), bits 5-7 guidance limit status
///   byte 4    bits 0-5 command exit/reason code, bits 6-7 remote engage switch status
///   byte 5-7  reserved (0xFF)

#include <cstdint>
#include <optional>

#include "hitch/vio/codec.hpp"

namespace hitch::vio {

/// Curvature range the guidance messages carry, 1/m, hitch sign (+ left): the wire's
/// -8032..8031.75 km^-1 (+ right) flipped. Magnitudes up to kMaxGuidanceCurvaturePerM are always
/// representable.
inline constexpr double kMinGuidanceCurvaturePerM = -8.03175;
inline constexpr double kMaxGuidanceCurvaturePerM = 8.032;
/// Curvature quantum, 1/m (0.25 km^-1).
inline constexpr double kGuidanceCurvatureStepPerM = 0.00025;

/// Curvature of the tractor's rear-axle path for a front-wheel angle: kappa = tan(delta_t) / L_t
/// (kinematic single-track model, hitch::control sign: + left). NaN when the inputs are not
/// finite, wheelbase_m <= 0 or |steer_rad| >= pi/2; the encoders reject NaN.
[[nodiscard]] double curvature_per_m_from_steer(double steer_rad, double wheelbase_m) noexcept;

/// Inverse of curvature_per_m_from_steer: delta_t = atan(kappa * L_t), radians in (-pi/2, pi/2).
/// NaN when the inputs are not finite or wheelbase_m <= 0.
[[nodiscard]] double steer_rad_from_curvature(double curvature_per_m, double wheelbase_m) noexcept;

/// SPN 5239: whether the guidance system intends to steer with this command. isobus.net lists
/// value 2 as reserved, AgIsoStack++ as "error"; hitch never sends it.
enum class CurvatureCommandStatus : std::uint8_t {
  kNotIntendedToSteer = 0,
  kIntendedToSteer = 1,
  kError = 2,
  kNotAvailable = 3,
};

/// Guidance System Command, guidance system -> steering ECU, every 100 ms.
struct GuidanceSystemCommand {
  /// Commanded curvature, 1/m, + turns left (hitch sign); nullopt sends "not available".
  std::optional<double> curvature_per_m = 0.0;
  CurvatureCommandStatus status = CurvatureCommandStatus::kNotIntendedToSteer;
};

/// SPN 5243: the operator's lockout switch that disables automatic steering.
enum class MechanicalLockout : std::uint8_t { kNotActive = 0, kActive = 1, kError = 2, kNA = 3 };
/// SPN 5242: the steering system is free of faults that would preclude guidance.
enum class SteeringReadiness : std::uint8_t { kNotReady = 0, kReady = 1, kError = 2, kNA = 3 };
/// SPN 5241: steering input (e.g. the steering wheel) in a position that allows guidance.
enum class SteeringInputPosition : std::uint8_t {
  kIncorrect = 0,
  kCorrect = 1,
  kError = 2,
  kNA = 3,
};
/// SPN 5240: the steering ECU asks the guidance system to go to "not intended to steer".
enum class RequestReset : std::uint8_t { kNotRequired = 0, kRequired = 1, kError = 2, kNA = 3 };
/// SPN 9726: state of the remote engage switch.
enum class RemoteEngageSwitch : std::uint8_t { kOff = 0, kOn = 1, kError = 2, kNA = 3 };
/// SPN 5726 (3 bits): limits on persistent guidance commands; 4 and 5 are reserved.
enum class GuidanceLimitStatus : std::uint8_t {
  kNotLimited = 0,
  kOperatorLimited = 1,  ///< Request cannot be implemented (operator limited/controlled).
  kLimitedHigh = 2,      ///< Only lower command values change anything.
  kLimitedLow = 3,       ///< Only higher command values change anything.
  kNonRecoverableFault = 6,
  kNotAvailable = 7,
};
/// SPN 5725 (6 bits): why remote commands are not accepted; 0 = all clear, 63 = not available.
inline constexpr std::uint8_t kExitReasonNotAvailable = 63;

/// Guidance Machine Info, steering ECU -> guidance system, every 100 ms.
struct GuidanceMachineInfo {
  /// Estimated curvature, 1/m, + turns left (hitch sign); nullopt = "not available"/"error".
  std::optional<double> estimated_curvature_per_m;
  MechanicalLockout mechanical_lockout = MechanicalLockout::kNA;
  SteeringReadiness steering_readiness = SteeringReadiness::kNA;
  SteeringInputPosition steering_input_position = SteeringInputPosition::kNA;
  RequestReset request_reset = RequestReset::kNA;
  GuidanceLimitStatus limit_status = GuidanceLimitStatus::kNotAvailable;
  std::uint8_t exit_reason_code = kExitReasonNotAvailable;  ///< 0..63.
  RemoteEngageSwitch remote_engage_switch = RemoteEngageSwitch::kNA;
};

/// Encodes a command from `source_address` to `destination_address` (the steering ECU, or
/// kGlobalAddress). Errors: kNotFinite, kOutOfRange (|curvature| beyond the wire range),
/// kInvalidEnum. Real-time safe: no allocation, no exceptions.
[[nodiscard]] EncodeResult encode(const GuidanceSystemCommand& command, std::uint8_t source_address,
                                  std::uint8_t destination_address) noexcept;

/// Decodes PGN 0xAD00. A raw curvature in the error/not-available ranges gives nullopt.
[[nodiscard]] DecodeResult<GuidanceSystemCommand> decode_guidance_system_command(
    const CanFrame& frame) noexcept;

/// Encodes machine info. Errors: kNotFinite, kOutOfRange, kInvalidEnum (exit reason > 63 or an
/// enumerator wider than its field). Real-time safe.
[[nodiscard]] EncodeResult encode(const GuidanceMachineInfo& info, std::uint8_t source_address,
                                  std::uint8_t destination_address) noexcept;

/// Decodes PGN 0xAC00. A raw curvature in the error/not-available ranges gives nullopt; reserved
/// limit-status values (4, 5) are passed through as they are.
[[nodiscard]] DecodeResult<GuidanceMachineInfo> decode_guidance_machine_info(
    const CanFrame& frame) noexcept;

}  // namespace hitch::vio

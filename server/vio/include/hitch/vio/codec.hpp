#pragma once
/// \file
/// What every message codec shares: result types, the PGNs and the default bus addresses.
///
/// The codec is pure: encode_* and decode_* functions take and return values, never allocate,
/// never throw, never log, and are safe to call from the control loop. An encoder never writes
/// a NaN, an infinity or an out-of-range value into a frame: it returns an error instead and
/// the frame must not be sent. A decoder checks the frame format (extended id, not remote,
/// DLC 8, PGN), the value ranges and, for hitch's proprietary frames, the checksum. Rolling
/// counters are checked by the stateful E2eChecker (e2e.hpp). Decoders accept any source
/// address and return it in DecodeResult::id: the caller must compare it with the configured
/// BusAddresses (e.g. to tell the tractor's GNSS from the trailer's, or to ignore a stranger).
///
/// Every frame is described in deploy/hitch.dbc, and tests/vio/test_dbc.cpp decodes frames made
/// here with an independent decoder (canmatrix) using that file.

#include <cstdint>
#include <string_view>

#include "hitch/vio/can_frame.hpp"
#include "hitch/vio/j1939.hpp"

namespace hitch::vio {

/// Why an encode or a decode failed.
enum class CodecError : std::uint8_t {
  kNone = 0,
  kNotFinite,         ///< Encode: a NaN or infinite input.
  kOutOfRange,        ///< Encode: an input outside the signal's range. Decode: likewise.
  kInvalidEnum,       ///< An enumerator or small integer outside its field's defined values.
  kInvalidAddress,    ///< Encode: an identifier that J1939 cannot represent.
  kNotExtended,       ///< Decode: an 11-bit identifier.
  kRemoteFrame,       ///< Decode: a remote transmission request.
  kWrongPgn,          ///< Decode: the frame carries another parameter group.
  kWrongLength,       ///< Decode: DLC is not 8.
  kNotAvailable,      ///< Decode: a required value is J1939's "not available" or "error".
  kChecksumMismatch,  ///< Decode: the CRC of a proprietary frame does not match.
};

/// Static name of an error, for logs and test messages.
[[nodiscard]] std::string_view to_string(CodecError error) noexcept;

/// Result of an encoder: a frame ready to send, or the reason why there is none.
struct EncodeResult {
  CanFrame frame{};  ///< Zeroed (dlc 0) when error != kNone: never send it then.
  CodecError error = CodecError::kNone;
  [[nodiscard]] bool ok() const noexcept { return error == CodecError::kNone; }
};

/// Result of a decoder: the message and the identifier it came with, or the reason.
template <class Message>
struct DecodeResult {
  Message message{};  ///< Default values when error != kNone (and id may be partial).
  J1939Id id{};       ///< Priority, PGN, destination and source address of the frame.
  CodecError error = CodecError::kNone;
  [[nodiscard]] bool ok() const noexcept { return error == CodecError::kNone; }
};

/// Parameter group numbers.
namespace pgn {
/// ISO 11783-7 Agricultural Guidance System Command (PDU1, default priority 3).
inline constexpr std::uint32_t kGuidanceSystemCommand = 0xAD00;  // 44288
/// ISO 11783-7 Agricultural Guidance Machine Info (PDU1, default priority 3).
inline constexpr std::uint32_t kGuidanceMachineInfo = 0xAC00;  // 44032
/// NMEA 2000 Position, Rapid Update (PDU2, default priority 2).
inline constexpr std::uint32_t kPositionRapidUpdate = 0x1F801;  // 129025
/// hitch's proprietary frames: J1939 Proprietary B (PDU2, PGNs 0xFF00..0xFFFF, J1939-21), one
/// group extension per message so that each has its own identifier (DBC tools and receive filters
/// tell them apart without a multiplexer byte). The group extensions 0x50..0x53 are our choice.
inline constexpr std::uint32_t kTrailerSteeringCommand = 0xFF50;   // 65360
inline constexpr std::uint32_t kTrailerSteeringFeedback = 0xFF51;  // 65361
inline constexpr std::uint32_t kTractorSteeringAngle = 0xFF52;     // 65362
inline constexpr std::uint32_t kControllerHeartbeat = 0xFF53;      // 65363
}  // namespace pgn

/// Default priorities (ISO 11783-7 and NMEA 2000 defaults; 3 for our steering frames).
namespace priority {
inline constexpr std::uint8_t kGuidance = 3;
inline constexpr std::uint8_t kPositionRapidUpdate = 2;
inline constexpr std::uint8_t kProprietary = 3;
}  // namespace priority

/// Default source addresses on the implement bus. These are hitch's defaults, not claimed with
/// the ISO 11783-5 address claim: they must match the vehicle (configurable in the app), and
/// deploy/hitch.dbc is written for them. 0x13 is J1939's preferred address of a steering
/// controller; 0x80.. lie in the self-configurable range 128..247.
struct BusAddresses {
  std::uint8_t controller = 0x80;        ///< This program: guidance commands, heartbeat.
  std::uint8_t tractor_steering = 0x13;  ///< Tractor steering ECU: receives the guidance command.
  std::uint8_t trailer_steering = 0x81;  ///< Trailer steering ECU: command in, feedback out.
  std::uint8_t steering_angle_sensor = 0x82;  ///< Add-on tractor steering-angle sensor.
  std::uint8_t tractor_gnss = 0x1C;           ///< Tractor GNSS receiver (position rapid update).
  std::uint8_t trailer_gnss = 0x1D;           ///< Trailer GNSS receiver.
};

}  // namespace hitch::vio

#pragma once
/// \file
/// NMEA 2000 PGN 129025 "Position, Rapid Update" from the tractor's and the trailer's GNSS.
///
/// Layout (NMEA 2000 Appendix B as published by the canboat project, pgns.json "positionRapid"
/// and ISO 11783-7 which adopts it): single frame, PDU2 (DP 1, PF 0xF8, PS 0x01), default
/// priority 2, 8 bytes:
///   byte 0-3  latitude,  int32 little-endian, 1e-7 deg per bit, + north, range -90..90
///   byte 4-7  longitude, int32 little-endian, 1e-7 deg per bit, + east,  range -180..180
/// 0x7FFFFFFF is "not available". The two receivers are told apart by source address
/// (BusAddresses::tractor_gnss / trailer_gnss).

#include <cstdint>

#include "hitch/vio/codec.hpp"

namespace hitch::vio {

/// One position fix, WGS84 degrees.
struct PositionRapidUpdate {
  double latitude_deg = 0.0;   ///< -90..90, + north.
  double longitude_deg = 0.0;  ///< -180..180, + east.
};

/// Encodes a position from `source_address`. Errors: kNotFinite, kOutOfRange. Real-time safe.
[[nodiscard]] EncodeResult encode(const PositionRapidUpdate& position,
                                  std::uint8_t source_address) noexcept;

/// Decodes PGN 129025. Errors: frame format, kNotAvailable (0x7FFFFFFF in either field),
/// kOutOfRange (|lat| > 90 or |lon| > 180). The sender is in the result's id.source_address.
[[nodiscard]] DecodeResult<PositionRapidUpdate> decode_position_rapid_update(
    const CanFrame& frame) noexcept;

}  // namespace hitch::vio

#pragma once
/// \file
/// Private helpers of the codec: byte packing, quantisation with range checks, frame checks.
/// Everything is noexcept and allocation-free.

#include <cmath>
#include <cstdint>

#include "hitch/vio/codec.hpp"

namespace hitch::vio::detail {

inline void put_u16_le(CanFrame& frame, int byte, std::uint16_t value) noexcept {
  frame.data[byte] = static_cast<std::uint8_t>(value & 0xFFu);
  frame.data[byte + 1] = static_cast<std::uint8_t>(value >> 8);
}

inline std::uint16_t get_u16_le(const CanFrame& frame, int byte) noexcept {
  return static_cast<std::uint16_t>(frame.data[byte] | (frame.data[byte + 1] << 8));
}

inline void put_u32_le(CanFrame& frame, int byte, std::uint32_t value) noexcept {
  for (int i = 0; i < 4; ++i) frame.data[byte + i] = static_cast<std::uint8_t>(value >> (8 * i));
}

inline std::uint32_t get_u32_le(const CanFrame& frame, int byte) noexcept {
  std::uint32_t value = 0;
  for (int i = 0; i < 4; ++i) value |= static_cast<std::uint32_t>(frame.data[byte + i]) << (8 * i);
  return value;
}

/// raw = round((value - offset) / scale), checked against [raw_min, raw_max] (inclusive).
/// Returns kNotFinite or kOutOfRange without touching `raw`.
inline CodecError quantise(double value, double scale, double offset, std::int64_t raw_min,
                           std::int64_t raw_max, std::int64_t& raw) noexcept {
  if (!std::isfinite(value)) return CodecError::kNotFinite;
  const double scaled = std::nearbyint((value - offset) / scale);
  // Compare as doubles first: huge finite inputs must not overflow the integer conversion.
  if (!(scaled >= static_cast<double>(raw_min) && scaled <= static_cast<double>(raw_max))) {
    return CodecError::kOutOfRange;
  }
  raw = static_cast<std::int64_t>(scaled);
  return CodecError::kNone;
}

/// A blank 8-byte extended data frame: every byte 0xFF (J1939's "not available"/reserved).
inline CanFrame blank_frame(std::uint32_t can_id) noexcept {
  CanFrame frame;
  frame.id = can_id;
  frame.extended = true;
  frame.remote = false;
  frame.dlc = 8;
  frame.data.fill(0xFF);
  return frame;
}

/// Identifier for (priority, pgn, destination, source); false when J1939 cannot represent it.
inline bool make_id(std::uint8_t prio, std::uint32_t pgn, std::uint8_t destination,
                    std::uint8_t source, std::uint32_t& can_id) noexcept {
  const auto id = encode_id(J1939Id{prio, pgn, destination, source});
  if (!id) return false;
  can_id = *id;
  return true;
}

/// Common receive checks: extended, data frame, DLC 8, the expected PGN. Fills `id`.
inline CodecError check_frame(const CanFrame& frame, std::uint32_t expected_pgn,
                              J1939Id& id) noexcept {
  if (!frame.extended) return CodecError::kNotExtended;
  if (frame.remote) return CodecError::kRemoteFrame;
  id = decode_id(frame.id);
  if (id.pgn != expected_pgn) return CodecError::kWrongPgn;
  if (frame.dlc != 8) return CodecError::kWrongLength;
  return CodecError::kNone;
}

inline EncodeResult encode_error(CodecError error) noexcept {
  EncodeResult result;
  result.error = error;
  return result;
}

inline EncodeResult encoded(const CanFrame& frame) noexcept {
  EncodeResult result;
  result.frame = frame;
  return result;
}

template <class Message>
DecodeResult<Message> decode_error(CodecError error, const J1939Id& id) noexcept {
  DecodeResult<Message> result;
  result.id = id;
  result.error = error;
  return result;
}

}  // namespace hitch::vio::detail

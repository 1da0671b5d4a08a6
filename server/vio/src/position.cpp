#include "hitch/vio/position.hpp"

#include "codec_detail.hpp"

namespace hitch::vio {
namespace {

// NMEA 2000 PGN 129025: int32 little-endian, 1e-7 deg per bit; 0x7FFFFFFF = not available.
constexpr double kDegPerBit = 1e-7;
constexpr std::int64_t kLatitudeRawMax = 900'000'000;
constexpr std::int64_t kLongitudeRawMax = 1'800'000'000;
constexpr std::uint32_t kNotAvailable = 0x7FFFFFFF;

}  // namespace

EncodeResult encode(const PositionRapidUpdate& position, std::uint8_t source_address) noexcept {
  std::int64_t lat_raw = 0;
  std::int64_t lon_raw = 0;
  if (const CodecError e = detail::quantise(position.latitude_deg, kDegPerBit, 0.0,
                                            -kLatitudeRawMax, kLatitudeRawMax, lat_raw);
      e != CodecError::kNone) {
    return detail::encode_error(e);
  }
  if (const CodecError e = detail::quantise(position.longitude_deg, kDegPerBit, 0.0,
                                            -kLongitudeRawMax, kLongitudeRawMax, lon_raw);
      e != CodecError::kNone) {
    return detail::encode_error(e);
  }
  std::uint32_t can_id = 0;
  if (!detail::make_id(priority::kPositionRapidUpdate, pgn::kPositionRapidUpdate, kGlobalAddress,
                       source_address, can_id)) {
    return detail::encode_error(CodecError::kInvalidAddress);
  }
  CanFrame frame = detail::blank_frame(can_id);
  detail::put_u32_le(frame, 0, static_cast<std::uint32_t>(static_cast<std::int32_t>(lat_raw)));
  detail::put_u32_le(frame, 4, static_cast<std::uint32_t>(static_cast<std::int32_t>(lon_raw)));
  return detail::encoded(frame);
}

DecodeResult<PositionRapidUpdate> decode_position_rapid_update(const CanFrame& frame) noexcept {
  DecodeResult<PositionRapidUpdate> result;
  result.error = detail::check_frame(frame, pgn::kPositionRapidUpdate, result.id);
  if (!result.ok()) return result;
  const std::uint32_t lat_bits = detail::get_u32_le(frame, 0);
  const std::uint32_t lon_bits = detail::get_u32_le(frame, 4);
  if (lat_bits == kNotAvailable || lon_bits == kNotAvailable) {
    return detail::decode_error<PositionRapidUpdate>(CodecError::kNotAvailable, result.id);
  }
  const auto lat_raw = static_cast<std::int32_t>(lat_bits);
  const auto lon_raw = static_cast<std::int32_t>(lon_bits);
  if (lat_raw < -kLatitudeRawMax || lat_raw > kLatitudeRawMax || lon_raw < -kLongitudeRawMax ||
      lon_raw > kLongitudeRawMax) {
    return detail::decode_error<PositionRapidUpdate>(CodecError::kOutOfRange, result.id);
  }
  // Division by the exact 1e7 rounds once, unlike a multiplication by the inexact 1e-7.
  result.message.latitude_deg = lat_raw / 1e7;
  result.message.longitude_deg = lon_raw / 1e7;
  return result;
}

}  // namespace hitch::vio

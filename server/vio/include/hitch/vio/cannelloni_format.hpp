#pragma once
/// \file
/// The cannelloni UDP/SCTP data format, version 2, so that a stock cannelloni
/// (github.com/mguentner/cannelloni, a SocketCAN-over-Ethernet tunnel) on a vehicle PC can
/// bridge our UDP transport to a physical bus. Source: mguentner/cannelloni doc/udp_format.md,
/// cannelloni.h (CANNELLONI_FRAME_VERSION 2, `enum op_codes {DATA, ACK, NACK}`, packed
/// CannelloniDataPacket of 5 bytes) and parser.cpp (parseFrames/buildPacket). Everything is
/// big-endian (network order):
///
///   header:    u8 version (= 2) | u8 op_code (DATA = 0) | u8 seq_no | u16 count
///   per frame: u32 can_id (Linux can_id incl. CAN_EFF/RTR/ERR flags) | u8 len
///              | [u8 flags, only if len & 0x80: a CAN FD frame] | data[len & 0x7F]
///
/// RTR frames carry `len` (the requested length) but no data bytes (parser.cpp skips them).
/// Pure functions: no socket, no allocation.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "hitch/vio/can_frame.hpp"

namespace hitch::vio {

inline constexpr std::uint8_t kCannelloniVersion = 2;
inline constexpr std::uint8_t kCannelloniOpData = 0;
inline constexpr std::size_t kCannelloniHeaderSize = 5;
inline constexpr std::size_t kCannelloniFrameBaseSize = 5;  ///< can_id + len
inline constexpr std::uint8_t kCannelloniFdFlag = 0x80;     ///< In `len`: a CAN FD frame.
/// Largest encoding of one classic frame.
inline constexpr std::size_t kCannelloniMaxFrameSize = kCannelloniFrameBaseSize + kCanMaxDlc;

/// Write a DATA datagram holding `frames` into `out`. Returns the bytes written, or 0 if `out`
/// is too small or a frame is invalid (dlc > 8). Precondition: frames.size() <= 65535.
[[nodiscard]] std::size_t encode_cannelloni(std::span<const CanFrame> frames, std::uint8_t seq_no,
                                            std::span<std::uint8_t> out) noexcept;

enum class CannelloniStatus : std::uint8_t {
  kOk,            ///< open(): header valid. next(): `out` holds a data/remote frame.
  kErrorFrame,    ///< next(): a Linux error frame; class bits in `error_class`, payload in out.
  kSkippedCanFd,  ///< next(): a CAN FD frame, which CanFrame cannot hold; skipped.
  kTooShort,      ///< open(): fewer than 5 bytes.
  kBadVersion,    ///< open(): version != 2.
  kBadOpCode,     ///< open(): not DATA (ACK/NACK belong to cannelloni's SCTP/TCP modes).
  kTruncated,     ///< next(): the datagram ends inside a frame, or count exceeds its content.
  kBadLength,     ///< next(): classic frame with len > 8 or FD frame with len > 64.
};

[[nodiscard]] std::string_view to_string(CannelloniStatus status) noexcept;

/// Iterates over the frames of one datagram without copying it. The datagram must outlive
/// the reader's use.
class CannelloniReader {
 public:
  /// Validate the header. On kOk, seq_no() and count() are valid and next() may be called.
  CannelloniStatus open(std::span<const std::uint8_t> datagram) noexcept;

  /// Decode the next frame; after kTruncated/kBadLength the reader is done().
  CannelloniStatus next(CanFrame& out, std::uint32_t& error_class) noexcept;

  [[nodiscard]] bool done() const noexcept { return remaining_ == 0; }
  [[nodiscard]] std::uint8_t seq_no() const noexcept { return seq_no_; }
  [[nodiscard]] std::uint16_t count() const noexcept { return count_; }

 private:
  std::span<const std::uint8_t> data_;
  std::size_t pos_ = 0;
  std::uint16_t count_ = 0;
  std::uint16_t remaining_ = 0;
  std::uint8_t seq_no_ = 0;
};

}  // namespace hitch::vio

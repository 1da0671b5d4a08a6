#pragma once
/// \file
/// One CAN 2.0 frame as a plain value: what the codec produces and consumes and what every
/// transport carries. The kernel's `struct can_frame` stays inside the transports.

#include <array>
#include <cstdint>

namespace hitch::vio {

/// Largest classic-CAN payload, bytes.
inline constexpr int kCanMaxDlc = 8;

struct CanFrame {
  /// Identifier: 29 bits when `extended` (J1939: priority, PGN, source address), else 11 bits.
  std::uint32_t id = 0;
  bool extended = true;
  bool remote = false;   ///< Remote transmission request (no payload).
  std::uint8_t dlc = 0;  ///< Payload length, 0..8 bytes.
  std::array<std::uint8_t, kCanMaxDlc> data{};
  /// Receive time, ns on CLOCK_MONOTONIC (kernel timestamp where the transport has one); 0 for
  /// frames built to be sent.
  std::int64_t timestamp_ns = 0;

  friend bool operator==(const CanFrame& a, const CanFrame& b) noexcept {
    return a.id == b.id && a.extended == b.extended && a.remote == b.remote && a.dlc == b.dlc &&
           a.data == b.data;  // timestamps are not part of a frame's identity
  }
};

}  // namespace hitch::vio

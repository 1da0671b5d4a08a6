#pragma once
/// \file
/// Our own encoding of the Linux `struct can_frame` (include/uapi/linux/can.h), so the socketpair
/// transport carries exactly the 16 bytes CAN_RAW carries, without a kernel header in our public
/// API. Layout (host byte order, like the kernel):
///
///   offset 0  u32 can_id   bits 0..28 identifier, bit 29 CAN_ERR_FLAG, bit 30 CAN_RTR_FLAG,
///                          bit 31 CAN_EFF_FLAG (29-bit identifier)
///   offset 4  u8  len      payload length 0..8 (the requested length for RTR frames)
///   offset 5  u8  __pad, offset 6 u8 __res0, offset 7 u8 len8_dlc (all written 0)
///   offset 8  u8  data[8]  payload; bytes past `len` written 0
///
/// The SocketCAN transport static_asserts this against <linux/can.h>.

#include <array>
#include <cstdint>
#include <span>
#include <string_view>

#include "hitch/vio/can_frame.hpp"
#include "hitch/vio/transport.hpp"

namespace hitch::vio {

inline constexpr std::size_t kLinuxCanFrameSize = 16;      ///< sizeof(struct can_frame), CAN_MTU.
inline constexpr std::uint32_t kCanEffFlag = 0x80000000u;  ///< CAN_EFF_FLAG: 29-bit id.
inline constexpr std::uint32_t kCanRtrFlag = 0x40000000u;  ///< CAN_RTR_FLAG: remote request.
inline constexpr std::uint32_t kCanErrFlag = 0x20000000u;  ///< CAN_ERR_FLAG: error frame.
inline constexpr std::uint32_t kCanEffMask = 0x1FFFFFFFu;  ///< CAN_EFF_MASK.
inline constexpr std::uint32_t kCanSffMask = 0x000007FFu;  ///< CAN_SFF_MASK.
inline constexpr std::uint32_t kCanErrMask = 0x1FFFFFFFu;  ///< CAN_ERR_MASK: error class bits.

/// Error classes in an error frame's can_id (include/uapi/linux/can/error.h).
namespace can_err {
inline constexpr std::uint32_t kTxTimeout = 0x001;
inline constexpr std::uint32_t kLostArbitration = 0x002;
inline constexpr std::uint32_t kController = 0x004;  ///< details in data[1]
inline constexpr std::uint32_t kProtocol = 0x008;
inline constexpr std::uint32_t kTransceiver = 0x010;
inline constexpr std::uint32_t kNoAck = 0x020;
inline constexpr std::uint32_t kBusOff = 0x040;
inline constexpr std::uint32_t kBusError = 0x080;
inline constexpr std::uint32_t kRestarted = 0x100;
inline constexpr std::uint32_t kCounters = 0x200;  ///< TX/RX error counters in data[6], data[7]
// data[1] for kController:
inline constexpr std::uint8_t kCtrlRxOverflow = 0x01;
inline constexpr std::uint8_t kCtrlTxOverflow = 0x02;
inline constexpr std::uint8_t kCtrlRxWarning = 0x04;
inline constexpr std::uint8_t kCtrlTxWarning = 0x08;
inline constexpr std::uint8_t kCtrlRxPassive = 0x10;
inline constexpr std::uint8_t kCtrlTxPassive = 0x20;
inline constexpr std::uint8_t kCtrlActive = 0x40;
}  // namespace can_err

using LinuxCanBytes = std::array<std::uint8_t, kLinuxCanFrameSize>;

/// Encode a data/remote frame. Precondition: detail::is_valid_frame(frame).
[[nodiscard]] LinuxCanBytes encode_linux_can_frame(const CanFrame& frame) noexcept;

/// Encode an error frame (what the kernel delivers with CAN_RAW_ERR_FILTER): can_id =
/// CAN_ERR_FLAG | error_class, len 8. Used by fakes to inject bus faults.
[[nodiscard]] LinuxCanBytes encode_linux_error_frame(
    std::uint32_t error_class, const std::array<std::uint8_t, 8>& data) noexcept;

enum class LinuxFrameKind : std::uint8_t { kData, kError, kMalformed };

/// Decode 16 bytes. kData fills `out` (timestamp untouched); kError leaves the error class in
/// `error_class` and the payload in `out.data`; kMalformed for len > 8 or a wrong size.
[[nodiscard]] LinuxFrameKind decode_linux_can_frame(std::span<const std::uint8_t> bytes,
                                                    CanFrame& out,
                                                    std::uint32_t& error_class) noexcept;

/// What an error frame means for the bus state.
struct ErrorFrameInfo {
  BusState state = BusState::kErrorActive;  ///< State after this frame.
  std::string_view description;             ///< Static text for the most severe condition.
};

/// Pure: interpret an error frame given the current state. Bus-off dominates; "restarted" or
/// "back to error active" return to kErrorActive; controller warning/passive bits raise the
/// state; other classes (protocol, ACK, arbitration) leave it unchanged.
[[nodiscard]] ErrorFrameInfo decode_error_frame(std::uint32_t error_class,
                                                const std::array<std::uint8_t, 8>& data,
                                                BusState current) noexcept;

}  // namespace hitch::vio

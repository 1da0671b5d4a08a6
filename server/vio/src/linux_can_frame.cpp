#include "hitch/vio/linux_can_frame.hpp"

#include <cstring>

namespace hitch::vio {

LinuxCanBytes encode_linux_can_frame(const CanFrame& frame) noexcept {
  LinuxCanBytes b{};
  std::uint32_t can_id =
      frame.extended ? (frame.id & kCanEffMask) | kCanEffFlag : (frame.id & kCanSffMask);
  if (frame.remote) can_id |= kCanRtrFlag;
  std::memcpy(b.data(), &can_id, sizeof can_id);  // host order, as the kernel's canid_t
  const std::uint8_t len = frame.dlc <= kCanMaxDlc ? frame.dlc : kCanMaxDlc;
  b[4] = len;
  // RTR frames carry no payload on the bus; keep the data bytes zero so equal frames encode
  // to equal bytes.
  if (!frame.remote) std::memcpy(b.data() + 8, frame.data.data(), len);
  return b;
}

LinuxCanBytes encode_linux_error_frame(std::uint32_t error_class,
                                       const std::array<std::uint8_t, 8>& data) noexcept {
  LinuxCanBytes b{};
  const std::uint32_t can_id = kCanErrFlag | (error_class & kCanErrMask);
  std::memcpy(b.data(), &can_id, sizeof can_id);
  b[4] = 8;  // the kernel's CAN_ERR_DLC
  std::memcpy(b.data() + 8, data.data(), data.size());
  return b;
}

LinuxFrameKind decode_linux_can_frame(std::span<const std::uint8_t> bytes, CanFrame& out,
                                      std::uint32_t& error_class) noexcept {
  if (bytes.size() != kLinuxCanFrameSize) return LinuxFrameKind::kMalformed;
  std::uint32_t can_id = 0;
  std::memcpy(&can_id, bytes.data(), sizeof can_id);
  const std::uint8_t len = bytes[4];
  if (len > kCanMaxDlc) return LinuxFrameKind::kMalformed;
  std::memcpy(out.data.data(), bytes.data() + 8, kCanMaxDlc);
  if ((can_id & kCanErrFlag) != 0) {
    error_class = can_id & kCanErrMask;
    return LinuxFrameKind::kError;
  }
  out.extended = (can_id & kCanEffFlag) != 0;
  out.remote = (can_id & kCanRtrFlag) != 0;
  out.id = can_id & (out.extended ? kCanEffMask : kCanSffMask);
  out.dlc = len;
  if (out.remote) out.data.fill(0);
  return LinuxFrameKind::kData;
}

ErrorFrameInfo decode_error_frame(std::uint32_t error_class,
                                  const std::array<std::uint8_t, 8>& data,
                                  BusState current) noexcept {
  using namespace can_err;
  if ((error_class & kBusOff) != 0) return {BusState::kBusOff, "bus-off"};
  if ((error_class & kRestarted) != 0) return {BusState::kErrorActive, "controller restarted"};
  if ((error_class & kController) != 0) {
    const std::uint8_t ctrl = data[1];
    if ((ctrl & (kCtrlRxPassive | kCtrlTxPassive)) != 0) {
      return {BusState::kErrorPassive, "controller error passive"};
    }
    if ((ctrl & (kCtrlRxWarning | kCtrlTxWarning)) != 0) {
      return {BusState::kErrorWarning, "controller error warning"};
    }
    if ((ctrl & kCtrlActive) != 0) return {BusState::kErrorActive, "controller error active"};
    if ((ctrl & (kCtrlRxOverflow | kCtrlTxOverflow)) != 0) {
      return {current, "controller buffer overflow"};
    }
    return {current, "controller problem"};
  }
  if ((error_class & kTxTimeout) != 0) return {current, "transmit timeout"};
  if ((error_class & kNoAck) != 0) return {current, "no acknowledgement (alone on the bus?)"};
  if ((error_class & kProtocol) != 0) return {current, "protocol violation"};
  if ((error_class & kTransceiver) != 0) return {current, "transceiver problem"};
  if ((error_class & kBusError) != 0) return {current, "bus error"};
  if ((error_class & kLostArbitration) != 0) return {current, "lost arbitration"};
  return {current, "error frame"};
}

}  // namespace hitch::vio

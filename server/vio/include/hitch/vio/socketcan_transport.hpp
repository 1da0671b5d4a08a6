#pragma once
/// \file
/// SocketCAN CAN_RAW transport (Linux kernel Documentation/networking/can.rst): receive filters,
/// error frames decoded into the bus state, kernel receive timestamps, kernel drop counts.
/// On a kernel without CAN (this project's build machines) the constructor throws a clear
/// std::system_error; use the UDP or socketpair transports there.

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "hitch/vio/transport.hpp"

namespace hitch::vio {

/// One CAN_RAW receive filter: a frame passes if (frame id & mask) == (id & mask) and its
/// format (11/29-bit) equals `extended`. RTR frames pass like data frames.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool extended = true;
};

struct SocketCanOptions {
  std::string interface;           ///< e.g. "can0", "vcan0"; at most 15 characters.
  std::vector<CanFilter> filters;  ///< Empty: receive every frame.
  /// Ask the kernel for error frames (CAN_RAW_ERR_FILTER) about the controller, bus-off,
  /// restarts, TX timeouts and missing ACKs. Bus errors (CAN_ERR_BUSERROR) are left out on
  /// purpose: a broken bus can flood them at the bit rate.
  bool error_frames = true;
};

class SocketCanTransport final : public CanTransport {
 public:
  /// Opens, binds and configures the socket. Throws std::invalid_argument for a bad interface
  /// name and std::system_error naming the interface and the failing call otherwise, e.g. when
  /// the kernel has no CAN (EAFNOSUPPORT) or the interface does not exist (ENODEV).
  explicit SocketCanTransport(SocketCanOptions options);
  ~SocketCanTransport() override;

  /// write() of one can_frame, non-blocking; ENOBUFS (TX queue full) gives kBufferFull,
  /// ENETDOWN kBusOff. Does not allocate.
  SendResult send(const CanFrame& frame) noexcept override;

  /// recvmsg() with the SO_TIMESTAMPNS kernel timestamp (converted to CLOCK_MONOTONIC) and the
  /// SO_RXQ_OVFL drop count. Error frames update state() and return kErrorFrame. Does not
  /// allocate.
  ReceiveResult receive(CanFrame& out, std::chrono::nanoseconds timeout) noexcept override;

  [[nodiscard]] BusState state() const noexcept override;
  [[nodiscard]] TransportStats stats() const noexcept override { return stats_.snapshot(); }
  [[nodiscard]] std::string_view name() const noexcept override { return name_; }

 private:
  int fd_ = -1;
  std::string name_;
  std::atomic<BusState> state_{BusState::kErrorActive};
  std::uint32_t kernel_drops_ = 0;  // last SO_RXQ_OVFL value (receive thread only)
  detail::StatsCounters stats_;
};

}  // namespace hitch::vio

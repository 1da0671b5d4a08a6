#pragma once
/// \file
/// In-process CAN "bus" of two endpoints: socketpair(AF_UNIX, SOCK_SEQPACKET) carrying the
/// 16-byte Linux `struct can_frame` (see linux_can_frame.hpp). SEQPACKET keeps frame boundaries
/// exactly as CAN_RAW does, so the code above it cannot tell it from SocketCAN. Used by tests and
/// by `hitch serve`'s embedded virtual vehicle.

#include <array>
#include <atomic>
#include <memory>
#include <string>
#include <utility>

#include "hitch/vio/transport.hpp"

namespace hitch::vio {

class SocketpairTransport final : public CanTransport {
 public:
  /// Takes ownership of one end of a connected SEQPACKET socketpair. Prefer
  /// make_socketpair_transports().
  SocketpairTransport(int fd, std::string name);
  ~SocketpairTransport() override;

  /// Non-blocking (MSG_DONTWAIT): a full buffer gives kBufferFull and counts as dropped, so a
  /// slow peer never stalls the control loop. After the peer closed: kPeerClosed (EPIPE; no
  /// SIGPIPE). Does not allocate.
  SendResult send(const CanFrame& frame) noexcept override;

  /// Error frames sent by the peer (inject_error_frame) update state() and return kErrorFrame.
  /// EOF gives kPeerClosed and state() kDown. Does not allocate.
  ReceiveResult receive(CanFrame& out, std::chrono::nanoseconds timeout) noexcept override;

  [[nodiscard]] BusState state() const noexcept override;
  [[nodiscard]] TransportStats stats() const noexcept override { return stats_.snapshot(); }
  [[nodiscard]] std::string_view name() const noexcept override { return name_; }

  /// For fakes: send the peer an error frame (class bits as in linux_can_frame.hpp can_err::),
  /// as a CAN controller would report it, e.g. to test a supervisor's bus-off reaction.
  SendResult inject_error_frame(std::uint32_t error_class,
                                const std::array<std::uint8_t, 8>& data) noexcept;

  /// Close this end now (the peer then sees kPeerClosed). Not thread-safe against I/O on it.
  void close() noexcept;

 private:
  SendResult send_bytes(const std::uint8_t* bytes) noexcept;

  int fd_ = -1;
  std::string name_;
  std::atomic<BusState> state_{BusState::kErrorActive};
  detail::StatsCounters stats_;
};

/// Two connected endpoints named "socketpair:a" and "socketpair:b": what one sends the other
/// receives. Throws std::system_error if socketpair() fails.
[[nodiscard]] std::pair<std::unique_ptr<SocketpairTransport>, std::unique_ptr<SocketpairTransport>>
make_socketpair_transports();

}  // namespace hitch::vio

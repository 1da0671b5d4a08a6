#pragma once
/// \file
/// CAN over UDP in the cannelloni v2 format (cannelloni_format.hpp), between processes or to a
/// cannelloni bridge on a vehicle PC, e.g. `cannelloni -I can0 -R <our host> -r <our local port>
/// -l <our remote port>` (cannelloni sends from its -l port, so strict sender checks pass).
///
/// We send one frame per datagram: no batching delay (cannelloni batches up to its -t timeout,
/// which adds latency), and a lost datagram loses one frame. We accept any number of frames per
/// datagram, as cannelloni sends them. Sequence numbers (u8 per datagram) are checked: a gap of
/// k adds k to `dropped` (datagrams, i.e. frames for a one-per-datagram peer); late or repeated
/// numbers are delivered but not counted as gaps.

#include <array>
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hitch/vio/cannelloni_format.hpp"
#include "hitch/vio/transport.hpp"

namespace hitch::vio {

/// IPv4 address and UDP port, host order; our own type so no sockaddr reaches the headers.
struct Ipv4Endpoint {
  std::array<std::uint8_t, 4> address{0, 0, 0, 0};  ///< e.g. {127, 0, 0, 1}
  std::uint16_t port = 0;                           ///< 0: ephemeral (bind only)

  [[nodiscard]] std::string to_string() const;  ///< "a.b.c.d:port"
  friend bool operator==(const Ipv4Endpoint&, const Ipv4Endpoint&) = default;
};

struct UdpOptions {
  Ipv4Endpoint local;  ///< Bound address; default 0.0.0.0, ephemeral port.
  /// Where frames go; datagrams from any other sender are dropped (counted). Empty: listen
  /// mode, send to whoever sent the latest valid datagram (until then send() gives
  /// kNotConnected), for a server whose clients' ports are not known in advance.
  std::optional<Ipv4Endpoint> remote;
};

class UdpTransport final : public CanTransport {
 public:
  /// Creates and binds the socket. Throws std::system_error naming the address on failure
  /// (e.g. EADDRINUSE), std::invalid_argument for a remote port of 0.
  explicit UdpTransport(UdpOptions options);
  ~UdpTransport() override;

  /// One DATA datagram per frame, non-blocking. Does not allocate.
  SendResult send(const CanFrame& frame) noexcept override;

  /// A malformed datagram gives kMalformed and counts as an error (frames before the damage in
  /// the same datagram are still delivered). Does not allocate.
  ReceiveResult receive(CanFrame& out, std::chrono::nanoseconds timeout) noexcept override;

  [[nodiscard]] BusState state() const noexcept override;
  [[nodiscard]] TransportStats stats() const noexcept override { return stats_.snapshot(); }
  [[nodiscard]] std::string_view name() const noexcept override { return name_; }

  /// The bound address (with the kernel-chosen port if options.local.port was 0).
  [[nodiscard]] Ipv4Endpoint local_endpoint() const noexcept { return local_; }
  /// The configured remote, or in listen mode the latest sender (empty before the first).
  [[nodiscard]] std::optional<Ipv4Endpoint> peer() const noexcept;

 private:
  int fd_ = -1;
  Ipv4Endpoint local_;
  bool listen_mode_ = false;
  std::atomic<std::uint64_t> peer_packed_{0};  // 0: none; else 1<<48 | ipv4<<16 | port
  std::string name_;
  std::atomic<BusState> state_{BusState::kErrorActive};
  detail::StatsCounters stats_;
  // Send thread only.
  std::uint8_t tx_seq_ = 0;
  // Receive thread only.
  std::vector<std::uint8_t> rx_buf_;  // one maximal datagram, allocated once
  CannelloniReader reader_;
  bool reader_active_ = false;
  bool have_rx_seq_ = false;
  std::uint8_t next_rx_seq_ = 0;
  std::int64_t rx_stamp_ns_ = 0;
};

}  // namespace hitch::vio

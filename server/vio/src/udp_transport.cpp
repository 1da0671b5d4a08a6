#include "hitch/vio/udp_transport.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "hitch/vio/linux_can_frame.hpp"
#include "posix_io.hpp"

namespace hitch::vio {
namespace {

constexpr std::size_t kMaxDatagram = 65536;  // > the largest UDP payload (65507 bytes)

sockaddr_in to_sockaddr(const Ipv4Endpoint& e) noexcept {
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(e.port);
  std::memcpy(&sa.sin_addr.s_addr, e.address.data(), 4);  // address[] is already network order
  return sa;
}

Ipv4Endpoint from_sockaddr(const sockaddr_in& sa) noexcept {
  Ipv4Endpoint e;
  std::memcpy(e.address.data(), &sa.sin_addr.s_addr, 4);
  e.port = ntohs(sa.sin_port);
  return e;
}

std::uint64_t pack(const Ipv4Endpoint& e) noexcept {
  std::uint32_t a = 0;
  for (const std::uint8_t b : e.address) a = (a << 8) | b;
  return (std::uint64_t{1} << 48) | (std::uint64_t{a} << 16) | e.port;
}

Ipv4Endpoint unpack(std::uint64_t p) noexcept {
  Ipv4Endpoint e;
  const auto a = static_cast<std::uint32_t>(p >> 16);
  e.address = {static_cast<std::uint8_t>(a >> 24), static_cast<std::uint8_t>(a >> 16),
               static_cast<std::uint8_t>(a >> 8), static_cast<std::uint8_t>(a)};
  e.port = static_cast<std::uint16_t>(p);
  return e;
}

}  // namespace

std::string Ipv4Endpoint::to_string() const {
  return std::to_string(address[0]) + "." + std::to_string(address[1]) + "." +
         std::to_string(address[2]) + "." + std::to_string(address[3]) + ":" + std::to_string(port);
}

UdpTransport::UdpTransport(UdpOptions options)
    : listen_mode_(!options.remote.has_value()), rx_buf_(kMaxDatagram) {
  if (options.remote && options.remote->port == 0) {
    throw std::invalid_argument("udp: remote port must be 1..65535 (got 0 for " +
                                options.remote->to_string() + ")");
  }
  detail::UniqueFd fd(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, IPPROTO_UDP));
  if (fd.get() < 0) detail::throw_errno(errno, "udp: socket(AF_INET, SOCK_DGRAM) failed");
  const sockaddr_in local = to_sockaddr(options.local);
  if (::bind(fd.get(), reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0) {
    detail::throw_errno(errno, "udp: bind() to " + options.local.to_string() + " failed");
  }
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  if (::getsockname(fd.get(), reinterpret_cast<sockaddr*>(&bound), &len) != 0) {
    detail::throw_errno(errno, "udp: getsockname() failed");
  }
  local_ = from_sockaddr(bound);
  if (options.remote) peer_packed_.store(pack(*options.remote));
  name_ = "udp://" + (options.remote ? options.remote->to_string() : std::string{}) +
          "?local=" + local_.to_string();
  fd_ = fd.release();
}

UdpTransport::~UdpTransport() {
  if (fd_ >= 0) ::close(fd_);
}

BusState UdpTransport::state() const noexcept { return state_.load(std::memory_order_relaxed); }

std::optional<Ipv4Endpoint> UdpTransport::peer() const noexcept {
  const std::uint64_t p = peer_packed_.load(std::memory_order_acquire);
  if (p == 0) return std::nullopt;
  return unpack(p);
}

SendResult UdpTransport::send(const CanFrame& frame) noexcept {
  const std::uint64_t p = peer_packed_.load(std::memory_order_acquire);
  if (p == 0) {
    detail::StatsCounters::bump(stats_.dropped);
    return {IoStatus::kNotConnected, 0, "udp: no peer yet (listen mode), frame dropped"};
  }
  std::array<std::uint8_t, kCannelloniHeaderSize + kCannelloniMaxFrameSize> buf{};
  const std::size_t n = encode_cannelloni({&frame, 1}, tx_seq_, buf);
  if (n == 0) {
    detail::StatsCounters::bump(stats_.errors);
    return {IoStatus::kMalformed, 0, "frame has dlc > 8 or an id too wide for its format"};
  }
  const sockaddr_in to = to_sockaddr(unpack(p));
  const ssize_t sent = ::sendto(fd_, buf.data(), n, MSG_DONTWAIT | MSG_NOSIGNAL,
                                reinterpret_cast<const sockaddr*>(&to), sizeof to);
  if (sent == static_cast<ssize_t>(n)) {
    ++tx_seq_;  // only datagrams that left count, so the peer's gaps are network losses
    detail::StatsCounters::bump(stats_.frames_sent);
    return {IoStatus::kOk, 0, {}};
  }
  const int err = sent < 0 ? errno : EMSGSIZE;
  if (err == EAGAIN || err == EWOULDBLOCK || err == ENOBUFS) {
    detail::StatsCounters::bump(stats_.dropped);
    return {IoStatus::kBufferFull, err, "udp: send buffer full, frame dropped"};
  }
  detail::StatsCounters::bump(stats_.errors);
  return {IoStatus::kError, err, "udp: sendto() failed"};
}

ReceiveResult UdpTransport::receive(CanFrame& out, std::chrono::nanoseconds timeout) noexcept {
  const std::int64_t deadline_ns = detail::deadline_after_ns(timeout);
  for (;;) {
    // First drain the frames of the datagram already read.
    while (reader_active_ && !reader_.done()) {
      std::uint32_t error_class = 0;
      const CannelloniStatus s = reader_.next(out, error_class);
      switch (s) {
        case CannelloniStatus::kOk:
          out.timestamp_ns = rx_stamp_ns_;
          detail::StatsCounters::bump(stats_.frames_received);
          return {IoStatus::kOk, 0, {}};
        case CannelloniStatus::kErrorFrame: {
          detail::StatsCounters::bump(stats_.error_frames);
          const ErrorFrameInfo info = decode_error_frame(error_class, out.data, state());
          state_.store(info.state, std::memory_order_relaxed);
          return {IoStatus::kErrorFrame, 0, info.description};
        }
        case CannelloniStatus::kSkippedCanFd: detail::StatsCounters::bump(stats_.dropped); continue;
        default:
          reader_active_ = false;
          detail::StatsCounters::bump(stats_.errors);
          return {IoStatus::kMalformed, 0, to_string(s)};
      }
    }
    reader_active_ = false;

    const int ready = detail::wait_readable(fd_, deadline_ns);
    if (ready == 0) return {IoStatus::kTimeout, 0, {}};
    if (ready < 0) {
      detail::StatsCounters::bump(stats_.errors);
      return {IoStatus::kError, errno, "udp: ppoll() failed"};
    }
    sockaddr_in from{};
    socklen_t from_len = sizeof from;
    const ssize_t n = ::recvfrom(fd_, rx_buf_.data(), rx_buf_.size(), MSG_DONTWAIT | MSG_TRUNC,
                                 reinterpret_cast<sockaddr*>(&from), &from_len);
    if (n < 0) {
      const int err = errno;
      if (err == EAGAIN || err == EWOULDBLOCK || err == EINTR) continue;
      if (err == ECONNREFUSED) continue;  // ICMP port unreachable from an earlier send
      detail::StatsCounters::bump(stats_.errors);
      return {IoStatus::kError, err, "udp: recvfrom() failed"};
    }
    const Ipv4Endpoint sender = from_sockaddr(from);
    const std::uint64_t sender_packed = pack(sender);
    if (!listen_mode_ && sender_packed != peer_packed_.load(std::memory_order_relaxed)) {
      detail::StatsCounters::bump(stats_.dropped);  // not our peer: ignore, as cannelloni does
      continue;
    }
    if (static_cast<std::size_t>(n) > rx_buf_.size()) {
      detail::StatsCounters::bump(stats_.errors);
      return {IoStatus::kMalformed, 0, "udp: datagram larger than 64 KiB"};
    }
    const CannelloniStatus h = reader_.open({rx_buf_.data(), static_cast<std::size_t>(n)});
    if (h != CannelloniStatus::kOk) {
      detail::StatsCounters::bump(stats_.errors);
      return {IoStatus::kMalformed, 0, to_string(h)};
    }
    if (listen_mode_ && sender_packed != peer_packed_.load(std::memory_order_relaxed)) {
      peer_packed_.store(sender_packed, std::memory_order_release);
      have_rx_seq_ = false;  // a new peer starts its own sequence
    }
    if (have_rx_seq_) {
      const auto gap = static_cast<std::uint8_t>(reader_.seq_no() - next_rx_seq_);
      if (gap < 128) {
        detail::StatsCounters::bump(stats_.dropped, gap);
        next_rx_seq_ = static_cast<std::uint8_t>(reader_.seq_no() + 1);
      }  // else: late or repeated datagram; deliver it, keep the expectation
    } else {
      have_rx_seq_ = true;
      next_rx_seq_ = static_cast<std::uint8_t>(reader_.seq_no() + 1);
    }
    rx_stamp_ns_ = detail::monotonic_now_ns();
    reader_active_ = true;
  }
}

}  // namespace hitch::vio

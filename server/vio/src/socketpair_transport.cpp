#include "hitch/vio/socketpair_transport.hpp"

#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>

#include "hitch/vio/linux_can_frame.hpp"
#include "posix_io.hpp"

namespace hitch::vio {

SocketpairTransport::SocketpairTransport(int fd, std::string name)
    : fd_(fd), name_(std::move(name)) {}

SocketpairTransport::~SocketpairTransport() { close(); }

void SocketpairTransport::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  state_.store(BusState::kDown, std::memory_order_relaxed);
}

BusState SocketpairTransport::state() const noexcept {
  return state_.load(std::memory_order_relaxed);
}

SendResult SocketpairTransport::send(const CanFrame& frame) noexcept {
  if (!detail::is_valid_frame(frame)) {
    detail::StatsCounters::bump(stats_.errors);
    return {IoStatus::kMalformed, 0, "frame has dlc > 8 or an id too wide for its format"};
  }
  const LinuxCanBytes bytes = encode_linux_can_frame(frame);
  return send_bytes(bytes.data());
}

SendResult SocketpairTransport::inject_error_frame(
    std::uint32_t error_class, const std::array<std::uint8_t, 8>& data) noexcept {
  const LinuxCanBytes bytes = encode_linux_error_frame(error_class, data);
  return send_bytes(bytes.data());
}

SendResult SocketpairTransport::send_bytes(const std::uint8_t* bytes) noexcept {
  const ssize_t n = ::send(fd_, bytes, kLinuxCanFrameSize, MSG_DONTWAIT | MSG_NOSIGNAL);
  if (n == static_cast<ssize_t>(kLinuxCanFrameSize)) {
    detail::StatsCounters::bump(stats_.frames_sent);
    return {IoStatus::kOk, 0, {}};
  }
  const int err = n < 0 ? errno : EMSGSIZE;
  if (err == EAGAIN || err == EWOULDBLOCK || err == ENOBUFS) {
    detail::StatsCounters::bump(stats_.dropped);
    return {IoStatus::kBufferFull, err, "socketpair: send buffer full, frame dropped"};
  }
  detail::StatsCounters::bump(stats_.errors);
  if (err == EPIPE || err == ECONNRESET || err == ENOTCONN) {
    state_.store(BusState::kDown, std::memory_order_relaxed);
    return {IoStatus::kPeerClosed, err, "socketpair: peer closed"};
  }
  return {IoStatus::kError, err, "socketpair: send() failed"};
}

ReceiveResult SocketpairTransport::receive(CanFrame& out,
                                           std::chrono::nanoseconds timeout) noexcept {
  const std::int64_t deadline_ns = detail::deadline_after_ns(timeout);
  const int ready = detail::wait_readable(fd_, deadline_ns);
  if (ready == 0) return {IoStatus::kTimeout, 0, {}};
  if (ready < 0) {
    detail::StatsCounters::bump(stats_.errors);
    return {IoStatus::kError, errno, "socketpair: ppoll() failed"};
  }
  // One byte more than a frame, plus MSG_TRUNC, so an oversized packet is detected.
  std::array<std::uint8_t, kLinuxCanFrameSize + 1> buf{};
  const ssize_t n = ::recv(fd_, buf.data(), buf.size(), MSG_DONTWAIT | MSG_TRUNC);
  if (n == 0) {
    state_.store(BusState::kDown, std::memory_order_relaxed);
    return {IoStatus::kPeerClosed, 0, "socketpair: peer closed"};
  }
  if (n < 0) {
    const int err = errno;
    if (err == EAGAIN || err == EWOULDBLOCK) return {IoStatus::kTimeout, 0, {}};
    detail::StatsCounters::bump(stats_.errors);
    if (err == ECONNRESET) {
      state_.store(BusState::kDown, std::memory_order_relaxed);
      return {IoStatus::kPeerClosed, err, "socketpair: peer closed"};
    }
    return {IoStatus::kError, err, "socketpair: recv() failed"};
  }
  std::uint32_t error_class = 0;
  const auto kind = static_cast<std::size_t>(n) == kLinuxCanFrameSize
                        ? decode_linux_can_frame({buf.data(), kLinuxCanFrameSize}, out, error_class)
                        : LinuxFrameKind::kMalformed;
  switch (kind) {
    case LinuxFrameKind::kData:
      out.timestamp_ns = detail::monotonic_now_ns();
      detail::StatsCounters::bump(stats_.frames_received);
      return {IoStatus::kOk, 0, {}};
    case LinuxFrameKind::kError: {
      detail::StatsCounters::bump(stats_.error_frames);
      const ErrorFrameInfo info = decode_error_frame(error_class, out.data, state());
      state_.store(info.state, std::memory_order_relaxed);
      return {IoStatus::kErrorFrame, 0, info.description};
    }
    case LinuxFrameKind::kMalformed: break;
  }
  detail::StatsCounters::bump(stats_.errors);
  return {IoStatus::kMalformed, 0, "socketpair: packet is not a 16-byte can_frame"};
}

std::pair<std::unique_ptr<SocketpairTransport>, std::unique_ptr<SocketpairTransport>>
make_socketpair_transports() {
  int fds[2] = {-1, -1};
  if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, fds) != 0) {
    detail::throw_errno(errno, "socketpair(AF_UNIX, SOCK_SEQPACKET) failed");
  }
  return {std::make_unique<SocketpairTransport>(fds[0], "socketpair:a"),
          std::make_unique<SocketpairTransport>(fds[1], "socketpair:b")};
}

}  // namespace hitch::vio

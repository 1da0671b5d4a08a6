#include "hitch/vio/socketcan_transport.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include "hitch/vio/linux_can_frame.hpp"
#include "posix_io.hpp"

namespace hitch::vio {
namespace {

// Our encoding must be byte-for-byte the kernel's struct can_frame.
static_assert(sizeof(can_frame) == kLinuxCanFrameSize);
static_assert(offsetof(can_frame, can_id) == 0 && offsetof(can_frame, len) == 4);
static_assert(offsetof(can_frame, data) == 8);
static_assert(CAN_EFF_FLAG == kCanEffFlag && CAN_RTR_FLAG == kCanRtrFlag &&
              CAN_ERR_FLAG == kCanErrFlag && CAN_EFF_MASK == kCanEffMask &&
              CAN_SFF_MASK == kCanSffMask);
static_assert(CAN_ERR_BUSOFF == can_err::kBusOff && CAN_ERR_CRTL == can_err::kController &&
              CAN_ERR_RESTARTED == can_err::kRestarted &&
              CAN_ERR_CRTL_TX_PASSIVE == can_err::kCtrlTxPassive &&
              CAN_ERR_CRTL_RX_WARNING == can_err::kCtrlRxWarning &&
              CAN_ERR_CRTL_ACTIVE == can_err::kCtrlActive);

std::int64_t realtime_minus_monotonic_ns() noexcept {
  timespec rt{};
  timespec mono{};
  clock_gettime(CLOCK_REALTIME, &rt);
  clock_gettime(CLOCK_MONOTONIC, &mono);
  return (static_cast<std::int64_t>(rt.tv_sec) - mono.tv_sec) * 1'000'000'000 +
         (rt.tv_nsec - mono.tv_nsec);
}

void check_interface_name(const std::string& name) {
  if (name.empty() || name.size() >= IFNAMSIZ) {
    throw std::invalid_argument("socketcan: interface name '" + name +
                                "' must have 1 to 15 characters");
  }
  for (const char c : name) {
    if (c == '/' || c == ':' || c == ' ' || c == '\0') {
      throw std::invalid_argument("socketcan: invalid character in interface name '" + name + "'");
    }
  }
}

}  // namespace

SocketCanTransport::SocketCanTransport(SocketCanOptions options)
    : name_("socketcan://" + options.interface) {
  check_interface_name(options.interface);
  const std::string& ifname = options.interface;
  detail::UniqueFd fd(::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW));
  if (fd.get() < 0) {
    const int err = errno;
    if (err == EAFNOSUPPORT || err == EPROTONOSUPPORT) {
      detail::throw_errno(err, "socketcan: this kernel has no CAN support, cannot open '" + ifname +
                                   "' (use --transport udp://HOST:PORT or the in-process "
                                   "default); socket(PF_CAN, SOCK_RAW, CAN_RAW) failed");
    }
    detail::throw_errno(err,
                        "socketcan: socket(PF_CAN, SOCK_RAW, CAN_RAW) for '" + ifname + "' failed");
  }

  ifreq ifr{};
  std::memcpy(ifr.ifr_name, ifname.c_str(), ifname.size() + 1);
  if (::ioctl(fd.get(), SIOCGIFINDEX, &ifr) != 0) {
    const int err = errno;
    if (err == ENODEV) {
      detail::throw_errno(err, "socketcan: no such interface '" + ifname +
                                   "' (on a vehicle: ip link set can0 up type can bitrate "
                                   "250000; on a desk: modprobe vcan; ip link add dev vcan0 "
                                   "type vcan; ip link set vcan0 up); ioctl(SIOCGIFINDEX) failed");
    }
    detail::throw_errno(err, "socketcan: ioctl(SIOCGIFINDEX) for '" + ifname + "' failed");
  }

  if (!options.filters.empty()) {
    std::vector<can_filter> kf;
    kf.reserve(options.filters.size());
    for (const CanFilter& f : options.filters) {
      // Putting CAN_EFF_FLAG in both id and mask makes the filter match one frame format only.
      const canid_t fmt = f.extended ? CAN_EFF_FLAG : 0;
      const canid_t width = f.extended ? CAN_EFF_MASK : CAN_SFF_MASK;
      kf.push_back({(f.id & width) | fmt, (f.mask & width) | CAN_EFF_FLAG});
    }
    if (::setsockopt(fd.get(), SOL_CAN_RAW, CAN_RAW_FILTER, kf.data(),
                     static_cast<socklen_t>(kf.size() * sizeof(can_filter))) != 0) {
      detail::throw_errno(errno, "socketcan: setsockopt(CAN_RAW_FILTER) on '" + ifname + "'");
    }
  }
  if (options.error_frames) {
    const can_err_mask_t err_mask = CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_ACK |
                                    CAN_ERR_BUSOFF | CAN_ERR_RESTARTED | CAN_ERR_PROT;
    if (::setsockopt(fd.get(), SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) != 0) {
      detail::throw_errno(errno, "socketcan: setsockopt(CAN_RAW_ERR_FILTER) on '" + ifname + "'");
    }
  }
  const int on = 1;
  if (::setsockopt(fd.get(), SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) != 0) {
    detail::throw_errno(errno, "socketcan: setsockopt(SO_TIMESTAMPNS) on '" + ifname + "'");
  }
  // SO_RXQ_OVFL makes every recvmsg() report how many frames the socket queue dropped.
  if (::setsockopt(fd.get(), SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) != 0) {
    detail::throw_errno(errno, "socketcan: setsockopt(SO_RXQ_OVFL) on '" + ifname + "'");
  }

  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd.get(), reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    detail::throw_errno(errno, "socketcan: bind() to '" + ifname + "' failed");
  }
  fd_ = fd.release();
}

SocketCanTransport::~SocketCanTransport() {
  if (fd_ >= 0) ::close(fd_);
}

BusState SocketCanTransport::state() const noexcept {
  return state_.load(std::memory_order_relaxed);
}

SendResult SocketCanTransport::send(const CanFrame& frame) noexcept {
  if (!detail::is_valid_frame(frame)) {
    detail::StatsCounters::bump(stats_.errors);
    return {IoStatus::kMalformed, 0, "frame has dlc > 8 or an id too wide for its format"};
  }
  const LinuxCanBytes bytes = encode_linux_can_frame(frame);
  const ssize_t n = ::send(fd_, bytes.data(), bytes.size(), MSG_DONTWAIT);
  if (n == static_cast<ssize_t>(bytes.size())) {
    detail::StatsCounters::bump(stats_.frames_sent);
    return {IoStatus::kOk, 0, {}};
  }
  const int err = n < 0 ? errno : EMSGSIZE;
  if (err == ENOBUFS || err == EAGAIN || err == EWOULDBLOCK) {
    detail::StatsCounters::bump(stats_.dropped);
    return {IoStatus::kBufferFull, err, "socketcan: TX queue full, frame dropped"};
  }
  detail::StatsCounters::bump(stats_.errors);
  if (err == ENETDOWN) {
    state_.store(BusState::kBusOff, std::memory_order_relaxed);
    return {IoStatus::kBusOff, err, "socketcan: interface down or bus-off"};
  }
  return {IoStatus::kError, err, "socketcan: write failed"};
}

ReceiveResult SocketCanTransport::receive(CanFrame& out,
                                          std::chrono::nanoseconds timeout) noexcept {
  const std::int64_t deadline_ns = detail::deadline_after_ns(timeout);
  const int ready = detail::wait_readable(fd_, deadline_ns);
  if (ready == 0) return {IoStatus::kTimeout, 0, {}};
  if (ready < 0) {
    detail::StatsCounters::bump(stats_.errors);
    return {IoStatus::kError, errno, "socketcan: ppoll() failed"};
  }
  can_frame kf{};
  iovec iov{&kf, sizeof kf};
  alignas(cmsghdr) unsigned char
      control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
  if (n < 0) {
    const int err = errno;
    if (err == EAGAIN || err == EWOULDBLOCK) return {IoStatus::kTimeout, 0, {}};
    detail::StatsCounters::bump(stats_.errors);
    if (err == ENETDOWN) {
      state_.store(BusState::kDown, std::memory_order_relaxed);
      return {IoStatus::kError, err, "socketcan: interface went down"};
    }
    return {IoStatus::kError, err, "socketcan: recvmsg() failed"};
  }
  std::int64_t stamp_ns = 0;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET) continue;
    if (c->cmsg_type == SO_TIMESTAMPNS) {
      timespec ts{};
      std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
      // The kernel stamps on CLOCK_REALTIME; frames carry CLOCK_MONOTONIC so that an NTP step
      // cannot make a measurement look old or new. The offset is read now, within microseconds
      // of the stamp.
      stamp_ns = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec -
                 realtime_minus_monotonic_ns();
    } else if (c->cmsg_type == SO_RXQ_OVFL) {
      std::uint32_t drops = 0;
      std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
      // Cumulative count since the socket opened; unsigned difference handles the wrap.
      detail::StatsCounters::bump(stats_.dropped, drops - kernel_drops_);
      kernel_drops_ = drops;
    }
  }
  std::uint32_t error_class = 0;
  const auto kind =
      static_cast<std::size_t>(n) == sizeof kf
          ? decode_linux_can_frame({reinterpret_cast<const std::uint8_t*>(&kf), sizeof kf}, out,
                                   error_class)
          : LinuxFrameKind::kMalformed;
  if (kind == LinuxFrameKind::kError) {
    detail::StatsCounters::bump(stats_.error_frames);
    const ErrorFrameInfo info = decode_error_frame(error_class, out.data, state());
    state_.store(info.state, std::memory_order_relaxed);
    return {IoStatus::kErrorFrame, 0, info.description};
  }
  if (kind == LinuxFrameKind::kMalformed) {
    detail::StatsCounters::bump(stats_.errors);
    return {IoStatus::kMalformed, 0, "socketcan: not a classic can_frame (CAN FD?)"};
  }
  out.timestamp_ns = stamp_ns != 0 ? stamp_ns : detail::monotonic_now_ns();
  detail::StatsCounters::bump(stats_.frames_received);
  return {IoStatus::kOk, 0, {}};
}

}  // namespace hitch::vio

// Transports: the kernel can_frame encoding, socketpair, UDP/cannelloni (in one process and
// across two), SocketCAN's clear failure where the kernel has no CAN, and URI parsing.

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <linux/can.h>
#include <netinet/in.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <bit>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "hitch/vio/cannelloni_format.hpp"
#include "hitch/vio/linux_can_frame.hpp"
#include "hitch/vio/socketcan_transport.hpp"
#include "hitch/vio/socketpair_transport.hpp"
#include "hitch/vio/transport_uri.hpp"
#include "hitch/vio/udp_transport.hpp"

extern char** environ;

namespace hitch::vio {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

CanFrame make_frame(std::uint32_t id, bool extended, std::uint8_t dlc, bool remote = false) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.remote = remote;
  f.dlc = dlc;
  if (!remote) {
    for (std::uint8_t i = 0; i < dlc; ++i) f.data[i] = static_cast<std::uint8_t>(0xA0 + i);
  }
  return f;
}

/// Standard, extended and RTR frames with every dlc.
std::vector<CanFrame> frame_zoo() {
  std::vector<CanFrame> v;
  for (std::uint8_t dlc = 0; dlc <= 8; ++dlc) {
    v.push_back(make_frame(0x123, false, dlc));
    v.push_back(make_frame(0x18FEF100u + dlc, true, dlc));
  }
  v.push_back(make_frame(0x7FF, false, 8));
  v.push_back(make_frame(0x1FFFFFFF, true, 8));
  v.push_back(make_frame(0x000, false, 0));
  v.push_back(make_frame(0x321, false, 4, true));
  v.push_back(make_frame(0x0CAD0000u, true, 8, true));
  return v;
}

// ---- Linux can_frame encoding ----------------------------------------------------------------

TEST(TransportLinuxCanFrame, MatchesTheKernelStruct) {
  for (const CanFrame& f : frame_zoo()) {
    can_frame k{};  // what a CAN_RAW socket would carry
    k.can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0u) | (f.remote ? CAN_RTR_FLAG : 0u);
    k.len = f.dlc;
    if (!f.remote) std::memcpy(k.data, f.data.data(), f.dlc);
    const LinuxCanBytes ours = encode_linux_can_frame(f);
    ASSERT_EQ(sizeof k, ours.size());
    EXPECT_EQ(0, std::memcmp(&k, ours.data(), sizeof k)) << "id " << f.id;

    CanFrame back;
    std::uint32_t error_class = 0;
    ASSERT_EQ(LinuxFrameKind::kData, decode_linux_can_frame(ours, back, error_class));
    EXPECT_EQ(f, back);
  }
}

TEST(TransportLinuxCanFrame, KnownBytes) {
  // J1939-style 29-bit id 0x18FEF100, 3 bytes: can_id = 0x98FEF100 in host (little) order.
  static_assert(std::endian::native == std::endian::little, "expected bytes below are LE");
  CanFrame f = make_frame(0x18FEF100u, true, 3);
  f.data[5] = 0xEE;  // past dlc: must not leak onto the wire
  const LinuxCanBytes b = encode_linux_can_frame(f);
  const LinuxCanBytes expected = {0x00, 0xF1, 0xFE, 0x98, 3,    0, 0, 0,
                                  0xA0, 0xA1, 0xA2, 0x00, 0x00, 0, 0, 0};
  EXPECT_EQ(expected, b);
  const LinuxCanBytes rtr = encode_linux_can_frame(make_frame(0x123, false, 2, true));
  EXPECT_EQ(0x40000123u, rtr[0] | rtr[1] << 8 | rtr[2] << 16 | std::uint32_t{rtr[3]} << 24);
  EXPECT_EQ(2, rtr[4]);
}

TEST(TransportLinuxCanFrame, RejectsBadLength) {
  LinuxCanBytes b = encode_linux_can_frame(make_frame(0x10, false, 8));
  b[4] = 9;
  CanFrame out;
  std::uint32_t ec = 0;
  EXPECT_EQ(LinuxFrameKind::kMalformed, decode_linux_can_frame(b, out, ec));
  EXPECT_EQ(LinuxFrameKind::kMalformed,
            decode_linux_can_frame(std::span<const std::uint8_t>(b.data(), 8), out, ec));
}

// ---- Socketpair --------------------------------------------------------------------------------

TEST(SocketpairTransport, RoundTripsEveryKindOfFrame) {
  auto [a, b] = make_socketpair_transports();
  const auto zoo = frame_zoo();
  for (const CanFrame& f : zoo) ASSERT_TRUE(a->send(f).ok());
  for (const CanFrame& f : zoo) {
    CanFrame got;
    const auto r = b->receive(got, 1s);
    ASSERT_TRUE(r.ok()) << to_string(r.status);
    EXPECT_EQ(f, got);
    EXPECT_GT(got.timestamp_ns, 0);
  }
  EXPECT_EQ(zoo.size(), a->stats().frames_sent);
  EXPECT_EQ(zoo.size(), b->stats().frames_received);
  EXPECT_EQ(0u, b->stats().errors);
  // And the other way.
  ASSERT_TRUE(b->send(zoo.front()).ok());
  CanFrame got;
  ASSERT_TRUE(a->receive(got, 1s).ok());
  EXPECT_EQ(zoo.front(), got);
}

TEST(SocketpairTransport, CarriesTheKernelBytes) {
  // Read the raw packet with recv() on a plain socketpair end to see what is on the wire.
  int fds[2];
  ASSERT_EQ(0, socketpair(AF_UNIX, SOCK_SEQPACKET, 0, fds));
  SocketpairTransport tx(fds[0], "raw-test");
  const CanFrame f = make_frame(0x0CAD0A1Bu, true, 8);
  ASSERT_TRUE(tx.send(f).ok());
  std::uint8_t buf[64];
  ASSERT_EQ(16, recv(fds[1], buf, sizeof buf, 0));
  const LinuxCanBytes expected = encode_linux_can_frame(f);
  EXPECT_EQ(0, std::memcmp(buf, expected.data(), 16));
  // A packet of the wrong size is counted and reported, not a crash.
  ASSERT_EQ(5, send(fds[1], "hello", 5, 0));
  CanFrame got;
  EXPECT_EQ(IoStatus::kMalformed, tx.receive(got, 1s).status);
  EXPECT_EQ(1u, tx.stats().errors);
  close(fds[1]);
}

TEST(SocketpairTransport, TimesOutWithoutData) {
  auto [a, b] = make_socketpair_transports();
  CanFrame got;
  const auto t0 = Clock::now();
  const auto r = b->receive(got, 50ms);
  const auto elapsed = Clock::now() - t0;
  EXPECT_EQ(IoStatus::kTimeout, r.status);
  EXPECT_GE(elapsed, 45ms);  // ppoll never returns early; the upper bound is the machine's
  EXPECT_LT(elapsed, 5s);
  EXPECT_EQ(IoStatus::kTimeout, b->receive(got, 0ns).status);
  EXPECT_EQ(IoStatus::kTimeout, b->receive(got, -1s).status);
  EXPECT_EQ(0u, b->stats().errors);
}

TEST(SocketpairTransport, PeerClosedIsAnErrorResult) {
  auto [a, b] = make_socketpair_transports();
  b.reset();
  const auto s = a->send(make_frame(0x100, false, 1));
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(IoStatus::kPeerClosed, s.status);
  EXPECT_EQ(EPIPE, s.error_number);
  EXPECT_FALSE(s.message.empty());
  EXPECT_EQ(BusState::kDown, a->state());
  CanFrame got;
  EXPECT_EQ(IoStatus::kPeerClosed, a->receive(got, 1s).status);
  EXPECT_GE(a->stats().errors, 1u);
}

TEST(SocketpairTransport, RejectsInvalidFrames) {
  auto [a, b] = make_socketpair_transports();
  CanFrame f = make_frame(0x100, false, 8);
  f.dlc = 9;
  EXPECT_EQ(IoStatus::kMalformed, a->send(f).status);
  EXPECT_EQ(IoStatus::kMalformed, a->send(make_frame(0x800, false, 1)).status);  // > 11 bits
  EXPECT_EQ(0u, a->stats().frames_sent);
  EXPECT_EQ(2u, a->stats().errors);
}

TEST(SocketpairTransport, SendsFromOneThreadWhileAnotherReceives) {
  auto [a, b] = make_socketpair_transports();
  constexpr std::uint32_t kFrames = 5000;  // more than the socket buffer holds
  std::thread sender([&tx = *a] {
    for (std::uint32_t i = 0; i < kFrames;) {
      const auto r = tx.send(make_frame(i & kCanEffMask, true, static_cast<std::uint8_t>(i % 9)));
      if (r.ok()) {
        ++i;
      } else if (r.status == IoStatus::kBufferFull) {
        std::this_thread::sleep_for(100us);  // the receiver catches up; retry the same frame
      } else {
        ADD_FAILURE() << to_string(r.status);
        return;
      }
    }
  });
  std::uint32_t next = 0;
  while (next < kFrames) {
    CanFrame got;
    const auto r = b->receive(got, 5s);
    ASSERT_TRUE(r.ok()) << to_string(r.status);
    ASSERT_EQ(next, got.id);
    ASSERT_EQ(next % 9, got.dlc);
    ++next;
  }
  sender.join();
  EXPECT_EQ(kFrames, b->stats().frames_received);
  EXPECT_EQ(kFrames, a->stats().frames_sent);
}

TEST(SocketpairTransport, ErrorFramesSetTheBusState) {
  auto [vehicle, controller] = make_socketpair_transports();
  ASSERT_TRUE(vehicle->inject_error_frame(can_err::kController, {0, can_err::kCtrlTxPassive}).ok());
  ASSERT_TRUE(vehicle->inject_error_frame(can_err::kBusOff, {}).ok());
  ASSERT_TRUE(vehicle->inject_error_frame(can_err::kRestarted, {}).ok());
  CanFrame got;
  auto r = controller->receive(got, 1s);
  EXPECT_EQ(IoStatus::kErrorFrame, r.status);
  EXPECT_EQ(BusState::kErrorPassive, controller->state());
  r = controller->receive(got, 1s);
  EXPECT_EQ(IoStatus::kErrorFrame, r.status);
  EXPECT_EQ("bus-off", r.message);
  EXPECT_EQ(BusState::kBusOff, controller->state());
  r = controller->receive(got, 1s);
  EXPECT_EQ(BusState::kErrorActive, controller->state());
  EXPECT_EQ(3u, controller->stats().error_frames);
  EXPECT_EQ(0u, controller->stats().frames_received);
}

// ---- SocketCAN --------------------------------------------------------------------------------

TEST(SocketCanTransport, FailsClearlyWithoutKernelSupportOrInterface) {
  // This machine's kernel has no CAN (socket(PF_CAN) gives EAFNOSUPPORT). On a machine with
  // CAN the interface does not exist (ENODEV). Either way: a system_error that says why.
  try {
    SocketCanTransport t(SocketCanOptions{"hitch_test_none", {}, true});
    FAIL() << "opened a CAN interface that should not exist";
  } catch (const std::system_error& e) {
    const std::string what = e.what();
    const bool no_can = e.code().value() == EAFNOSUPPORT &&
                        what.find("this kernel has no CAN support") != std::string::npos &&
                        what.find("udp://") != std::string::npos;
    const bool no_iface = e.code().value() == ENODEV &&
                          what.find("no such interface 'hitch_test_none'") != std::string::npos;
    EXPECT_TRUE(no_can || no_iface) << what;
    EXPECT_NE(std::string::npos, what.find("hitch_test_none")) << what;
  }
}

TEST(SocketCanTransport, RejectsBadInterfaceNames) {
  EXPECT_THROW(SocketCanTransport(SocketCanOptions{"", {}, true}), std::invalid_argument);
  EXPECT_THROW(SocketCanTransport(SocketCanOptions{"a_name_far_too_long", {}, true}),
               std::invalid_argument);
}

TEST(SocketCanErrorFrame, DecodesTheBusState) {
  using S = BusState;
  const std::array<std::uint8_t, 8> none{};
  EXPECT_EQ(S::kBusOff, decode_error_frame(can_err::kBusOff, none, S::kErrorPassive).state);
  EXPECT_EQ(S::kErrorActive, decode_error_frame(can_err::kRestarted, none, S::kBusOff).state);
  EXPECT_EQ(S::kErrorWarning,
            decode_error_frame(can_err::kController, {0, can_err::kCtrlRxWarning}, S::kErrorActive)
                .state);
  EXPECT_EQ(S::kErrorPassive,
            decode_error_frame(can_err::kController, {0, can_err::kCtrlRxPassive}, S::kErrorActive)
                .state);
  EXPECT_EQ(
      S::kErrorActive,
      decode_error_frame(can_err::kController, {0, can_err::kCtrlActive}, S::kErrorPassive).state);
  // Protocol errors and missing ACKs are reported but do not change the state.
  const auto ack = decode_error_frame(can_err::kNoAck, none, S::kErrorWarning);
  EXPECT_EQ(S::kErrorWarning, ack.state);
  EXPECT_FALSE(ack.description.empty());
  EXPECT_EQ(S::kErrorActive, decode_error_frame(can_err::kProtocol, none, S::kErrorActive).state);
}

// ---- cannelloni format ------------------------------------------------------------------------

TEST(UdpCannelloniFormat, KnownFrameBytes) {
  // doc/udp_format.md of mguentner/cannelloni: version 2, op DATA 0, seq, count u16 BE; then
  // can_id u32 BE with the Linux flags, len, data.
  const CanFrame frames[] = {make_frame(0x18FEF100u, true, 3), make_frame(0x123, false, 2, true),
                             make_frame(0x7FF, false, 0)};
  std::array<std::uint8_t, 64> buf{};
  const std::size_t n = encode_cannelloni(frames, 7, buf);
  const std::vector<std::uint8_t> expected = {
      0x02, 0x00, 0x07, 0x00, 0x03,                    // header
      0x98, 0xFE, 0xF1, 0x00, 0x03, 0xA0, 0xA1, 0xA2,  // EFF 0x18FEF100, 3 bytes
      0x40, 0x00, 0x01, 0x23, 0x02,                    // RTR 0x123, len 2, no data bytes
      0x00, 0x00, 0x07, 0xFF, 0x00};                   // 0x7FF, empty
  ASSERT_EQ(expected.size(), n);
  EXPECT_EQ(expected, std::vector<std::uint8_t>(buf.begin(), buf.begin() + n));

  CannelloniReader reader;
  ASSERT_EQ(CannelloniStatus::kOk, reader.open({buf.data(), n}));
  EXPECT_EQ(7, reader.seq_no());
  EXPECT_EQ(3, reader.count());
  for (const CanFrame& f : frames) {
    CanFrame got;
    std::uint32_t ec = 0;
    ASSERT_EQ(CannelloniStatus::kOk, reader.next(got, ec));
    EXPECT_EQ(f, got);
  }
  EXPECT_TRUE(reader.done());
  EXPECT_EQ(0u, encode_cannelloni(frames, 0, std::span(buf.data(), 10)));  // does not fit
}

TEST(UdpCannelloniFormat, SkipsCanFdAndReportsDamage) {
  // A CAN FD frame (len | 0x80, then a flags byte, 12 data bytes) between two classic ones.
  std::vector<std::uint8_t> d = {0x02, 0x00, 0x01, 0x00, 0x03, 0x00, 0x00, 0x01, 0x00,
                                 0x01, 0x11, 0x80, 0x00, 0x00, 0x02, 0x8C, 0x01};
  d.insert(d.end(), 12, 0x55);
  d.insert(d.end(), {0x00, 0x00, 0x01, 0x03, 0x00});
  CannelloniReader r;
  CanFrame f;
  std::uint32_t ec = 0;
  ASSERT_EQ(CannelloniStatus::kOk, r.open(d));
  EXPECT_EQ(CannelloniStatus::kOk, r.next(f, ec));
  EXPECT_EQ(0x100u, f.id);
  EXPECT_EQ(CannelloniStatus::kSkippedCanFd, r.next(f, ec));
  EXPECT_EQ(CannelloniStatus::kOk, r.next(f, ec));
  EXPECT_EQ(0x103u, f.id);
  EXPECT_TRUE(r.done());

  const std::vector<std::uint8_t> short_d = {0x02, 0x00, 0x01};
  EXPECT_EQ(CannelloniStatus::kTooShort, r.open(short_d));
  const std::vector<std::uint8_t> v1 = {0x01, 0x00, 0x01, 0x00, 0x00};
  EXPECT_EQ(CannelloniStatus::kBadVersion, r.open(v1));
  const std::vector<std::uint8_t> ack = {0x02, 0x01, 0x01, 0x00, 0x00};
  EXPECT_EQ(CannelloniStatus::kBadOpCode, r.open(ack));
  const std::vector<std::uint8_t> trunc = {0x02, 0x00, 0x01, 0x00, 0x02, 0x00,
                                           0x00, 0x01, 0x00, 0x08, 0x01};
  ASSERT_EQ(CannelloniStatus::kOk, r.open(trunc));
  EXPECT_EQ(CannelloniStatus::kTruncated, r.next(f, ec));
  EXPECT_TRUE(r.done());
  const std::vector<std::uint8_t> too_long = {0x02, 0x00, 0x01, 0x00, 0x01,
                                              0x00, 0x00, 0x01, 0x00, 0x09};
  ASSERT_EQ(CannelloniStatus::kOk, r.open(too_long));
  EXPECT_EQ(CannelloniStatus::kBadLength, r.next(f, ec));
}

// ---- UDP --------------------------------------------------------------------------------------

UdpOptions listen_on_loopback() {
  UdpOptions o;
  o.local.address = {127, 0, 0, 1};
  return o;
}

UdpOptions connect_to(std::uint16_t port) {
  UdpOptions o;
  o.local.address = {127, 0, 0, 1};
  o.remote = Ipv4Endpoint{{127, 0, 0, 1}, port};
  return o;
}

/// A plain UDP socket for sending hand-made datagrams and reading raw ones.
struct RawUdp {
  int fd = socket(AF_INET, SOCK_DGRAM, 0);
  std::uint16_t port = 0;
  RawUdp() {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
    socklen_t len = sizeof a;
    getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    port = ntohs(a.sin_port);
  }
  ~RawUdp() { close(fd); }
  void send_to(std::uint16_t to_port, const std::vector<std::uint8_t>& bytes) const {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(to_port);
    ASSERT_EQ(static_cast<ssize_t>(bytes.size()),
              sendto(fd, bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&a), sizeof a));
  }
};

std::vector<std::uint8_t> datagram(std::uint8_t seq, const CanFrame& f) {
  std::vector<std::uint8_t> b(kCannelloniHeaderSize + kCannelloniMaxFrameSize);
  b.resize(encode_cannelloni({&f, 1}, seq, b));
  return b;
}

TEST(UdpTransport, TwoEndpointsInOneProcess) {
  UdpTransport server(listen_on_loopback());
  ASSERT_NE(0, server.local_endpoint().port);
  UdpTransport client(connect_to(server.local_endpoint().port));
  EXPECT_FALSE(server.peer().has_value());
  EXPECT_EQ(IoStatus::kNotConnected, server.send(make_frame(1, false, 1)).status);

  const auto zoo = frame_zoo();
  for (const CanFrame& f : zoo) ASSERT_TRUE(client.send(f).ok());
  for (const CanFrame& f : zoo) {
    CanFrame got;
    ASSERT_TRUE(server.receive(got, 2s).ok());
    EXPECT_EQ(f, got);
  }
  ASSERT_TRUE(server.peer().has_value());
  EXPECT_EQ(client.local_endpoint(), *server.peer());
  // The server answers the client it learnt.
  ASSERT_TRUE(server.send(zoo.back()).ok());
  CanFrame got;
  ASSERT_TRUE(client.receive(got, 2s).ok());
  EXPECT_EQ(zoo.back(), got);
  EXPECT_EQ(1u, server.stats().dropped);  // the send before any peer was known
  EXPECT_EQ(0u, server.stats().errors);
  EXPECT_EQ(zoo.size(), server.stats().frames_received);
}

TEST(UdpTransport, PutsCannelloniBytesOnTheWire) {
  RawUdp raw;
  UdpTransport tx(connect_to(raw.port));
  ASSERT_TRUE(tx.send(make_frame(0x18FEF100u, true, 3)).ok());
  ASSERT_TRUE(tx.send(make_frame(0x123, false, 1)).ok());
  std::uint8_t buf[64];
  ASSERT_EQ(13, recv(raw.fd, buf, sizeof buf, 0));
  const std::uint8_t first[] = {0x02, 0x00, 0x00, 0x00, 0x01, 0x98, 0xFE,
                                0xF1, 0x00, 0x03, 0xA0, 0xA1, 0xA2};
  EXPECT_EQ(0, std::memcmp(first, buf, sizeof first));
  ASSERT_EQ(11, recv(raw.fd, buf, sizeof buf, 0));
  EXPECT_EQ(1, buf[2]);  // one datagram per frame, sequence numbers counting up
}

TEST(UdpTransport, MalformedDatagramIsCountedNotFatal) {
  UdpTransport rx(listen_on_loopback());
  RawUdp raw;
  raw.send_to(rx.local_endpoint().port, {0xDE, 0xAD});
  raw.send_to(rx.local_endpoint().port, {0x02, 0x00, 0x00, 0x00, 0x05, 0x00});  // count lies
  raw.send_to(rx.local_endpoint().port, datagram(1, make_frame(0x42, false, 2)));
  CanFrame got;
  auto r = rx.receive(got, 2s);
  EXPECT_EQ(IoStatus::kMalformed, r.status);
  EXPECT_FALSE(r.message.empty());
  EXPECT_EQ(IoStatus::kMalformed, rx.receive(got, 2s).status);
  r = rx.receive(got, 2s);
  ASSERT_TRUE(r.ok()) << to_string(r.status);
  EXPECT_EQ(make_frame(0x42, false, 2), got);
  EXPECT_EQ(2u, rx.stats().errors);
  EXPECT_EQ(1u, rx.stats().frames_received);
}

TEST(UdpTransport, SequenceGapsCountAsDropped) {
  UdpTransport rx(listen_on_loopback());
  RawUdp raw;
  const CanFrame f = make_frame(0x10, false, 1);
  for (const int seq : {254, 255, 2, 1, 3}) {  // 0 and 1 missing, then 1 arrives late
    raw.send_to(rx.local_endpoint().port, datagram(static_cast<std::uint8_t>(seq), f));
  }
  CanFrame got;
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(rx.receive(got, 2s).ok());
  EXPECT_EQ(2u, rx.stats().dropped);
  EXPECT_EQ(5u, rx.stats().frames_received);
}

TEST(UdpTransport, IgnoresStrangers) {
  RawUdp peer;
  RawUdp stranger;
  UdpTransport rx(connect_to(peer.port));
  stranger.send_to(rx.local_endpoint().port, datagram(0, make_frame(0x66, false, 1)));
  peer.send_to(rx.local_endpoint().port, datagram(0, make_frame(0x77, false, 1)));
  CanFrame got;
  ASSERT_TRUE(rx.receive(got, 2s).ok());
  EXPECT_EQ(0x77u, got.id);
  EXPECT_EQ(1u, rx.stats().dropped);
}

CanFrame known_peer_frame(unsigned i) {  // mirrors udp_echo_peer.cpp
  CanFrame f;
  f.id = 0x18FF0000u | i;
  f.extended = true;
  f.dlc = static_cast<std::uint8_t>(i % 9);
  for (unsigned j = 0; j < f.dlc; ++j) f.data[j] = static_cast<std::uint8_t>(i + j);
  return f;
}

TEST(UdpTransport, TwoProcesses) {
  UdpTransport server(listen_on_loopback());
  constexpr unsigned kKnown = 50;
  const std::string port = std::to_string(server.local_endpoint().port);
  const std::string count = std::to_string(kKnown);
  std::string path = HITCH_UDP_ECHO_PEER;
  char* argv[] = {path.data(), const_cast<char*>(port.c_str()), const_cast<char*>(count.c_str()),
                  nullptr};
  pid_t pid = 0;
  ASSERT_EQ(0, posix_spawn(&pid, path.c_str(), nullptr, nullptr, argv, environ)) << path;

  for (unsigned i = 0; i < kKnown; ++i) {
    CanFrame got;
    const auto r = server.receive(got, 5s);
    ASSERT_TRUE(r.ok()) << i << ": " << to_string(r.status);
    EXPECT_EQ(known_peer_frame(i), got);
  }
  const auto zoo = frame_zoo();  // echoed back by the peer
  for (const CanFrame& f : zoo) {
    ASSERT_TRUE(server.send(f).ok());
    CanFrame got;
    const auto r = server.receive(got, 5s);
    ASSERT_TRUE(r.ok()) << to_string(r.status);
    EXPECT_EQ(f, got);
  }
  ASSERT_TRUE(server.send(make_frame(0x7FF, false, 0, true)).ok());  // tells the peer to exit
  int status = 0;
  ASSERT_EQ(pid, waitpid(pid, &status, 0));
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(0, WEXITSTATUS(status));
  EXPECT_EQ(0u, server.stats().dropped);
  EXPECT_EQ(kKnown + zoo.size(), server.stats().frames_received);
}

TEST(UdpTransport, RejectsRemotePortZeroAndBusyPorts) {
  UdpOptions o;
  o.remote = Ipv4Endpoint{{127, 0, 0, 1}, 0};
  EXPECT_THROW(UdpTransport{o}, std::invalid_argument);
  UdpTransport first(listen_on_loopback());
  UdpOptions same = listen_on_loopback();
  same.local.port = first.local_endpoint().port;
  try {
    UdpTransport second(same);
    FAIL() << "bound a busy port";
  } catch (const std::system_error& e) {
    EXPECT_EQ(EADDRINUSE, e.code().value());
    EXPECT_NE(std::string::npos, std::string(e.what()).find(same.local.to_string()));
  }
}

// ---- URIs -------------------------------------------------------------------------------------

TEST(TransportUri, ParsesEveryForm) {
  auto t = parse_transport_uri("can0");
  EXPECT_EQ(TransportKind::kSocketCan, t.kind);
  EXPECT_EQ("can0", t.socketcan.interface);
  EXPECT_TRUE(t.socketcan.filters.empty());

  t = parse_transport_uri(
      "socketcan://vcan0?filter=18FEF100:1FFFFF00,0x0CAD0000:00FFFF00"
      "&sff=123:7FF&errors=0");
  EXPECT_EQ("vcan0", t.socketcan.interface);
  ASSERT_EQ(3u, t.socketcan.filters.size());
  EXPECT_EQ(0x18FEF100u, t.socketcan.filters[0].id);
  EXPECT_EQ(0x1FFFFF00u, t.socketcan.filters[0].mask);
  EXPECT_TRUE(t.socketcan.filters[1].extended);
  EXPECT_EQ(0x0CAD0000u, t.socketcan.filters[1].id);
  EXPECT_FALSE(t.socketcan.filters[2].extended);
  EXPECT_EQ(0x123u, t.socketcan.filters[2].id);
  EXPECT_FALSE(t.socketcan.error_frames);

  t = parse_transport_uri("udp://127.0.0.1:20000");
  EXPECT_EQ(TransportKind::kUdp, t.kind);
  ASSERT_TRUE(t.udp.remote.has_value());
  EXPECT_EQ((Ipv4Endpoint{{127, 0, 0, 1}, 20000}), *t.udp.remote);
  EXPECT_EQ((Ipv4Endpoint{{0, 0, 0, 0}, 0}), t.udp.local);

  t = parse_transport_uri("udp://192.168.1.10:20000?local=20001");
  EXPECT_EQ((Ipv4Endpoint{{192, 168, 1, 10}, 20000}), *t.udp.remote);
  EXPECT_EQ((Ipv4Endpoint{{0, 0, 0, 0}, 20001}), t.udp.local);

  t = parse_transport_uri("udp://?local=localhost:20000");
  EXPECT_FALSE(t.udp.remote.has_value());
  EXPECT_EQ((Ipv4Endpoint{{127, 0, 0, 1}, 20000}), t.udp.local);

  EXPECT_EQ(TransportKind::kInProcess, parse_transport_uri("inproc").kind);
}

TEST(TransportUri, RejectsWithClearMessages) {
  const auto message_of = [](const char* uri) -> std::string {
    try {
      (void)parse_transport_uri(uri);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "(accepted)";
  };
  EXPECT_NE(std::string::npos, message_of("tcp://x:1").find("unknown scheme 'tcp'"));
  EXPECT_NE(std::string::npos, message_of("udp://127.0.0.1").find("HOST:PORT"));
  EXPECT_NE(std::string::npos, message_of("udp://127.0.0.1:0").find("port '0'"));
  EXPECT_NE(std::string::npos, message_of("udp://127.0.0.1:70000").find("port '70000'"));
  EXPECT_NE(std::string::npos, message_of("udp://example.com:1").find("IPv4"));
  EXPECT_NE(std::string::npos, message_of("udp://1.2.3.4:5?remote=6").find("'remote'"));
  EXPECT_NE(std::string::npos, message_of("udp://").find("listen mode"));
  EXPECT_NE(std::string::npos, message_of("udp://256.1.1.1:5").find("IPv4"));
  EXPECT_NE(std::string::npos, message_of("socketcan://").find("interface name"));
  EXPECT_NE(std::string::npos, message_of("socketcan://can0?filter=800:7FF,x").find("'x'"));
  EXPECT_NE(std::string::npos, message_of("socketcan://can0?sff=800:7FF").find("11 bits"));
  EXPECT_NE(std::string::npos, message_of("can 0").find("interface name"));
  EXPECT_NE(std::string::npos, message_of("udp://1.2.3.4:5").find("(accepted)"));
  EXPECT_THROW((void)open_transport(parse_transport_uri("inproc")), std::invalid_argument);
}

TEST(TransportUri, OpensUdp) {
  auto t = open_transport(parse_transport_uri("udp://127.0.0.1:9?local=127.0.0.1:0"));
  EXPECT_EQ(0u, std::string(t->name()).find("udp://127.0.0.1:9?local=127.0.0.1:"));
}

}  // namespace
}  // namespace hitch::vio

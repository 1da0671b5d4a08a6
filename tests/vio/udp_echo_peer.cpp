// Second process for the UDP transport test (test_transports.cpp, UdpTransport.TwoProcesses).
// Usage: hitch_udp_echo_peer PORT N
// Connects to 127.0.0.1:PORT from an ephemeral port, sends N known frames (known_frame(i)
// below, mirrored in the test), then sends back every frame it receives until the remote (RTR)
// frame 0x7FF arrives (exit 0) or nothing arrives for 5 s (exit 2).

#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>

#include "hitch/vio/udp_transport.hpp"

namespace {

hitch::vio::CanFrame known_frame(unsigned i) {
  hitch::vio::CanFrame f;
  f.id = 0x18FF0000u | i;
  f.extended = true;
  f.dlc = static_cast<std::uint8_t>(i % 9);
  for (unsigned j = 0; j < f.dlc; ++j) f.data[j] = static_cast<std::uint8_t>(i + j);
  return f;
}

bool parse(const char* s, unsigned& out) {
  const char* end = s + std::strlen(s);
  const auto [p, ec] = std::from_chars(s, end, out);
  return ec == std::errc{} && p == end;
}

}  // namespace

int main(int argc, char** argv) {
  unsigned port = 0;
  unsigned n = 0;
  if (argc != 3 || !parse(argv[1], port) || !parse(argv[2], n) || port == 0 || port > 65535) {
    std::fprintf(stderr, "usage: %s PORT N\n", argv[0]);
    return 64;
  }
  try {
    hitch::vio::UdpOptions options;
    options.local.address = {127, 0, 0, 1};
    options.remote = hitch::vio::Ipv4Endpoint{{127, 0, 0, 1}, static_cast<std::uint16_t>(port)};
    hitch::vio::UdpTransport udp(options);
    for (unsigned i = 0; i < n; ++i) {
      const auto r = udp.send(known_frame(i));
      if (!r.ok()) {
        std::fprintf(stderr, "peer: send %u: %.*s\n", i, static_cast<int>(r.message.size()),
                     r.message.data());
        return 3;
      }
    }
    for (;;) {
      hitch::vio::CanFrame f;
      const auto r = udp.receive(f, std::chrono::seconds(5));
      if (r.status == hitch::vio::IoStatus::kTimeout) return 2;
      if (!r.ok()) continue;  // malformed input is the test's business, not a reason to quit
      if (!f.extended && f.remote && f.id == 0x7FF) return 0;
      (void)udp.send(f);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "peer: %s\n", e.what());
    return 1;
  }
}

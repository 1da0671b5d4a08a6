#pragma once
/// \file
/// Transport selection from one string (a `--transport`/`--can` option or a config value).
/// Accepted forms:
///
///   can0                                 SocketCAN interface (bare name: [A-Za-z0-9_.-]{1,15})
///   socketcan://can0                     the same
///   socketcan://can0?filter=18FEF100:1FFFFF00,0CAD0000:00FFFF00&sff=123:7FF&errors=0
///       receive filters as hex ID:MASK pairs, `filter` for 29-bit and `sff` for 11-bit ids
///       (default: receive all); `errors=0` turns error-frame reporting off (default 1)
///   udp://REMOTE_HOST:REMOTE_PORT        send to REMOTE; bind 0.0.0.0 on an ephemeral port
///   udp://REMOTE_HOST:REMOTE_PORT?local=[LOCAL_HOST:]LOCAL_PORT
///       fixed local address, e.g. to pair with a cannelloni bridge; LOCAL_HOST default 0.0.0.0
///   udp://?local=[LOCAL_HOST:]LOCAL_PORT listen mode: no remote; replies go to the latest sender
///   inproc                               the embedded virtual vehicle over a socketpair
///
/// Hosts are dotted IPv4 addresses or `localhost` (no DNS lookups at start-up). Ports are
/// decimal, 1..65535 (a local port may be 0: ephemeral). In a shell, quote URIs with `?`.

#include <memory>
#include <string_view>

#include "hitch/vio/socketcan_transport.hpp"
#include "hitch/vio/transport.hpp"
#include "hitch/vio/udp_transport.hpp"

namespace hitch::vio {

enum class TransportKind : std::uint8_t { kSocketCan, kUdp, kInProcess };

struct TransportUri {
  TransportKind kind = TransportKind::kInProcess;
  SocketCanOptions socketcan;  ///< Valid when kind == kSocketCan.
  UdpOptions udp;              ///< Valid when kind == kUdp.
};

/// Parse and validate. Throws std::invalid_argument quoting the URI and saying what is wrong
/// and which forms are accepted.
[[nodiscard]] TransportUri parse_transport_uri(std::string_view uri);

/// Parse "HOST:PORT" (or just "PORT" when `host_optional`, giving 0.0.0.0). Throws
/// std::invalid_argument.
[[nodiscard]] Ipv4Endpoint parse_ipv4_endpoint(std::string_view text, bool host_optional,
                                               bool allow_port_zero);

/// Open a SocketCAN or UDP transport. kInProcess has two ends and is wired by the caller with
/// make_socketpair_transports(): std::invalid_argument here. Other errors as the constructors.
[[nodiscard]] std::unique_ptr<CanTransport> open_transport(const TransportUri& uri);

}  // namespace hitch::vio

#include "hitch/vio/transport_uri.hpp"

#include <charconv>
#include <stdexcept>
#include <string>

namespace hitch::vio {
namespace {

constexpr std::string_view kForms =
    "expected IFACE, socketcan://IFACE[?filter=ID:MASK,...&sff=ID:MASK,...&errors=0|1], "
    "udp://HOST:PORT[?local=[HOST:]PORT], udp://?local=[HOST:]PORT or inproc";

[[noreturn]] void fail(std::string_view uri, const std::string& why) {
  throw std::invalid_argument("transport '" + std::string(uri) + "': " + why + " (" +
                              std::string(kForms) + ")");
}

bool is_interface_name(std::string_view s) {
  if (s.empty() || s.size() > 15) return false;
  for (const char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '-';
    if (!ok) return false;
  }
  return true;
}

template <typename T>
bool parse_number(std::string_view s, int base, T& out) {
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out, base);
  return ec == std::errc{} && end == s.data() + s.size();
}

bool parse_ipv4(std::string_view s, std::array<std::uint8_t, 4>& out) {
  if (s == "localhost") {
    out = {127, 0, 0, 1};
    return true;
  }
  for (int i = 0; i < 4; ++i) {
    const std::size_t dot = i < 3 ? s.find('.') : s.size();
    if (dot == std::string_view::npos || dot == 0 || dot > 3) return false;
    unsigned v = 0;
    if (!parse_number(s.substr(0, dot), 10, v) || v > 255) return false;
    out[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v);
    s = i < 3 ? s.substr(dot + 1) : std::string_view{};
  }
  return true;
}

/// Calls f(key, value) for each `key=value` of a query string.
template <typename F>
void for_each_param(std::string_view uri, std::string_view query, F&& f) {
  while (!query.empty()) {
    const std::size_t amp = query.find('&');
    const std::string_view item = query.substr(0, amp);
    const std::size_t eq = item.find('=');
    if (eq == std::string_view::npos || eq == 0) {
      fail(uri, "query item '" + std::string(item) + "' is not key=value");
    }
    f(item.substr(0, eq), item.substr(eq + 1));
    query = amp == std::string_view::npos ? std::string_view{} : query.substr(amp + 1);
  }
}

void parse_filters(std::string_view uri, std::string_view list, bool extended,
                   std::vector<CanFilter>& out) {
  const std::uint32_t width = extended ? 0x1FFFFFFFu : 0x7FFu;
  while (!list.empty()) {
    const std::size_t comma = list.find(',');
    std::string_view item = list.substr(0, comma);
    const std::size_t colon = item.find(':');
    CanFilter f;
    f.extended = extended;
    auto strip = [](std::string_view h) {
      return h.starts_with("0x") || h.starts_with("0X") ? h.substr(2) : h;
    };
    if (colon == std::string_view::npos || !parse_number(strip(item.substr(0, colon)), 16, f.id) ||
        !parse_number(strip(item.substr(colon + 1)), 16, f.mask) || f.id > width ||
        f.mask > width) {
      fail(uri, "filter '" + std::string(item) + "' is not hex ID:MASK within " +
                    (extended ? "29" : "11") + " bits");
    }
    out.push_back(f);
    list = comma == std::string_view::npos ? std::string_view{} : list.substr(comma + 1);
  }
}

TransportUri parse_socketcan(std::string_view uri, std::string_view rest) {
  TransportUri t;
  t.kind = TransportKind::kSocketCan;
  const std::size_t q = rest.find('?');
  const std::string_view iface = rest.substr(0, q);
  if (!is_interface_name(iface)) {
    fail(uri, "'" + std::string(iface) + "' is not an interface name (1-15 of [A-Za-z0-9_.-])");
  }
  t.socketcan.interface = std::string(iface);
  if (q == std::string_view::npos) return t;
  for_each_param(uri, rest.substr(q + 1), [&](std::string_view key, std::string_view value) {
    if (key == "filter") {
      parse_filters(uri, value, true, t.socketcan.filters);
    } else if (key == "sff") {
      parse_filters(uri, value, false, t.socketcan.filters);
    } else if (key == "errors") {
      if (value != "0" && value != "1") fail(uri, "errors must be 0 or 1");
      t.socketcan.error_frames = value == "1";
    } else {
      fail(uri, "unknown socketcan parameter '" + std::string(key) + "'");
    }
  });
  return t;
}

TransportUri parse_udp(std::string_view uri, std::string_view rest) {
  TransportUri t;
  t.kind = TransportKind::kUdp;
  const std::size_t q = rest.find('?');
  const std::string_view remote = rest.substr(0, q);
  bool have_local = false;
  if (q != std::string_view::npos) {
    for_each_param(uri, rest.substr(q + 1), [&](std::string_view key, std::string_view value) {
      if (key != "local") fail(uri, "unknown udp parameter '" + std::string(key) + "'");
      try {
        t.udp.local = parse_ipv4_endpoint(value, true, true);
      } catch (const std::invalid_argument& e) {
        fail(uri, std::string("local: ") + e.what());
      }
      have_local = true;
    });
  }
  if (remote.empty()) {
    if (!have_local) fail(uri, "listen mode (no remote) needs ?local=[HOST:]PORT");
    return t;  // listen mode: udp.remote stays empty
  }
  try {
    t.udp.remote = parse_ipv4_endpoint(remote, false, false);
  } catch (const std::invalid_argument& e) {
    fail(uri, std::string("remote: ") + e.what());
  }
  return t;
}

}  // namespace

Ipv4Endpoint parse_ipv4_endpoint(std::string_view text, bool host_optional, bool allow_port_zero) {
  Ipv4Endpoint e;
  const std::size_t colon = text.rfind(':');
  std::string_view port = text;
  if (colon != std::string_view::npos) {
    const std::string_view host = text.substr(0, colon);
    port = text.substr(colon + 1);
    if (!parse_ipv4(host, e.address)) {
      throw std::invalid_argument("'" + std::string(host) +
                                  "' is not a dotted IPv4 address or localhost");
    }
  } else if (!host_optional) {
    throw std::invalid_argument("'" + std::string(text) + "' needs the form HOST:PORT");
  }
  unsigned p = 0;
  if (!parse_number(port, 10, p) || p > 65535 || (p == 0 && !allow_port_zero)) {
    throw std::invalid_argument("port '" + std::string(port) + "' is not a number in " +
                                (allow_port_zero ? "0" : "1") + "..65535");
  }
  e.port = static_cast<std::uint16_t>(p);
  return e;
}

TransportUri parse_transport_uri(std::string_view uri) {
  if (uri == "inproc") return TransportUri{};
  const std::size_t sep = uri.find("://");
  if (sep == std::string_view::npos) {
    if (is_interface_name(uri)) return parse_socketcan(uri, uri);
    fail(uri, "not a URI and not an interface name");
  }
  const std::string_view scheme = uri.substr(0, sep);
  const std::string_view rest = uri.substr(sep + 3);
  if (scheme == "socketcan") return parse_socketcan(uri, rest);
  if (scheme == "udp") return parse_udp(uri, rest);
  fail(uri, "unknown scheme '" + std::string(scheme) + "'");
}

std::unique_ptr<CanTransport> open_transport(const TransportUri& uri) {
  switch (uri.kind) {
    case TransportKind::kSocketCan: return std::make_unique<SocketCanTransport>(uri.socketcan);
    case TransportKind::kUdp: return std::make_unique<UdpTransport>(uri.udp);
    case TransportKind::kInProcess: break;
  }
  throw std::invalid_argument(
      "open_transport: 'inproc' has two ends; wire them with make_socketpair_transports()");
}

}  // namespace hitch::vio

#pragma once
// The Host and Origin policies (pure, no Beast): which Host headers name this server (against
// DNS rebinding) and which Origins may send mutating requests and open WebSockets (against
// cross-site requests). docs/http-server.md states the policy.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hitch::http::detail {

/// "host[:port]" split; the host lower-cased, an IPv6 literal without its brackets.
struct Authority {
  std::string host;
  std::optional<unsigned> port;
};

/// Parses "name", "name:port", "1.2.3.4:80", "[::1]:8080". nullopt when malformed (empty host,
/// characters outside [A-Za-z0-9.-_] or, in brackets, [0-9A-Fa-f:.], port not in 1..65535).
[[nodiscard]] std::optional<Authority> parse_authority(std::string_view text);

struct HostPolicy {
  std::vector<std::string> allowed_hosts;  ///< ServerOptions::allowed_hosts.
  std::string bound_address;               ///< As bound; ignored when unspecified (0.0.0.0, ::).
  unsigned port = 0;                       ///< The bound port.
};

/// Whether a request's Host header names this server. `local_address` is the address the
/// connection arrived at (always acceptable with the bound port: a rebinding attack cannot make
/// a browser send a numeric Host of ours).
[[nodiscard]] bool host_allowed(std::string_view host_header, const HostPolicy& policy,
                                std::string_view local_address);

/// Whether a request with this Origin header may proceed: the same origin as `host_header`
/// (scheme http or https, default ports applied), or one of `allowed_origins` (compared
/// case-insensitively, a trailing '/' ignored). "null" and malformed origins are refused.
[[nodiscard]] bool origin_allowed(std::string_view origin, std::string_view host_header,
                                  const std::vector<std::string>& allowed_origins);

/// For ServerOptions::validate(): "http(s)://authority" without a path.
[[nodiscard]] bool valid_origin(std::string_view origin);

}  // namespace hitch::http::detail

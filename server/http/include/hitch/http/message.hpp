#pragma once
/// \file
/// The plain value types a request handler sees: no Beast or Asio type crosses this header. A
/// handler is a pure function of the request (Beast's handle_request), so routes are tested as
/// plain calls without a socket.

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace hitch::http {

/// One complete HTTP/1.1 request, as the server read it.
struct Request {
  std::string method;  ///< As sent, case-sensitive: "GET", "POST", ...
  std::string target;  ///< The raw request target: "/api/v1/runs?limit=10&from=2024-05-01".
  std::string path;    ///< The target's path, percent-decoded: "/api/v1/runs".
  /// The query parameters, percent-decoded ('+' is a space). "a" alone maps to "". When a key
  /// repeats, the first occurrence wins.
  std::map<std::string, std::string> query;
  /// Every header in arrival order; names lower-cased, values as sent.
  std::vector<std::pair<std::string, std::string>> headers;
  std::string body;            ///< At most ServerOptions::max_body_bytes.
  std::string remote_address;  ///< The peer's IP address: "127.0.0.1", "192.168.1.20", "::1".
  /// The peer is on a loopback address (127.0.0.0/8, ::1). Behind a reverse proxy on the same
  /// machine every request is "loopback": do not base trust on it there.
  bool loopback = false;

  /// The value of the first header called `name` (case-insensitive), or nullopt. The view points
  /// into this request.
  [[nodiscard]] std::optional<std::string_view> header(std::string_view name) const;
};

/// What the handler answers. The server adds Content-Length, Connection, `Server: hitch`,
/// `X-Content-Type-Options: nosniff` and, under /api/, `Cache-Control: no-store`.
struct Response {
  int status = 200;  ///< 200..599 (others are answered as 500). 204 and 304 drop the body.
  /// Extra headers. Content-Length, Transfer-Encoding and Connection are the server's and are
  /// ignored here; Content-Type comes from `content_type`.
  std::vector<std::pair<std::string, std::string>> headers;
  std::string body;
  std::string content_type = "application/json";  ///< Empty: no Content-Type header.
};

/// `{"error": {"code": "<code>", "message": "<message>"}}` with the given status. `code` is a
/// stable machine-readable identifier (snake_case), `message` human-readable text; both are
/// escaped as JSON strings (invalid UTF-8 becomes U+FFFD).
[[nodiscard]] Response json_error(int status, std::string_view code, std::string_view message);

/// `text` as a JSON string literal, quotes included: escapes `"`, `\` and control characters,
/// and replaces invalid UTF-8 by U+FFFD so that the result is always valid JSON.
[[nodiscard]] std::string json_quote(std::string_view text);

/// The application's routes. Called on one of the server's I/O threads, possibly on several at
/// once when ServerOptions::threads > 1: it must be thread-safe, and quick (it holds up every
/// other connection on its thread). It should not throw; if it does, the client gets 500.
using Handler = std::function<Response(const Request&)>;

}  // namespace hitch::http

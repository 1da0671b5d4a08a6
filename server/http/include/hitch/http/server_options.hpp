#pragma once
/// \file
/// Options of the HTTP/WebSocket server, validated once by the HttpServer constructor.
/// docs/http-server.md explains every default.

#include <chrono>
#include <cstddef>
#include <string>
#include <vector>

namespace hitch::http {

struct ServerOptions {
  /// IPv4 or IPv6 literal to bind ("127.0.0.1", "::1", "0.0.0.0"). Anything but loopback exposes
  /// the API to the network: an explicit configuration choice.
  std::string address = "127.0.0.1";
  unsigned short port = 8080;  ///< 0: the kernel picks one (HttpServer::bound_port()).
  int threads = 1;             ///< I/O threads running the handler; in [1, 64].
  /// Largest request line plus headers, bytes; more is answered 431. In [1024, 1 MiB].
  std::size_t max_header_bytes = 8192;
  /// Largest request body, bytes (Content-Length or the sum of the chunks); more is answered
  /// 413. In [0, 1 GiB].
  std::size_t max_body_bytes = 4 << 20;
  /// Once a request's first byte has arrived, the whole request must arrive within this; also the
  /// wait for the first request of a new connection. Slow clients are disconnected. >= 1 s.
  std::chrono::seconds read_timeout{10};
  /// A keep-alive connection waiting for its next request is closed after this; also the limit
  /// for writing a response, and the WebSocket idle timeout (a ping after half of it). >= 1 s.
  std::chrono::seconds idle_timeout{30};
  /// Open connections, WebSocket clients included; one more is answered 503 and closed. >= 1.
  std::size_t max_connections = 64;
  /// Largest message a WebSocket client may send, bytes; more closes it with 1009. In
  /// [16, 16 MiB].
  std::size_t max_ws_message_bytes = 4096;
  /// Origins ("http://tablet.local:8080") allowed besides the same origin on mutating requests
  /// and WebSocket upgrades. Empty: only same-origin (Origin, when present, must match Host).
  std::vector<std::string> allowed_origins;
  /// Host header values ("tractor.local", "tractor.local:8080", port optional) accepted; "*"
  /// accepts any. Empty: the bound address, localhost, 127.0.0.1, [::1] or the address the
  /// connection arrived at, with the bound port (protects against DNS rebinding).
  std::vector<std::string> allowed_hosts;
  /// Folder served for GET/HEAD outside /api/ and /metrics; empty: none (the handler gets all).
  std::string static_dir;
  std::string ws_path = "/api/v1/stream";  ///< WebSocket upgrades here go to the StreamHub.

  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

}  // namespace hitch::http

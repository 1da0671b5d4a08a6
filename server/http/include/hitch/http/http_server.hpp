#pragma once
/// \file
/// The generic HTTP/1.1 and WebSocket server (Boost.Beast behind a pimpl). It knows nothing of
/// hitch's domain: the application supplies a Handler for the routes and, optionally, a
/// StreamHub for the live stream. docs/http-server.md describes the limits and the policies.

#include <cstdint>
#include <memory>

#include "hitch/http/message.hpp"
#include "hitch/http/server_options.hpp"

namespace hitch::http {

class StreamHub;

/// Requests refused by the server itself, by reason (each is also counted in its status class).
struct RejectionStats {
  std::uint64_t header_too_large = 0;      ///< 431.
  std::uint64_t body_too_large = 0;        ///< 413.
  std::uint64_t timeout = 0;               ///< Closed: a request did not arrive in read_timeout.
  std::uint64_t bad_request = 0;           ///< 400 malformed, 505 not HTTP/1.1.
  std::uint64_t origin_refused = 0;        ///< 403.
  std::uint64_t host_refused = 0;          ///< 403.
  std::uint64_t too_many_connections = 0;  ///< 503, then closed (not counted as accepted).
};

/// Counters since start(); a consistent-enough snapshot (each counter is read atomically).
struct ServerStats {
  std::uint64_t connections_accepted = 0;
  std::uint64_t connections_open = 0;  ///< WebSocket clients included.
  /// Complete requests routed (static files, handler, upgrades); refusals count only in
  /// `rejected` and in their status class.
  std::uint64_t requests = 0;
  std::uint64_t websocket_upgrades = 0;
  std::uint64_t responses_2xx = 0;
  std::uint64_t responses_3xx = 0;
  std::uint64_t responses_4xx = 0;
  std::uint64_t responses_5xx = 0;
  RejectionStats rejected;
};

/// Order of checks for each request: parse limits (431/413/400) -> HTTP/1.1 (505) -> Host (403
/// host_refused) -> Origin on upgrades and POST/PUT/PATCH/DELETE (403 origin_refused) ->
/// WebSocket upgrade on ws_path (to the hub) -> static files (GET/HEAD outside /api/ and
/// /metrics) -> the handler. Refusals close the connection; the handler never sees them.
class HttpServer {
 public:
  /// Validates the options (std::invalid_argument naming the field; an empty handler too). The
  /// hub, when given, must outlive this server. Nothing is bound until start().
  HttpServer(const ServerOptions& options, Handler handler, StreamHub* hub = nullptr);
  /// Calls stop().
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  /// Binds, listens and starts the I/O threads; returns once the socket listens (connections
  /// are accepted from then on). Throws std::system_error naming the address and port when the
  /// socket cannot be bound (address in use, permission denied, address not available), and
  /// std::logic_error when called twice.
  void start();
  /// The port actually bound (useful with port 0); 0 before start().
  [[nodiscard]] unsigned short bound_port() const noexcept;
  /// Closes the listening socket and every connection (WebSocket clients too, without a close
  /// handshake), waits up to 2 s for them to end, stops the I/O threads and joins them (which
  /// waits for a handler still running). Idempotent; thread-safe, but not from inside a handler
  /// or a hub callback (it would join its own thread).
  void stop();
  [[nodiscard]] ServerStats stats() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hitch::http

#pragma once
/// \file
/// Fan-out of live messages to WebSocket clients, each through its own bounded queue. The
/// producer never waits for a client: a client that cannot keep up loses its oldest queued
/// messages, the loss is counted, and the client is told with `{"type":"dropped","count":N}`
/// sent just before its next message.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hitch/http/message.hpp"

namespace hitch::http {

namespace detail {
struct StreamHubAccess;
}

/// Identifies one WebSocket client for the hub's lifetime (never reused, starts at 1).
using StreamClientId = std::uint64_t;

struct StreamHubOptions {
  /// Messages queued per client beyond the one being written; in [1, 65536].
  std::size_t queue_capacity = 32;
  /// SO_SNDBUF of each client's socket, bytes (Linux doubles it for its bookkeeping): bounds
  /// what the kernel holds for a stalled client beyond the queue. The kernel's autotuning would
  /// let megabytes (minutes of 10 Hz telemetry) pile up before the queue drops anything.
  /// 0: keep the kernel's autotuning. In [0, 16 MiB].
  std::size_t send_buffer_bytes = 32768;
  /// Called before the handshake with the upgrade request (after the server's Host and Origin
  /// checks): return a Response to refuse the client with (e.g. 401), nullopt to accept. Empty:
  /// accept all. Called on an I/O thread: thread-safe and quick.
  std::function<std::optional<Response>(const Request&)> admit;
  /// A client finished its handshake. The request is the upgrade request (path, query, peer).
  std::function<void(StreamClientId, const Request&)> on_connect;
  /// A text message from a client (at most ServerOptions::max_ws_message_bytes). Called on the
  /// client's I/O strand, one message at a time per client: thread-safe and quick.
  std::function<void(StreamClientId, const std::string&)> on_message;
  /// The client is gone (closed, failed, or the server stopped). No message reaches it after.
  std::function<void(StreamClientId)> on_disconnect;

  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

struct StreamClientStats {
  StreamClientId id = 0;
  std::string remote_address;
  std::uint64_t sent = 0;      ///< Messages written to the socket (notices not included).
  std::uint64_t dropped = 0;   ///< Messages lost because the queue was full.
  std::uint64_t received = 0;  ///< Text messages received from the client.
  std::size_t queued = 0;      ///< Waiting now.
};

struct StreamHubStats {
  std::size_t clients = 0;    ///< Connected now.
  std::uint64_t sent = 0;     ///< Since construction, over every client ever connected.
  std::uint64_t dropped = 0;  ///< Since construction, over every client ever connected.
  std::vector<StreamClientStats> per_client;  ///< Connected clients, by id.
};

/// Thread-safe. Give it to an HttpServer, which passes it the upgrades on ServerOptions::ws_path.
/// It must outlive that server (it may be destroyed first only after HttpServer::stop()).
class StreamHub {
 public:
  /// Throws std::invalid_argument for invalid options.
  explicit StreamHub(StreamHubOptions options = {});
  ~StreamHub();
  StreamHub(const StreamHub&) = delete;
  StreamHub& operator=(const StreamHub&) = delete;

  /// Queues `message` (a text frame, typically JSON) for every connected client and returns
  /// without waiting for any socket: one allocation and, per client, a short critical section
  /// and at most one post to its I/O strand. Callable from any thread. A full queue drops its
  /// oldest message.
  void broadcast(std::string message);
  /// The same for one client; false when it is not connected.
  bool send(StreamClientId client, std::string message);
  [[nodiscard]] StreamHubStats stats() const;

 private:
  friend struct detail::StreamHubAccess;
  struct Impl;
  std::shared_ptr<Impl> impl_;  // shared with the WebSocket sessions
};

}  // namespace hitch::http

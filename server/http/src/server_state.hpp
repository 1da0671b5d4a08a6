#pragma once
// What every connection of one HttpServer shares (no Beast): options, handler, counters and the
// registry of open connections that stop() closes. Held by shared_ptr so that a connection
// outliving its server's Impl (in a handler being destroyed) never dangles.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <unordered_map>

#include "hitch/http/http_server.hpp"
#include "policy.hpp"
#include "static_files.hpp"

namespace hitch::http::detail {

/// A connection stop() can close: shut() posts the close to the connection's strand;
/// abandon() runs once the I/O threads are joined, for a connection that did not end in time
/// (a WebSocket session leaves its hub there, before the io_context is destroyed).
class Closable {
 public:
  virtual ~Closable() = default;
  virtual void shut() = 0;
  virtual void abandon() {}
};

class ConnectionRegistry;

/// Admission ticket of one open connection; released (the slot freed) when destroyed. An HTTP
/// session hands it on to the WebSocket session it upgrades into.
class ConnectionGuard {
 public:
  ConnectionGuard(std::shared_ptr<ConnectionRegistry> registry, std::uint64_t id);
  ~ConnectionGuard();
  ConnectionGuard(const ConnectionGuard&) = delete;
  ConnectionGuard& operator=(const ConnectionGuard&) = delete;
  /// Who stop() closes for this connection from now on.
  void attach(const std::weak_ptr<Closable>& owner);

 private:
  std::shared_ptr<ConnectionRegistry> registry_;
  std::uint64_t id_;
};

class ConnectionRegistry : public std::enable_shared_from_this<ConnectionRegistry> {
 public:
  explicit ConnectionRegistry(std::size_t max_connections) : max_(max_connections) {}
  /// A ticket, or nullptr when max_connections are open or the server is stopping.
  std::shared_ptr<ConnectionGuard> admit();
  /// Refuses new connections and shuts every open one.
  void shut_all();
  /// abandon() on every connection still open (after the I/O threads have been joined).
  void abandon_all();
  /// Waits until every ticket is released; false on timeout.
  bool wait_empty(std::chrono::milliseconds timeout);
  std::size_t open() const;

 private:
  friend class ConnectionGuard;
  void attach(std::uint64_t id, const std::weak_ptr<Closable>& owner);
  void release(std::uint64_t id);

  mutable std::mutex mutex_;
  std::condition_variable empty_;
  std::unordered_map<std::uint64_t, std::weak_ptr<Closable>> open_;
  std::uint64_t next_id_ = 1;
  std::size_t max_;
  bool stopping_ = false;
};

struct Counters {
  std::atomic<std::uint64_t> accepted{0};
  std::atomic<std::uint64_t> requests{0};
  std::atomic<std::uint64_t> upgrades{0};
  std::atomic<std::uint64_t> status_2xx{0};
  std::atomic<std::uint64_t> status_3xx{0};
  std::atomic<std::uint64_t> status_4xx{0};
  std::atomic<std::uint64_t> status_5xx{0};
  std::atomic<std::uint64_t> header_too_large{0};
  std::atomic<std::uint64_t> body_too_large{0};
  std::atomic<std::uint64_t> timeout{0};
  std::atomic<std::uint64_t> bad_request{0};
  std::atomic<std::uint64_t> origin_refused{0};
  std::atomic<std::uint64_t> host_refused{0};
  std::atomic<std::uint64_t> too_many_connections{0};

  void count_status(int status) noexcept;
  [[nodiscard]] ServerStats snapshot(std::uint64_t open) const noexcept;
};

struct ServerState {
  ServerOptions options;
  Handler handler;
  StreamHub* hub = nullptr;
  std::optional<StaticFiles> static_files;
  HostPolicy host_policy;  // port filled in by start()
  Counters counters;
  std::shared_ptr<ConnectionRegistry> registry;
};

}  // namespace hitch::http::detail

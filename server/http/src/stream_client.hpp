#pragma once
// The hub's side of one WebSocket client (no Beast): its bounded queue and counters, and the
// hub's registry of clients. The WebSocket session (ws_session.cpp) drains the queue.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "hitch/http/stream_hub.hpp"

namespace hitch::http::detail {

using SharedText = std::shared_ptr<const std::string>;

/// One frame to write: a message, or the dropped notice that precedes the next message.
struct Frame {
  SharedText text;  ///< null: nothing to write, the writer is idle until the next push wakes it
  bool notice = false;
};

/// A ring of at most `capacity` messages shared by the producers (push, any thread) and the one
/// writer (next/written, the session's strand). Every critical section is a few pointer moves;
/// none does I/O. `wake` (it posts to the strand) is called, under the lock, when a push finds
/// the writer idle, so at most one wake is outstanding and none follows close().
class StreamClient {
 public:
  StreamClient(StreamClientId id, std::string remote_address, std::size_t capacity,
               std::function<void()> wake);

  [[nodiscard]] StreamClientId id() const noexcept { return id_; }
  /// Queues a message; returns 1 when the oldest queued one was dropped for room, else 0.
  std::uint64_t push(SharedText message);
  /// The next frame for the writer: the dropped notice first when messages were lost since the
  /// last frame, then the oldest message.
  [[nodiscard]] Frame next();
  void written(const Frame& frame);
  void received();
  /// No more frames or wakes; the queue is freed.
  void close();
  [[nodiscard]] StreamClientStats stats() const;

 private:
  const StreamClientId id_;
  const std::string remote_address_;
  mutable std::mutex mutex_;
  std::vector<SharedText> ring_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
  std::uint64_t pending_dropped_ = 0;
  std::uint64_t dropped_ = 0;
  std::uint64_t sent_ = 0;
  std::uint64_t received_ = 0;
  bool writer_active_ = false;
  bool closed_ = false;
  std::function<void()> wake_;
};

/// `{"type":"dropped","count":N}`.
[[nodiscard]] std::string dropped_notice(std::uint64_t count);

}  // namespace hitch::http::detail

namespace hitch::http {

struct StreamHub::Impl {
  explicit Impl(StreamHubOptions o) : options(std::move(o)) {}

  /// Registers a client once its handshake is done.
  std::shared_ptr<detail::StreamClient> add(std::string remote_address, std::function<void()> wake);
  void remove(StreamClientId id);

  const StreamHubOptions options;
  mutable std::mutex mutex;  // guards clients and next_id; taken before a client's own mutex
  std::vector<std::shared_ptr<detail::StreamClient>> clients;
  StreamClientId next_id = 1;
  std::atomic<std::uint64_t> sent{0};
  std::atomic<std::uint64_t> dropped{0};
};

namespace detail {
struct StreamHubAccess {
  using Impl = StreamHub::Impl;
  static std::shared_ptr<Impl> impl(StreamHub& hub) { return hub.impl_; }
};
using HubImpl = StreamHubAccess::Impl;  // for the WebSocket and HTTP sessions
}  // namespace detail

}  // namespace hitch::http

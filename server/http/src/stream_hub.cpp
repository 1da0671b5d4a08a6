#include "hitch/http/stream_hub.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "stream_client.hpp"

namespace hitch::http {

namespace detail {

std::string dropped_notice(std::uint64_t count) {
  return "{\"type\":\"dropped\",\"count\":" + std::to_string(count) + "}";
}

StreamClient::StreamClient(StreamClientId id, std::string remote_address, std::size_t capacity,
                           std::function<void()> wake)
    : id_(id),
      remote_address_(std::move(remote_address)),
      ring_(capacity),
      wake_(std::move(wake)) {}

std::uint64_t StreamClient::push(SharedText message) {
  const std::lock_guard lock(mutex_);
  if (closed_) return 0;
  std::uint64_t lost = 0;
  if (size_ == ring_.size()) {  // full: the oldest goes
    ring_[head_].reset();
    head_ = (head_ + 1) % ring_.size();
    --size_;
    ++pending_dropped_;
    ++dropped_;
    lost = 1;
  }
  ring_[(head_ + size_) % ring_.size()] = std::move(message);
  ++size_;
  if (!writer_active_) {
    writer_active_ = true;
    wake_();
  }
  return lost;
}

Frame StreamClient::next() {
  const std::lock_guard lock(mutex_);
  if (closed_) return {};
  if (pending_dropped_ > 0) {
    Frame notice{std::make_shared<const std::string>(dropped_notice(pending_dropped_)), true};
    pending_dropped_ = 0;
    return notice;
  }
  if (size_ == 0) {
    writer_active_ = false;
    return {};
  }
  Frame frame{std::move(ring_[head_]), false};
  head_ = (head_ + 1) % ring_.size();
  --size_;
  return frame;
}

void StreamClient::written(const Frame& frame) {
  if (frame.notice) return;
  const std::lock_guard lock(mutex_);
  ++sent_;
}

void StreamClient::received() {
  const std::lock_guard lock(mutex_);
  ++received_;
}

void StreamClient::close() {
  std::function<void()> wake;
  std::vector<SharedText> ring;
  {
    const std::lock_guard lock(mutex_);
    closed_ = true;
    wake.swap(wake_);
    ring.swap(ring_);
    size_ = 0;
  }
}  // the executor and the messages are released outside the lock

StreamClientStats StreamClient::stats() const {
  const std::lock_guard lock(mutex_);
  return StreamClientStats{id_, remote_address_, sent_, dropped_, received_, size_};
}

}  // namespace detail

void StreamHubOptions::validate() const {
  if (queue_capacity < 1 || queue_capacity > 65536) {
    throw std::invalid_argument("stream hub: queue_capacity must be in [1, 65536]");
  }
  if (send_buffer_bytes > (std::size_t{16} << 20)) {
    throw std::invalid_argument("stream hub: send_buffer_bytes must be in [0, 16 MiB]");
  }
}

std::shared_ptr<detail::StreamClient> StreamHub::Impl::add(std::string remote_address,
                                                           std::function<void()> wake) {
  const std::lock_guard lock(mutex);
  auto client = std::make_shared<detail::StreamClient>(next_id++, std::move(remote_address),
                                                       options.queue_capacity, std::move(wake));
  clients.push_back(client);
  return client;
}

void StreamHub::Impl::remove(StreamClientId id) {
  std::shared_ptr<detail::StreamClient> removed;  // destroyed outside the lock
  const std::lock_guard lock(mutex);
  const auto it = std::find_if(clients.begin(), clients.end(),
                               [id](const auto& client) { return client->id() == id; });
  if (it == clients.end()) return;
  removed = std::move(*it);
  clients.erase(it);
}

StreamHub::StreamHub(StreamHubOptions options) {
  options.validate();
  impl_ = std::make_shared<Impl>(std::move(options));
}

StreamHub::~StreamHub() = default;

void StreamHub::broadcast(std::string message) {
  const auto shared = std::make_shared<const std::string>(std::move(message));
  std::uint64_t lost = 0;
  {
    const std::lock_guard lock(impl_->mutex);
    for (const auto& client : impl_->clients) lost += client->push(shared);
  }
  if (lost > 0) impl_->dropped.fetch_add(lost, std::memory_order_relaxed);
}

bool StreamHub::send(StreamClientId client, std::string message) {
  auto shared = std::make_shared<const std::string>(std::move(message));
  const std::lock_guard lock(impl_->mutex);
  for (const auto& c : impl_->clients) {
    if (c->id() != client) continue;
    impl_->dropped.fetch_add(c->push(std::move(shared)), std::memory_order_relaxed);
    return true;
  }
  return false;
}

StreamHubStats StreamHub::stats() const {
  StreamHubStats stats;
  const std::lock_guard lock(impl_->mutex);
  stats.clients = impl_->clients.size();
  stats.sent = impl_->sent.load(std::memory_order_relaxed);
  stats.dropped = impl_->dropped.load(std::memory_order_relaxed);
  stats.per_client.reserve(impl_->clients.size());
  for (const auto& client : impl_->clients) stats.per_client.push_back(client->stats());
  return stats;
}

}  // namespace hitch::http

#include "server_state.hpp"

#include <vector>

namespace hitch::http::detail {

ConnectionGuard::ConnectionGuard(std::shared_ptr<ConnectionRegistry> registry, std::uint64_t id)
    : registry_(std::move(registry)), id_(id) {}

ConnectionGuard::~ConnectionGuard() { registry_->release(id_); }

void ConnectionGuard::attach(const std::weak_ptr<Closable>& owner) {
  registry_->attach(id_, owner);
}

std::shared_ptr<ConnectionGuard> ConnectionRegistry::admit() {
  std::uint64_t id = 0;
  {
    const std::lock_guard lock(mutex_);
    if (stopping_ || open_.size() >= max_) return nullptr;
    id = next_id_++;
    open_.emplace(id, std::weak_ptr<Closable>{});
  }
  return std::make_shared<ConnectionGuard>(shared_from_this(), id);
}

void ConnectionRegistry::attach(std::uint64_t id, const std::weak_ptr<Closable>& owner) {
  bool shut_now = false;
  {
    const std::lock_guard lock(mutex_);
    const auto it = open_.find(id);
    if (it != open_.end()) it->second = owner;
    shut_now = stopping_;
  }
  if (shut_now) {
    if (auto closable = owner.lock()) closable->shut();
  }
}

void ConnectionRegistry::release(std::uint64_t id) {
  const std::lock_guard lock(mutex_);
  open_.erase(id);
  if (open_.empty()) empty_.notify_all();
}

void ConnectionRegistry::shut_all() {
  std::vector<std::weak_ptr<Closable>> owners;
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
    owners.reserve(open_.size());
    for (const auto& [id, owner] : open_) owners.push_back(owner);
  }
  for (const auto& owner : owners) {  // shut() posts; no lock held
    if (auto closable = owner.lock()) closable->shut();
  }
}

void ConnectionRegistry::abandon_all() {
  std::vector<std::weak_ptr<Closable>> owners;
  {
    const std::lock_guard lock(mutex_);
    for (const auto& [id, owner] : open_) owners.push_back(owner);
  }
  for (const auto& owner : owners) {
    if (auto closable = owner.lock()) closable->abandon();
  }
}

bool ConnectionRegistry::wait_empty(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  return empty_.wait_for(lock, timeout, [this] { return open_.empty(); });
}

std::size_t ConnectionRegistry::open() const {
  const std::lock_guard lock(mutex_);
  return open_.size();
}

void Counters::count_status(int status) noexcept {
  if (status >= 500) {
    status_5xx.fetch_add(1, std::memory_order_relaxed);
  } else if (status >= 400) {
    status_4xx.fetch_add(1, std::memory_order_relaxed);
  } else if (status >= 300) {
    status_3xx.fetch_add(1, std::memory_order_relaxed);
  } else if (status >= 200) {
    status_2xx.fetch_add(1, std::memory_order_relaxed);
  }
}

ServerStats Counters::snapshot(std::uint64_t open) const noexcept {
  const auto get = [](const std::atomic<std::uint64_t>& c) {
    return c.load(std::memory_order_relaxed);
  };
  ServerStats s;
  s.connections_accepted = get(accepted);
  s.connections_open = open;
  s.requests = get(requests);
  s.websocket_upgrades = get(upgrades);
  s.responses_2xx = get(status_2xx);
  s.responses_3xx = get(status_3xx);
  s.responses_4xx = get(status_4xx);
  s.responses_5xx = get(status_5xx);
  s.rejected.header_too_large = get(header_too_large);
  s.rejected.body_too_large = get(body_too_large);
  s.rejected.timeout = get(timeout);
  s.rejected.bad_request = get(bad_request);
  s.rejected.origin_refused = get(origin_refused);
  s.rejected.host_refused = get(host_refused);
  s.rejected.too_many_connections = get(too_many_connections);
  return s;
}

}  // namespace hitch::http::detail

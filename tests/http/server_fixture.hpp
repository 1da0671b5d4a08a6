#pragma once
// Test helper: an HttpServer on 127.0.0.1 with a kernel-chosen port and a handler that records
// every request it sees and echoes a summary of it as JSON.

#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "hitch/http/http_server.hpp"
#include "hitch/http/stream_hub.hpp"

namespace hitch::testing::http {

/// The options the tests start from: port 0, otherwise the defaults.
inline hitch::http::ServerOptions test_options() {
  hitch::http::ServerOptions options;
  options.port = 0;
  return options;
}

/// Hub options with this queue capacity, the rest defaults.
inline hitch::http::StreamHubOptions capacity(std::size_t queue_capacity) {
  hitch::http::StreamHubOptions options;
  options.queue_capacity = queue_capacity;
  return options;
}

/// Every request the handler saw, thread-safe.
class Recorder {
 public:
  void add(const hitch::http::Request& request) {
    const std::lock_guard lock(mutex_);
    requests_.push_back(request);
  }
  std::vector<hitch::http::Request> requests() const {
    const std::lock_guard lock(mutex_);
    return requests_;
  }
  std::size_t size() const {
    const std::lock_guard lock(mutex_);
    return requests_.size();
  }

 private:
  mutable std::mutex mutex_;
  std::vector<hitch::http::Request> requests_;
};

/// Records the request and answers 200 {"path": ..., "bytes": body size}.
inline hitch::http::Handler recording_handler(std::shared_ptr<Recorder> recorder) {
  return [recorder](const hitch::http::Request& request) {
    recorder->add(request);
    hitch::http::Response response;
    response.body = "{\"path\":" + hitch::http::json_quote(request.path) +
                    ",\"bytes\":" + std::to_string(request.body.size()) + "}";
    return response;
  };
}

/// A started server; stopped when destroyed.
struct TestServer {
  explicit TestServer(hitch::http::ServerOptions options = test_options(),
                      hitch::http::StreamHub* hub = nullptr)
      : recorder(std::make_shared<Recorder>()), server(options, recording_handler(recorder), hub) {
    server.start();
  }
  unsigned short port() const { return server.bound_port(); }
  std::string host() const { return "127.0.0.1:" + std::to_string(port()); }

  std::shared_ptr<Recorder> recorder;
  hitch::http::HttpServer server;
};

/// Polls `condition` every 5 ms until it holds or `timeout` passes; returns its last value.
template <class Condition>
bool eventually(Condition&& condition,
                std::chrono::milliseconds timeout = std::chrono::milliseconds(5000)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

}  // namespace hitch::testing::http

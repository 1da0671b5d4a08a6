#pragma once
// Test helper: an HTTP/1.1 and WebSocket client on a real socket (Boost.Beast, compiled once in
// beast_client.cpp so that the test files themselves stay Beast-free and quick to build). Every
// operation is bounded by a timeout: a misbehaving server fails a test instead of hanging it.

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace hitch::testing::http {

using Headers = std::vector<std::pair<std::string, std::string>>;

struct Reply {
  int status = 0;
  Headers headers;  ///< Names lower-cased.
  std::string body;
  bool keep_alive = false;
  [[nodiscard]] std::optional<std::string> header(std::string_view name) const;
};

/// Default timeout of one client operation.
inline constexpr std::chrono::milliseconds kClientTimeout{5000};

/// One TCP connection to 127.0.0.1:port. Throws std::runtime_error on errors and timeouts.
class Connection {
 public:
  /// receive_buffer_bytes > 0 sets SO_RCVBUF before connecting.
  explicit Connection(unsigned short port, int receive_buffer_bytes = 0);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  /// Sends a request and reads the reply. Host is 127.0.0.1:port unless `headers` has one
  /// (an empty Host value sends none). The body gets a Content-Length, or is sent chunked.
  Reply request(std::string_view method, std::string_view target, const Headers& headers = {},
                std::string body = {}, bool chunked = false);
  void send_raw(std::string_view bytes);
  Reply read_reply(bool head = false);
  /// Waits for the server to close the connection (EOF or reset), discarding what it sends;
  /// false when it is still open after `timeout`.
  bool wait_closed(std::chrono::milliseconds timeout);
  [[nodiscard]] unsigned short port() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One request on a new connection.
Reply request(unsigned short port, std::string_view method, std::string_view target,
              const Headers& headers = {}, std::string body = {});

/// A WebSocket client of 127.0.0.1:port.
class WsClient {
 public:
  /// Connects and shakes hands. `origin` empty: no Origin header. When the server declines,
  /// open() is false and declined_status() is its HTTP status.
  explicit WsClient(unsigned short port, std::string_view target = "/api/v1/stream",
                    std::string_view origin = {}, int receive_buffer_bytes = 0);
  ~WsClient();
  WsClient(const WsClient&) = delete;
  WsClient& operator=(const WsClient&) = delete;

  [[nodiscard]] bool open() const noexcept;
  [[nodiscard]] int declined_status() const noexcept;
  /// The next message; nullopt when the connection closed (close_code() then tells why) or
  /// nothing arrived within `timeout` (timed_out()).
  std::optional<std::string> read(std::chrono::milliseconds timeout = kClientTimeout);
  void write(std::string_view text);
  [[nodiscard]] int close_code() const noexcept;  ///< From the server's close frame; 0: none.
  [[nodiscard]] bool timed_out() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hitch::testing::http

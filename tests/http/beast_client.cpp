#include "beast_client.hpp"

// clang-format off
#include <utility>  // before Asio (Boost 1.74 with C++20)
// clang-format on

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <cctype>
#include <stdexcept>

namespace hitch::testing::http {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace bhttp = boost::beast::http;
namespace websocket = boost::beast::websocket;
using tcp = asio::ip::tcp;

namespace {

std::string lower(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

/// Runs one asynchronous operation to completion or until `timeout`; on timeout the socket is
/// closed (the operation then completes with an error) and asio::error::timed_out returned.
template <class Start>
beast::error_code run_op(asio::io_context& ioc, tcp::socket& socket,
                         std::chrono::milliseconds timeout, Start&& start) {
  std::optional<beast::error_code> result;
  start([&result](beast::error_code ec, auto&&...) { result = ec; });
  ioc.restart();
  ioc.run_for(timeout);
  if (result) return *result;
  beast::error_code ignored;
  socket.close(ignored);
  ioc.restart();
  ioc.run();
  return asio::error::timed_out;
}

tcp::socket connect_socket(asio::io_context& ioc, unsigned short port, int receive_buffer_bytes) {
  tcp::socket socket(ioc);
  socket.open(tcp::v4());
  if (receive_buffer_bytes > 0) {
    socket.set_option(asio::socket_base::receive_buffer_size(receive_buffer_bytes));
  }
  socket.connect(tcp::endpoint(asio::ip::make_address_v4("127.0.0.1"), port));
  return socket;
}

void check(beast::error_code ec, const char* what) {
  if (ec) throw std::runtime_error(std::string("test client: ") + what + ": " + ec.message());
}

}  // namespace

std::optional<std::string> Reply::header(std::string_view name) const {
  const std::string key = lower(name);
  for (const auto& [k, v] : headers) {
    if (k == key) return v;
  }
  return std::nullopt;
}

struct Connection::Impl {
  Impl(unsigned short p, int receive_buffer_bytes)
      : port(p), socket(connect_socket(ioc, p, receive_buffer_bytes)) {}
  unsigned short port;
  asio::io_context ioc;
  tcp::socket socket;
  beast::flat_buffer buffer;
};

Connection::Connection(unsigned short port, int receive_buffer_bytes)
    : impl_(std::make_unique<Impl>(port, receive_buffer_bytes)) {}

Connection::~Connection() = default;

unsigned short Connection::port() const noexcept { return impl_->port; }

Reply Connection::request(std::string_view method, std::string_view target, const Headers& headers,
                          std::string body, bool chunked) {
  bhttp::request<bhttp::string_body> req;
  req.method_string(method);
  req.target(target);
  req.version(11);
  bool host_given = false;
  for (const auto& [name, value] : headers) {
    if (lower(name) == "host") {
      host_given = true;
      if (value.empty()) continue;
    }
    req.insert(name, value);
  }
  if (!host_given) req.set(bhttp::field::host, "127.0.0.1:" + std::to_string(impl_->port));
  req.body() = std::move(body);
  if (chunked) {
    req.chunked(true);
  } else if (!req.body().empty() || method == "POST" || method == "PUT") {
    req.content_length(req.body().size());
  }
  check(run_op(impl_->ioc, impl_->socket, kClientTimeout,
               [&](auto handler) { bhttp::async_write(impl_->socket, req, std::move(handler)); }),
        "write");
  return read_reply(method == "HEAD");
}

void Connection::send_raw(std::string_view bytes) {
  check(run_op(impl_->ioc, impl_->socket, kClientTimeout,
               [&](auto handler) {
                 asio::async_write(impl_->socket, asio::buffer(bytes.data(), bytes.size()),
                                   std::move(handler));
               }),
        "write");
}

Reply Connection::read_reply(bool head) {
  bhttp::response_parser<bhttp::string_body> parser;
  parser.body_limit(std::uint64_t{1} << 30);
  parser.skip(head);
  check(run_op(impl_->ioc, impl_->socket, kClientTimeout,
               [&](auto handler) {
                 bhttp::async_read(impl_->socket, impl_->buffer, parser, std::move(handler));
               }),
        "read");
  auto& res = parser.get();
  Reply reply;
  reply.status = static_cast<int>(res.result_int());
  for (const auto& field : res) {
    reply.headers.emplace_back(lower(field.name_string()), std::string(field.value()));
  }
  reply.body = std::move(res.body());
  reply.keep_alive = res.keep_alive();
  return reply;
}

bool Connection::wait_closed(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::array<char, 4096> scratch{};
  impl_->buffer.consume(impl_->buffer.size());
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return false;
    const auto ec = run_op(impl_->ioc, impl_->socket, left, [&](auto handler) {
      impl_->socket.async_read_some(asio::buffer(scratch), std::move(handler));
    });
    if (ec == asio::error::timed_out) return false;
    if (ec) return true;  // eof, connection reset
  }
}

Reply request(unsigned short port, std::string_view method, std::string_view target,
              const Headers& headers, std::string body) {
  Connection connection(port);
  return connection.request(method, target, headers, std::move(body));
}

struct WsClient::Impl {
  asio::io_context ioc;
  websocket::stream<tcp::socket> ws{ioc};
  beast::flat_buffer buffer;
  bool open = false;
  bool timed_out = false;
  int declined_status = 0;
};

WsClient::WsClient(unsigned short port, std::string_view target, std::string_view origin,
                   int receive_buffer_bytes)
    : impl_(std::make_unique<Impl>()) {
  impl_->ws.next_layer() = connect_socket(impl_->ioc, port, receive_buffer_bytes);
  const std::string origin_value(origin);
  impl_->ws.set_option(
      websocket::stream_base::decorator([origin_value](websocket::request_type& req) {
        if (!origin_value.empty()) req.set(bhttp::field::origin, origin_value);
      }));
  websocket::response_type res;
  const std::string host = "127.0.0.1:" + std::to_string(port);
  const auto ec = run_op(impl_->ioc, impl_->ws.next_layer(), kClientTimeout, [&](auto handler) {
    impl_->ws.async_handshake(res, host, target, std::move(handler));
  });
  if (ec == websocket::error::upgrade_declined) {
    impl_->declined_status = static_cast<int>(res.result_int());
    return;
  }
  check(ec, "websocket handshake");
  impl_->open = true;
}

WsClient::~WsClient() = default;

bool WsClient::open() const noexcept { return impl_->open; }
int WsClient::declined_status() const noexcept { return impl_->declined_status; }
bool WsClient::timed_out() const noexcept { return impl_->timed_out; }
int WsClient::close_code() const noexcept { return static_cast<int>(impl_->ws.reason().code); }

std::optional<std::string> WsClient::read(std::chrono::milliseconds timeout) {
  if (!impl_->open) return std::nullopt;
  const auto ec = run_op(impl_->ioc, impl_->ws.next_layer(), timeout, [&](auto handler) {
    impl_->ws.async_read(impl_->buffer, std::move(handler));
  });
  if (ec) {
    impl_->timed_out = ec == asio::error::timed_out;
    impl_->open = false;
    return std::nullopt;
  }
  std::string text = beast::buffers_to_string(impl_->buffer.data());
  impl_->buffer.consume(impl_->buffer.size());
  return text;
}

void WsClient::write(std::string_view text) {
  impl_->ws.text(true);
  check(run_op(impl_->ioc, impl_->ws.next_layer(), kClientTimeout,
               [&](auto handler) {
                 impl_->ws.async_write(asio::buffer(text.data(), text.size()), std::move(handler));
               }),
        "websocket write");
}

}  // namespace hitch::testing::http

#include "hitch/http/http_server.hpp"

#include <atomic>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <vector>

#include "asio.hpp"
#include "hitch/http/stream_hub.hpp"
#include "http_session.hpp"
#include "server_state.hpp"

namespace hitch::http {

namespace {
constexpr std::chrono::seconds kStopGrace{2};
constexpr std::chrono::milliseconds kAcceptRetry{100};
}  // namespace

struct HttpServer::Impl {
  explicit Impl(std::shared_ptr<detail::ServerState> s)
      : state(std::move(s)), ioc(state->options.threads) {}

  void accept();
  void on_accept(detail::error_code ec, detail::tcp::socket socket);

  std::shared_ptr<detail::ServerState> state;
  detail::asio::io_context ioc;  // after state: destroyed first
  std::optional<detail::tcp::acceptor> acceptor;
  std::optional<detail::asio::steady_timer> retry;
  std::vector<std::thread> threads;
  std::atomic<unsigned short> port{0};
  std::mutex lifecycle;
  bool started = false;
  bool stopped = false;
};

void HttpServer::Impl::accept() {
  acceptor->async_accept(detail::asio::make_strand(ioc),
                         [this](detail::error_code ec, detail::tcp::socket socket) {
                           on_accept(ec, std::move(socket));
                         });
}

void HttpServer::Impl::on_accept(detail::error_code ec, detail::tcp::socket socket) {
  if (!acceptor->is_open() || ec == detail::asio::error::operation_aborted) return;  // stop()
  if (ec) {  // out of descriptors, a reset before accept...: retry without spinning
    retry->expires_after(kAcceptRetry);
    retry->async_wait([this](detail::error_code wec) {
      if (!wec && acceptor->is_open()) accept();
    });
    return;
  }
  if (auto guard = state->registry->admit()) {
    state->counters.accepted.fetch_add(1);
    detail::start_http_session(std::move(socket), state, std::move(guard));
  } else {
    state->counters.too_many_connections.fetch_add(1);
    detail::refuse_connection(std::move(socket), state);
  }
  accept();
}

HttpServer::HttpServer(const ServerOptions& options, Handler handler, StreamHub* hub) {
  options.validate();
  if (!handler) throw std::invalid_argument("http server: the handler is empty");
  auto state = std::make_shared<detail::ServerState>();
  state->options = options;
  state->handler = std::move(handler);
  state->hub = hub;
  if (!options.static_dir.empty()) state->static_files.emplace(options.static_dir);
  state->host_policy.allowed_hosts = options.allowed_hosts;
  state->host_policy.bound_address = options.address;
  state->registry = std::make_shared<detail::ConnectionRegistry>(options.max_connections);
  impl_ = std::make_unique<Impl>(std::move(state));
}

HttpServer::~HttpServer() { stop(); }

void HttpServer::start() {
  const std::lock_guard lock(impl_->lifecycle);
  if (impl_->started) throw std::logic_error("http server: start() called twice");
  const ServerOptions& options = impl_->state->options;
  const auto fail = [&](const detail::error_code& ec, const char* step) {
    throw std::system_error(std::error_code(ec.value(), std::system_category()),
                            "http server: cannot " + std::string(step) + " " + options.address +
                                ":" + std::to_string(options.port));
  };
  const detail::tcp::endpoint endpoint(detail::asio::ip::make_address(options.address),
                                       options.port);
  auto& acceptor = impl_->acceptor.emplace(detail::asio::make_strand(impl_->ioc));
  detail::error_code ec;
  acceptor.open(endpoint.protocol(), ec);
  if (ec) fail(ec, "open a socket for");
  acceptor.set_option(detail::asio::socket_base::reuse_address(true), ec);
  if (ec) fail(ec, "set SO_REUSEADDR on");
  acceptor.bind(endpoint, ec);
  if (ec) fail(ec, "bind");
  acceptor.listen(detail::asio::socket_base::max_listen_connections, ec);
  if (ec) fail(ec, "listen on");
  const unsigned short port = acceptor.local_endpoint(ec).port();
  impl_->port = port;
  impl_->state->host_policy.port = port;  // before any session reads it
  impl_->retry.emplace(acceptor.get_executor());
  impl_->started = true;
  impl_->accept();
  for (int i = 0; i < options.threads; ++i) {
    impl_->threads.emplace_back([impl = impl_.get()] {
      for (;;) {
        try {
          impl->ioc.run();
          return;
        } catch (...) {  // a handler threw past every catch: keep serving the others
        }
      }
    });
  }
}

unsigned short HttpServer::bound_port() const noexcept { return impl_->port; }

void HttpServer::stop() {
  const std::lock_guard lock(impl_->lifecycle);
  if (!impl_->started || impl_->stopped) return;
  impl_->stopped = true;
  detail::asio::post(impl_->acceptor->get_executor(), [impl = impl_.get()] {
    detail::error_code ec;
    impl->acceptor->close(ec);
    impl->retry->cancel();
  });
  impl_->state->registry->shut_all();
  impl_->state->registry->wait_empty(kStopGrace);
  impl_->ioc.stop();
  for (auto& thread : impl_->threads) thread.join();
  impl_->threads.clear();
  impl_->state->registry->abandon_all();  // sessions that did not end in time leave their hub
}

ServerStats HttpServer::stats() const noexcept {
  return impl_->state->counters.snapshot(impl_->state->registry->open());
}

}  // namespace hitch::http

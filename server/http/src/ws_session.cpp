#include "ws_session.hpp"

#include <string>
#include <utility>

namespace hitch::http::detail {

namespace {

/// One WebSocket client. Every member is touched on the connection's strand only, except by
/// abandon() (called by stop() once the I/O threads have been joined). The hub's producers
/// reach it only through the StreamClient queue and the wake it posts to the strand.
class WsSession : public Closable, public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(std::shared_ptr<HubImpl> hub, beast::tcp_stream&& stream, Request request,
            StreamLimits limits, std::shared_ptr<ConnectionGuard> guard)
      : ws_(std::move(stream)),
        executor_(ws_.get_executor()),
        hub_(std::move(hub)),
        request_(std::move(request)),
        limits_(limits),
        guard_(std::move(guard)) {}

  ~WsSession() override { finish(); }

  void start(BeastRequest upgrade) {
    guard_->attach(weak_from_this());
    beast::get_lowest_layer(ws_).expires_never();  // the websocket has its own timeouts
    if (hub_->options.send_buffer_bytes > 0) {
      beast::error_code ec;  // best effort: the queue still bounds what we hold
      beast::get_lowest_layer(ws_).socket().set_option(
          asio::socket_base::send_buffer_size(static_cast<int>(hub_->options.send_buffer_bytes)),
          ec);
    }
    auto timeouts = websocket::stream_base::timeout::suggested(beast::role_type::server);
    timeouts.idle_timeout = limits_.idle_timeout;
    ws_.set_option(timeouts);
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& res) { res.set(bhttp::field::server, "hitch"); }));
    ws_.read_message_max(limits_.max_message_bytes);
    ws_.auto_fragment(false);
    ws_.text(true);
    upgrade_ = std::move(upgrade);
    ws_.async_accept(upgrade_,
                     [self = shared_from_this()](beast::error_code ec) { self->on_accept(ec); });
  }

  void shut() override {
    asio::post(executor_, [self = shared_from_this()] {
      beast::error_code ec;
      beast::get_lowest_layer(self->ws_).socket().close(ec);
    });
  }

  void abandon() override { finish(); }

 private:
  void on_accept(beast::error_code ec) {
    upgrade_ = {};
    if (ec) return;  // Beast answered a bad handshake itself
    std::weak_ptr<WsSession> weak = weak_from_this();
    auto executor = executor_;
    client_ = hub_->add(request_.remote_address, [weak, executor] {
      asio::post(executor, [weak] {
        if (auto self = weak.lock()) self->write_next();
      });
    });
    if (hub_->options.on_connect) {
      try {
        hub_->options.on_connect(client_->id(), request_);
      } catch (...) {  // the application's callback must not end the session
      }
    }
    read();
  }

  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->on_read(ec);
    });
  }

  void on_read(beast::error_code ec) {
    if (ec) {  // closed by the peer, 1009 sent by Beast, timeout, or shut()
      finish();
      return;
    }
    if (!ws_.got_text()) {
      ws_.async_close(websocket::close_code::unknown_data,
                      [self = shared_from_this()](beast::error_code) { self->finish(); });
      return;
    }
    client_->received();
    if (hub_->options.on_message) {
      const std::string text = beast::buffers_to_string(buffer_.data());
      try {
        hub_->options.on_message(client_->id(), text);
      } catch (...) {
      }
    }
    buffer_.consume(buffer_.size());
    read();
  }

  void write_next() {
    if (finished_ || writing_) return;
    current_ = client_->next();
    if (!current_.text) return;
    writing_ = true;
    ws_.async_write(
        asio::buffer(*current_.text),
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_write(ec); });
  }

  void on_write(beast::error_code ec) {
    writing_ = false;
    if (ec) {
      finish();
      return;
    }
    client_->written(current_);
    if (!current_.notice) hub_->sent.fetch_add(1, std::memory_order_relaxed);
    current_ = {};
    write_next();
  }

  /// Leaves the hub (no message is queued or woken after this); once.
  void finish() {
    if (finished_) return;
    finished_ = true;
    if (!client_) return;
    client_->close();
    hub_->remove(client_->id());
    if (hub_->options.on_disconnect) {
      try {
        hub_->options.on_disconnect(client_->id());
      } catch (...) {
      }
    }
  }

  websocket::stream<beast::tcp_stream> ws_;
  beast::tcp_stream::executor_type executor_;
  std::shared_ptr<HubImpl> hub_;
  Request request_;
  StreamLimits limits_;
  std::shared_ptr<ConnectionGuard> guard_;
  BeastRequest upgrade_;
  beast::flat_buffer buffer_;
  std::shared_ptr<StreamClient> client_;
  Frame current_;
  bool writing_ = false;
  bool finished_ = false;
};

}  // namespace

void start_stream_session(std::shared_ptr<HubImpl> hub, beast::tcp_stream stream,
                          BeastRequest upgrade, Request request, StreamLimits limits,
                          std::shared_ptr<ConnectionGuard> guard) {
  auto session = std::make_shared<WsSession>(std::move(hub), std::move(stream), std::move(request),
                                             limits, std::move(guard));
  session->start(std::move(upgrade));
}

}  // namespace hitch::http::detail

#include "http_session.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <optional>
#include <string>
#include <string_view>

#include "stream_client.hpp"
#include "text.hpp"
#include "ws_session.hpp"

namespace hitch::http::detail {

namespace {

using BeastResponse = bhttp::response<bhttp::string_body>;

bool token_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 ||
         std::string_view("!#$%&'*+-.^_`|~").find(c) != std::string_view::npos;
}

/// Header names and values from the handler that cannot split or smuggle a response.
bool safe_header(std::string_view name, std::string_view value) {
  if (name.empty() || !std::all_of(name.begin(), name.end(), token_char)) return false;
  if (value.find_first_of(std::string_view("\r\n\0", 3)) != std::string_view::npos) return false;
  for (std::string_view owned : {"content-length", "transfer-encoding", "connection", "server"}) {
    if (iequals(name, owned)) return false;
  }
  return true;
}

bool is_api_path(std::string_view path) { return path == "/api" || path.substr(0, 5) == "/api/"; }

/// The Beast response for `r`; returns the status sent.
int fill_response(BeastResponse& res, Response r, bool keep_alive, bool head, bool no_store) {
  const int status = (r.status >= 200 && r.status <= 599) ? r.status : 500;
  res = {};
  res.version(11);
  res.result(static_cast<unsigned>(status));
  for (const auto& [name, value] : r.headers) {
    if (safe_header(name, value)) res.insert(name, value);
  }
  if (!r.content_type.empty() && safe_header("content-type", r.content_type)) {
    res.set(bhttp::field::content_type, r.content_type);
  }
  res.set(bhttp::field::server, "hitch");
  res.set("X-Content-Type-Options", "nosniff");
  if (no_store) res.set(bhttp::field::cache_control, "no-store");
  res.keep_alive(keep_alive);
  if (status == 204 || status == 304) return status;  // no body, no Content-Length
  const std::size_t length = r.body.size();
  res.body() = std::move(r.body);
  res.prepare_payload();
  if (head) {
    res.body().clear();
    res.content_length(length);
  }
  return status;
}

class HttpSession : public Closable, public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, std::shared_ptr<ServerState> state,
              std::shared_ptr<ConnectionGuard> guard)
      : stream_(std::move(socket)),
        executor_(stream_.get_executor()),
        state_(std::move(state)),
        options_(state_->options),
        guard_(std::move(guard)) {
    beast::error_code ec;
    const auto remote = stream_.socket().remote_endpoint(ec);
    if (!ec) {
      const auto address = plain_address(remote.address());
      remote_address_ = address.to_string();
      loopback_ = address.is_loopback();
    }
    const auto local = stream_.socket().local_endpoint(ec);
    if (!ec) local_address_ = plain_address(local.address()).to_string();
  }

  void run() {
    guard_->attach(weak_from_this());
    asio::dispatch(executor_, [self = shared_from_this()] { self->wait_for_request(); });
  }

  void shut() override {
    asio::post(executor_, [self = shared_from_this()] {
      if (!self->handed_off_) self->close_now();
    });
  }

 private:
  Counters& counters() { return state_->counters; }

  /// Waits for the first byte of the next request: read_timeout on a new connection,
  /// idle_timeout between keep-alive requests.
  void wait_for_request() {
    if (buffer_.size() > 0) {  // pipelined
      read_header();
      return;
    }
    stream_.expires_after(first_request_ ? options_.read_timeout : options_.idle_timeout);
    stream_.async_read_some(buffer_.prepare(4096),
                            [self = shared_from_this()](beast::error_code ec, std::size_t n) {
                              self->buffer_.commit(n);
                              if (ec) {
                                if (ec == beast::error::timeout && self->first_request_) {
                                  self->counters().timeout.fetch_add(1);
                                }
                                self->close_now();
                                return;
                              }
                              self->read_header();
                            });
  }

  /// From the first byte, the whole request must arrive within read_timeout.
  void read_header() {
    stream_.expires_after(options_.read_timeout);
    parser_.emplace();
    parser_->header_limit(static_cast<std::uint32_t>(options_.max_header_bytes));
    parser_->body_limit(options_.max_body_bytes);
    bhttp::async_read_header(
        stream_, buffer_, *parser_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_header(ec); });
  }

  void on_header(beast::error_code ec) {
    if (ec) {
      fail_read(ec);
      return;
    }
    const BeastRequest& req = parser_->get();
    if (req.version() != 11) {
      reject(505, counters().bad_request, "http_version_not_supported", "only HTTP/1.1 is served");
      return;
    }
    target_ = parse_target(req.target());
    if (!target_) {
      reject(400, counters().bad_request, "bad_request", "malformed request target");
      return;
    }
    if (req.count(bhttp::field::host) != 1) {
      reject(400, counters().bad_request, "bad_request", "exactly one Host header is required");
      return;
    }
    const std::string_view host = req[bhttp::field::host];
    if (!host_allowed(host, state_->host_policy, local_address_)) {
      reject(403, counters().host_refused, "host_refused", "Host not served here");
      return;
    }
    upgrade_ = websocket::is_upgrade(req) && target_->path == options_.ws_path;
    const auto verb = req.method();
    const bool mutating = verb == bhttp::verb::post || verb == bhttp::verb::put ||
                          verb == bhttp::verb::patch || verb == bhttp::verb::delete_;
    if ((upgrade_ || mutating) && req.count(bhttp::field::origin) > 0 &&
        !origin_allowed(req[bhttp::field::origin], host, options_.allowed_origins)) {
      reject(403, counters().origin_refused, "origin_refused", "cross-origin request refused");
      return;
    }
    if (parser_->is_done()) {
      dispatch();
    } else if (iequals(req[bhttp::field::expect], "100-continue")) {
      continue_ = {bhttp::status::continue_, 11};
      bhttp::async_write(stream_, continue_,
                         [self = shared_from_this()](beast::error_code wec, std::size_t) {
                           if (wec) {
                             self->close_now();
                           } else {
                             self->read_body();
                           }
                         });
    } else {
      read_body();
    }
  }

  void read_body() {
    bhttp::async_read(stream_, buffer_, *parser_,
                      [self = shared_from_this()](beast::error_code ec, std::size_t) {
                        if (ec) {
                          self->fail_read(ec);
                        } else {
                          self->dispatch();
                        }
                      });
  }

  void fail_read(beast::error_code ec) {
    if (ec == bhttp::error::header_limit) {
      reject(431, counters().header_too_large, "header_too_large",
             "request headers exceed " + std::to_string(options_.max_header_bytes) + " bytes");
    } else if (ec == bhttp::error::body_limit) {
      reject(413, counters().body_too_large, "body_too_large",
             "request body exceeds " + std::to_string(options_.max_body_bytes) + " bytes");
    } else if (ec == beast::error::timeout) {
      counters().timeout.fetch_add(1);
      close_now();
    } else if (ec == bhttp::error::end_of_stream || ec == bhttp::error::partial_message ||
               ec.category() != beast::error_code(bhttp::error::bad_target).category()) {
      close_now();  // the peer went away, or a socket error
    } else {
      reject(400, counters().bad_request, "bad_request", "malformed HTTP request");
    }
  }

  Request make_request(BeastRequest& req) {
    Request request;
    request.method = std::string(req.method_string());
    request.target = std::string(req.target());
    request.path = std::move(target_->path);
    request.query = std::move(target_->query);
    for (const auto& field : req) {
      request.headers.emplace_back(to_lower(field.name_string()), std::string(field.value()));
    }
    request.body = std::move(req.body());
    request.remote_address = remote_address_;
    request.loopback = loopback_;
    return request;
  }

  void dispatch() {
    counters().requests.fetch_add(1);
    BeastRequest& req = parser_->get();
    const bool keep_alive = req.keep_alive();
    const bool head = req.method() == bhttp::verb::head;
    Request request = make_request(req);
    if (upgrade_) {
      upgrade(std::move(request));
      return;
    }
    const bool api = is_api_path(request.path);
    send(route(request), keep_alive, head, api);
  }

  Response route(const Request& request) {
    const bool get = request.method == "GET" || request.method == "HEAD";
    if (state_->static_files && get && !is_api_path(request.path) && request.path != "/metrics") {
      return state_->static_files->serve(request.path);
    }
    try {
      return state_->handler(request);
    } catch (...) {
      return json_error(500, "internal_error", "the request handler failed");
    }
  }

  void upgrade(Request request) {
    if (state_->hub == nullptr) {
      send(json_error(404, "not_found", "no stream on this server"), false, false, true);
      return;
    }
    auto hub = StreamHubAccess::impl(*state_->hub);
    if (hub->options.admit) {
      std::optional<Response> refusal;
      try {
        refusal = hub->options.admit(request);
      } catch (...) {
        refusal = json_error(500, "internal_error", "the stream admission check failed");
      }
      if (refusal) {
        send(std::move(*refusal), false, false, true);
        return;
      }
    }
    counters().upgrades.fetch_add(1);
    handed_off_ = true;
    start_stream_session(std::move(hub), std::move(stream_), parser_->release(), std::move(request),
                         StreamLimits{options_.max_ws_message_bytes, options_.idle_timeout},
                         std::move(guard_));
  }

  /// A refusal before the handler: counted, answered, and the connection closed (the rest of the
  /// request is not read).
  void reject(int status, std::atomic<std::uint64_t>& counter, std::string_view code,
              const std::string& message) {
    counter.fetch_add(1);
    send(json_error(status, code, message), false, false, true);
  }

  void send(Response response, bool keep_alive, bool head, bool no_store) {
    const int status = fill_response(res_, std::move(response), keep_alive, head, no_store);
    counters().count_status(status);
    close_after_write_ = !keep_alive;
    stream_.expires_after(options_.idle_timeout);
    bhttp::async_write(
        stream_, res_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_write(ec); });
  }

  void on_write(beast::error_code ec) {
    if (ec) {
      close_now();
    } else if (close_after_write_) {
      lingering_close();
    } else {
      first_request_ = false;
      parser_.reset();
      res_ = {};
      wait_for_request();
    }
  }

  /// Closes for sending, then reads and discards what the client is still sending (the rest of
  /// a refused body) for a moment, so that the kernel does not answer it with a reset that could
  /// destroy the response before the client reads it.
  void lingering_close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    stream_.expires_after(
        std::min<std::chrono::seconds>(options_.read_timeout, std::chrono::seconds(2)));
    drain();
  }

  void drain() {
    stream_.async_read_some(asio::buffer(drain_),
                            [self = shared_from_this()](beast::error_code ec, std::size_t n) {
                              self->drained_ += n;
                              if (ec || self->drained_ > (std::size_t{1} << 20)) {
                                self->close_now();
                              } else {
                                self->drain();
                              }
                            });
  }

  void close_now() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ec);
    stream_.socket().close(ec);
  }

  beast::tcp_stream stream_;
  beast::tcp_stream::executor_type executor_;  // kept: stream_ is moved out by an upgrade
  std::shared_ptr<ServerState> state_;
  const ServerOptions& options_;
  std::shared_ptr<ConnectionGuard> guard_;
  beast::flat_buffer buffer_;
  std::optional<bhttp::request_parser<bhttp::string_body>> parser_;
  std::optional<Target> target_;
  BeastResponse res_;
  bhttp::response<bhttp::empty_body> continue_;
  std::array<char, 4096> drain_{};
  std::size_t drained_ = 0;
  std::string remote_address_;
  std::string local_address_;
  bool loopback_ = false;
  bool first_request_ = true;
  bool upgrade_ = false;
  bool close_after_write_ = false;
  bool handed_off_ = false;
};

/// The 503 for a connection over max_connections, written without reading the request.
struct Refusal : std::enable_shared_from_this<Refusal> {
  explicit Refusal(tcp::socket&& socket) : stream(std::move(socket)) {}
  beast::tcp_stream stream;
  BeastResponse res;
  std::array<char, 4096> drain{};
};

void drain_and_close(const std::shared_ptr<Refusal>& refusal) {
  refusal->stream.async_read_some(asio::buffer(refusal->drain),
                                  [refusal](beast::error_code ec, std::size_t) {
                                    if (ec) {
                                      refusal->stream.socket().close(ec);
                                    } else {
                                      drain_and_close(refusal);
                                    }
                                  });
}

}  // namespace

void start_http_session(tcp::socket socket, std::shared_ptr<ServerState> state,
                        std::shared_ptr<ConnectionGuard> guard) {
  std::make_shared<HttpSession>(std::move(socket), std::move(state), std::move(guard))->run();
}

void refuse_connection(tcp::socket socket, const std::shared_ptr<ServerState>& state) {
  auto refusal = std::make_shared<Refusal>(std::move(socket));
  const int status = fill_response(
      refusal->res,
      json_error(503, "too_many_connections", "the server has too many open connections"), false,
      false, true);
  state->counters.count_status(status);
  refusal->stream.expires_after(std::chrono::seconds(2));
  bhttp::async_write(refusal->stream, refusal->res, [refusal](beast::error_code ec, std::size_t) {
    if (ec) return;
    refusal->stream.socket().shutdown(tcp::socket::shutdown_send, ec);
    drain_and_close(refusal);
  });
}

}  // namespace hitch::http::detail

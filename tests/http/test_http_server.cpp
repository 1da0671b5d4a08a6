// HttpServer end to end on a real socket (port 0) with a Beast client: routing to the handler,
// JSON errors, the limits (413, 431, 400, 505, read timeout), keep-alive, the Host and Origin
// checks, max_connections, threads, start errors and stop().

#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <system_error>
#include <thread>

#include "beast_client.hpp"
#include "server_fixture.hpp"

namespace hitch::http {
namespace {

using namespace std::chrono_literals;
using testing::http::Connection;
using testing::http::eventually;
using testing::http::request;
using testing::http::test_options;
using testing::http::TestServer;

std::string error_code_of(const std::string& body) {
  return nlohmann::json::parse(body).at("error").at("code").get<std::string>();
}

TEST(HttpServer, RoutesReachTheHandlerWithMethodPathQueryHeadersAndBody) {
  TestServer s;
  const auto reply = request(s.port(), "PUT", "/api/v1/trajectories/a%20b?limit=10&name=x+y",
                             {{"X-Custom", "Value"}, {"Content-Type", "text/csv"}}, "1,2\n3,4\n");
  ASSERT_EQ(reply.status, 200);
  EXPECT_EQ(nlohmann::json::parse(reply.body)["bytes"], 8);
  const auto seen = s.recorder->requests();
  ASSERT_EQ(seen.size(), 1u);
  const Request& r = seen.front();
  EXPECT_EQ(r.method, "PUT");
  EXPECT_EQ(r.target, "/api/v1/trajectories/a%20b?limit=10&name=x+y");
  EXPECT_EQ(r.path, "/api/v1/trajectories/a b");
  EXPECT_EQ(r.query, (std::map<std::string, std::string>{{"limit", "10"}, {"name", "x y"}}));
  EXPECT_EQ(r.header("x-custom"), "Value");
  EXPECT_EQ(r.header("CONTENT-TYPE"), "text/csv");
  bool lower_case = true;
  for (const auto& header : r.headers) {
    for (char ch : header.first) lower_case &= !(ch >= 'A' && ch <= 'Z');
  }
  EXPECT_TRUE(lower_case);
  EXPECT_EQ(r.body, "1,2\n3,4\n");
  EXPECT_EQ(r.remote_address, "127.0.0.1");
  EXPECT_TRUE(r.loopback);
  const auto stats = s.server.stats();
  EXPECT_EQ(stats.requests, 1u);
  EXPECT_EQ(stats.responses_2xx, 1u);
  EXPECT_EQ(stats.connections_accepted, 1u);
}

TEST(HttpServer, ResponsesCarryTheServerHeadersAndTheHandlersOwn) {
  ServerOptions options = test_options();
  HttpServer server(options, [](const Request& r) {
    Response response;
    response.status = r.path == "/api/v1/csv" ? 201 : 200;
    response.content_type = "text/csv";
    response.body = "a,b\n";
    response.headers = {
        {"X-Run-Id", "42"}, {"X-Bad", "a\r\nInjected: yes"}, {"Content-Length", "1"}};
    return response;
  });
  server.start();
  const auto api = request(server.bound_port(), "GET", "/api/v1/csv");
  EXPECT_EQ(api.status, 201);
  EXPECT_EQ(api.body, "a,b\n");
  EXPECT_EQ(api.header("server"), "hitch");
  EXPECT_EQ(api.header("x-content-type-options"), "nosniff");
  EXPECT_EQ(api.header("cache-control"), "no-store");
  EXPECT_EQ(api.header("content-type"), "text/csv");
  EXPECT_EQ(api.header("x-run-id"), "42");
  EXPECT_FALSE(api.header("x-bad").has_value());
  EXPECT_FALSE(api.header("injected").has_value());
  EXPECT_EQ(api.header("content-length"), "4");
  const auto other = request(server.bound_port(), "GET", "/metrics");
  EXPECT_EQ(other.header("x-content-type-options"), "nosniff");
  EXPECT_FALSE(other.header("cache-control").has_value());
}

TEST(HttpServer, HandlerErrorsAreJsonAndAThrowingHandlerGives500) {
  HttpServer server(test_options(), [](const Request& r) -> Response {
    if (r.path == "/throw") throw std::runtime_error("boom");
    return json_error(404, "unknown_run", "no run \"7\"");
  });
  server.start();
  const auto missing = request(server.bound_port(), "GET", "/api/v1/runs/7");
  EXPECT_EQ(missing.status, 404);
  EXPECT_EQ(missing.header("content-type"), "application/json");
  EXPECT_EQ(nlohmann::json::parse(missing.body)["error"]["message"], "no run \"7\"");
  EXPECT_EQ(error_code_of(missing.body), "unknown_run");
  const auto thrown = request(server.bound_port(), "GET", "/throw");
  EXPECT_EQ(thrown.status, 500);
  EXPECT_EQ(error_code_of(thrown.body), "internal_error");
  EXPECT_EQ(server.stats().responses_4xx, 1u);
  EXPECT_EQ(server.stats().responses_5xx, 1u);
}

TEST(HttpServer, BodyAtTheLimitIsServedOneByteOverIs413AndCloses) {
  ServerOptions options = test_options();
  options.max_body_bytes = 1024;
  TestServer s(options);
  EXPECT_EQ(request(s.port(), "POST", "/api/v1/x", {}, std::string(1024, 'a')).status, 200);
  Connection c(s.port());
  const auto over = c.request("POST", "/api/v1/x", {}, std::string(1025, 'a'));
  EXPECT_EQ(over.status, 413);
  EXPECT_EQ(error_code_of(over.body), "body_too_large");
  EXPECT_FALSE(over.keep_alive);
  EXPECT_TRUE(c.wait_closed(3s));
  EXPECT_EQ(s.recorder->size(), 1u);  // the handler never saw it
  EXPECT_EQ(s.server.stats().rejected.body_too_large, 1u);
}

TEST(HttpServer, ChunkedBodyOverTheLimitIs413) {
  ServerOptions options = test_options();
  options.max_body_bytes = 1024;
  TestServer s(options);
  Connection ok(s.port());
  EXPECT_EQ(ok.request("POST", "/api/v1/x", {}, std::string(1000, 'a'), true).status, 200);
  Connection over(s.port());
  EXPECT_EQ(over.request("POST", "/api/v1/x", {}, std::string(5000, 'a'), true).status, 413);
  EXPECT_EQ(s.server.stats().rejected.body_too_large, 1u);
}

TEST(HttpServer, OversizedHeadersAre431) {
  ServerOptions options = test_options();
  options.max_header_bytes = 2048;
  TestServer s(options);
  EXPECT_EQ(request(s.port(), "GET", "/api/v1/x", {{"X-Pad", std::string(1500, 'p')}}).status, 200);
  Connection c(s.port());
  const auto reply = c.request("GET", "/api/v1/x", {{"X-Pad", std::string(4000, 'p')}});
  EXPECT_EQ(reply.status, 431);
  EXPECT_EQ(error_code_of(reply.body), "header_too_large");
  EXPECT_TRUE(c.wait_closed(3s));
  EXPECT_EQ(s.server.stats().rejected.header_too_large, 1u);
}

TEST(HttpServer, MalformedRequestLineIs400AndCloses) {
  TestServer s;
  for (const char* raw : {"GARBAGE\r\n\r\n", "GET /x HTTP/9.9\r\nHost: a\r\n\r\n",
                          "GET  HTTP/1.1\r\n\r\n", "GET /x HTTP/1.1\r\nBad Header\r\n\r\n"}) {
    Connection c(s.port());
    c.send_raw(raw);
    const auto reply = c.read_reply();
    EXPECT_EQ(reply.status, 400) << raw;
    EXPECT_EQ(error_code_of(reply.body), "bad_request");
    EXPECT_TRUE(c.wait_closed(3s));
  }
  EXPECT_EQ(s.recorder->size(), 0u);
  EXPECT_EQ(s.server.stats().rejected.bad_request, 4u);
}

TEST(HttpServer, OnlyHttp11IsServedAndHostIsRequired) {
  TestServer s;
  Connection old(s.port());
  old.send_raw("GET /api/v1/x HTTP/1.0\r\n\r\n");
  EXPECT_EQ(old.read_reply().status, 505);
  Connection no_host(s.port());
  no_host.send_raw("GET /api/v1/x HTTP/1.1\r\n\r\n");
  EXPECT_EQ(no_host.read_reply().status, 400);
  EXPECT_EQ(s.recorder->size(), 0u);
}

TEST(HttpServer, SlowlorisIsClosedAfterTheReadTimeout) {
  ServerOptions options = test_options();
  options.read_timeout = 1s;
  TestServer s(options);
  Connection slow(s.port());
  const auto start = std::chrono::steady_clock::now();
  slow.send_raw("GET /api/v1/x HTTP/1.1\r\nHost: " + s.host() + "\r\nX-Slow: aaa");
  EXPECT_TRUE(slow.wait_closed(4s));
  const auto elapsed = std::chrono::steady_clock::now() - start;
  EXPECT_GE(elapsed, 900ms);
  EXPECT_LT(elapsed, 3s);
  Connection silent(s.port());  // connects and never sends: the same deadline
  EXPECT_TRUE(silent.wait_closed(4s));
  Connection half_body(s.port());
  half_body.send_raw("POST /api/v1/x HTTP/1.1\r\nHost: " + s.host() +
                     "\r\nContent-Length: 100\r\n\r\nhalf");
  EXPECT_TRUE(half_body.wait_closed(4s));
  // The timer closes the socket before the read's completion counts it: wait for the count.
  EXPECT_TRUE(eventually([&] { return s.server.stats().rejected.timeout == 3; }));
  EXPECT_EQ(s.recorder->size(), 0u);
}

TEST(HttpServer, KeepAliveServesSeveralRequestsOnOneConnectionUntilIdle) {
  ServerOptions options = test_options();
  options.idle_timeout = 1s;
  TestServer s(options);
  Connection c(s.port());
  for (int i = 0; i < 5; ++i) {
    const auto reply =
        c.request(i % 2 ? "POST" : "GET", "/api/v1/n" + std::to_string(i), {}, i % 2 ? "body" : "");
    EXPECT_EQ(reply.status, 200);
    EXPECT_TRUE(reply.keep_alive);
  }
  EXPECT_EQ(s.recorder->size(), 5u);
  EXPECT_EQ(s.server.stats().connections_accepted, 1u);
  EXPECT_TRUE(c.wait_closed(4s));  // idle_timeout: a normal close, not a rejection
  EXPECT_EQ(s.server.stats().rejected.timeout, 0u);
  Connection once(s.port());
  const auto last = once.request("GET", "/api/v1/x", {{"Connection", "close"}});
  EXPECT_FALSE(last.keep_alive);
  EXPECT_TRUE(once.wait_closed(3s));
}

TEST(HttpServer, ExpectContinueGetsAnInterimResponse) {
  TestServer s;
  Connection c(s.port());
  c.send_raw("POST /api/v1/x HTTP/1.1\r\nHost: " + s.host() +
             "\r\nExpect: 100-continue\r\nContent-Length: 5\r\n\r\n");
  EXPECT_EQ(c.read_reply().status, 100);
  c.send_raw("hello");
  const auto reply = c.read_reply();
  EXPECT_EQ(reply.status, 200);
  EXPECT_EQ(nlohmann::json::parse(reply.body)["bytes"], 5);
}

TEST(HttpServer, ForeignHostIsRefusedBeforeTheHandler) {
  TestServer s;
  const std::string port = std::to_string(s.port());
  const auto foreign =
      request(s.port(), "GET", "/api/v1/status", {{"Host", "evil.example:" + port}});
  EXPECT_EQ(foreign.status, 403);
  EXPECT_EQ(error_code_of(foreign.body), "host_refused");
  EXPECT_EQ(request(s.port(), "GET", "/api/v1/status", {{"Host", "localhost:1"}}).status, 403);
  EXPECT_EQ(s.recorder->size(), 0u);
  EXPECT_EQ(request(s.port(), "GET", "/api/v1/status", {{"Host", "localhost:" + port}}).status,
            200);
  EXPECT_EQ(request(s.port(), "GET", "/api/v1/status", {{"Host", "127.0.0.1:" + port}}).status,
            200);
  EXPECT_EQ(s.server.stats().rejected.host_refused, 2u);
}

TEST(HttpServer, OriginIsCheckedOnMutatingRequests) {
  ServerOptions options = test_options();
  options.allowed_origins = {"http://tablet.local:3000"};
  TestServer s(options);
  const std::string same = "http://" + s.host();
  const auto foreign =
      request(s.port(), "POST", "/api/v1/mode", {{"Origin", "http://evil.example"}}, "{}");
  EXPECT_EQ(foreign.status, 403);
  EXPECT_EQ(error_code_of(foreign.body), "origin_refused");
  for (const char* method : {"PUT", "PATCH", "DELETE"}) {
    EXPECT_EQ(request(s.port(), method, "/api/v1/x", {{"Origin", "null"}}, "{}").status, 403);
  }
  EXPECT_EQ(s.recorder->size(), 0u);
  EXPECT_EQ(request(s.port(), "POST", "/api/v1/mode", {{"Origin", same}}, "{}").status, 200);
  EXPECT_EQ(
      request(s.port(), "POST", "/api/v1/mode", {{"Origin", "http://tablet.local:3000"}}, "{}")
          .status,
      200);
  EXPECT_EQ(request(s.port(), "POST", "/api/v1/mode", {}, "{}").status, 200);  // curl, tools
  EXPECT_EQ(request(s.port(), "GET", "/api/v1/status").status, 200);
  EXPECT_EQ(request(s.port(), "GET", "/api/v1/status", {{"Origin", "http://evil.example"}}).status,
            200);  // reads are not refused on Origin: no CORS header lets a page read them
  EXPECT_EQ(s.server.stats().rejected.origin_refused, 4u);
}

TEST(HttpServer, MaxConnectionsIsRespected) {
  ServerOptions options = test_options();
  options.max_connections = 2;
  TestServer s(options);
  auto a = std::make_unique<Connection>(s.port());
  Connection b(s.port());
  EXPECT_EQ(a->request("GET", "/api/v1/a").status, 200);
  EXPECT_EQ(b.request("GET", "/api/v1/b").status, 200);
  Connection third(s.port());
  const auto refused = third.read_reply();
  EXPECT_EQ(refused.status, 503);
  EXPECT_EQ(error_code_of(refused.body), "too_many_connections");
  EXPECT_TRUE(third.wait_closed(3s));
  EXPECT_EQ(s.server.stats().connections_open, 2u);
  a.reset();
  EXPECT_TRUE(eventually([&] { return s.server.stats().connections_open == 1; }));
  EXPECT_EQ(request(s.port(), "GET", "/api/v1/c").status, 200);
  const auto stats = s.server.stats();
  EXPECT_EQ(stats.rejected.too_many_connections, 1u);
  EXPECT_EQ(stats.connections_accepted, 3u);
}

TEST(HttpServer, SeveralThreadsServeConcurrentClients) {
  ServerOptions options = test_options();
  options.threads = 4;
  TestServer s(options);
  std::atomic<int> ok{0};
  std::vector<std::thread> clients;
  for (int t = 0; t < 8; ++t) {
    clients.emplace_back([&, t] {
      Connection c(s.port());
      for (int i = 0; i < 25; ++i) {
        if (c.request("POST", "/api/v1/t" + std::to_string(t), {}, std::string(100, 'x')).status ==
            200) {
          ++ok;
        }
      }
    });
  }
  for (auto& c : clients) c.join();
  EXPECT_EQ(ok.load(), 200);
  EXPECT_EQ(s.recorder->size(), 200u);
  EXPECT_EQ(s.server.stats().responses_2xx, 200u);
}

TEST(HttpServer, StartFailsClearlyWhenThePortIsInUse) {
  TestServer first;
  ServerOptions options = test_options();
  options.port = first.port();
  HttpServer second(options, [](const Request&) { return Response{}; });
  try {
    second.start();
    FAIL() << "start() should throw";
  } catch (const std::system_error& e) {
    EXPECT_EQ(e.code().value(), EADDRINUSE);
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(first.port())),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(first.server.start(), std::logic_error);
  EXPECT_THROW(HttpServer(options, Handler{}), std::invalid_argument);
}

TEST(HttpServer, StopReturnsWithClientsConnected) {
  auto s = std::make_unique<TestServer>();
  Connection idle(s->port());
  Connection half(s->port());
  half.send_raw("GET /api/v1/x HTTP/1.1\r\nHost: ");
  Connection served(s->port());
  EXPECT_EQ(served.request("GET", "/api/v1/x").status, 200);
  const auto start = std::chrono::steady_clock::now();
  s->server.stop();
  EXPECT_LT(std::chrono::steady_clock::now() - start, 3s);
  EXPECT_TRUE(idle.wait_closed(2s));
  EXPECT_TRUE(half.wait_closed(2s));
  EXPECT_TRUE(served.wait_closed(2s));
  EXPECT_EQ(s->server.stats().connections_open, 0u);
  s->server.stop();  // idempotent
  s.reset();
}

}  // namespace
}  // namespace hitch::http

// The live stream: WebSocket upgrades on ws_path handed to a StreamHub, broadcasts in order, the
// bounded per-client queue (a slow client loses its oldest messages, is told, and slows neither
// the broadcaster nor the other clients), client messages and their size limit, the Origin check
// on upgrades, and stop() with clients connected.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "beast_client.hpp"
#include "server_fixture.hpp"

namespace hitch::http {
namespace {

using namespace std::chrono_literals;
using testing::http::capacity;
using testing::http::eventually;
using testing::http::request;
using testing::http::test_options;
using testing::http::TestServer;
using testing::http::WsClient;

constexpr const char* kPath = "/api/v1/stream";

std::string message(int seq, std::size_t pad = 0) {
  return "{\"seq\":" + std::to_string(seq) + ",\"pad\":\"" + std::string(pad, 'x') + "\"}";
}

/// What a client saw: the sequence numbers of the messages and the counts of the notices.
struct Received {
  std::vector<int> seqs;
  std::vector<std::uint64_t> notices;
};

/// Reads until the message with `last` arrives (or the stream ends or stalls for 5 s).
Received read_until(WsClient& client, int last) {
  Received got;
  while (auto text = client.read()) {
    const auto json = nlohmann::json::parse(*text);
    if (json.contains("type")) {
      EXPECT_EQ(json["type"], "dropped");
      got.notices.push_back(json["count"].get<std::uint64_t>());
      continue;
    }
    got.seqs.push_back(json["seq"].get<int>());
    if (got.seqs.back() == last) break;
  }
  return got;
}

bool strictly_increasing(const std::vector<int>& v) {
  return std::adjacent_find(v.begin(), v.end(), [](int a, int b) { return a >= b; }) == v.end();
}

TEST(HttpWebSocket, ThreeClientsReceiveEveryBroadcastInOrder) {
  StreamHub hub(capacity(512));
  TestServer s(test_options(), &hub);
  std::vector<std::unique_ptr<WsClient>> clients;
  for (int i = 0; i < 3; ++i) {
    clients.push_back(std::make_unique<WsClient>(s.port(), kPath));
    ASSERT_TRUE(clients.back()->open());
  }
  ASSERT_TRUE(eventually([&] { return hub.stats().clients == 3; }));
  constexpr int kCount = 200;
  std::vector<Received> got(3);
  std::vector<std::thread> readers;
  for (int i = 0; i < 3; ++i) {
    readers.emplace_back([&, i] { got[i] = read_until(*clients[i], kCount - 1); });
  }
  for (int seq = 0; seq < kCount; ++seq) {
    hub.broadcast(message(seq, 100));
    if (seq % 10 == 0) std::this_thread::sleep_for(1ms);
  }
  for (auto& r : readers) r.join();
  std::vector<int> all(kCount);
  for (int i = 0; i < kCount; ++i) all[i] = i;
  for (const auto& g : got) {
    EXPECT_EQ(g.seqs, all);
    EXPECT_TRUE(g.notices.empty());
  }
  ASSERT_TRUE(eventually([&] { return hub.stats().sent == 3u * kCount; }));
  const auto stats = hub.stats();
  EXPECT_EQ(stats.dropped, 0u);
  ASSERT_EQ(stats.per_client.size(), 3u);
  for (const auto& c : stats.per_client) {
    EXPECT_EQ(c.sent, static_cast<std::uint64_t>(kCount));
    EXPECT_EQ(c.remote_address, "127.0.0.1");
  }
  EXPECT_EQ(s.server.stats().websocket_upgrades, 3u);
  EXPECT_EQ(s.server.stats().connections_open, 3u);  // WebSocket clients count as connections
}

TEST(HttpWebSocket, SlowClientLosesOldestMessagesIsToldAndNeverSlowsTheOthers) {
  StreamHub hub(capacity(64));
  TestServer s(test_options(), &hub);
  WsClient fast1(s.port(), kPath);
  WsClient fast2(s.port(), kPath);
  WsClient slow(s.port(), kPath, "", 4096);  // small receive window, and it stops reading
  ASSERT_TRUE(fast1.open() && fast2.open() && slow.open());
  ASSERT_TRUE(eventually([&] { return hub.stats().clients == 3; }));
  const StreamClientId slow_id = hub.stats().per_client.back().id;

  constexpr int kCount = 500;
  Received got1;
  Received got2;
  std::thread r1([&] { got1 = read_until(fast1, kCount - 1); });
  std::thread r2([&] { got2 = read_until(fast2, kCount - 1); });

  // ~2 s of broadcasting at 250 Hz of 4 KiB messages while `slow` reads nothing.
  std::chrono::nanoseconds in_broadcast{0};
  std::vector<std::chrono::nanoseconds> calls;
  const auto stall_start = std::chrono::steady_clock::now();
  for (int seq = 0; seq < kCount; ++seq) {
    std::string text = message(seq, 4096);
    const auto t0 = std::chrono::steady_clock::now();
    hub.broadcast(std::move(text));
    const auto dt = std::chrono::steady_clock::now() - t0;
    in_broadcast += dt;
    calls.push_back(std::chrono::duration_cast<std::chrono::nanoseconds>(dt));
    std::this_thread::sleep_for(4ms);
  }
  const auto stall = std::chrono::steady_clock::now() - stall_start;
  // The slow client's TCP window is full by now: its queue overflowed while broadcast went on.
  const auto during = hub.stats();
  const auto slow_during = std::find_if(during.per_client.begin(), during.per_client.end(),
                                        [&](const auto& c) { return c.id == slow_id; });
  ASSERT_NE(slow_during, during.per_client.end());
  EXPECT_GT(slow_during->dropped, 0u);
  EXPECT_EQ(slow_during->queued, 64u);

  r1.join();
  r2.join();
  const Received slow_got = read_until(slow, kCount - 1);

  std::vector<int> all(kCount);
  for (int i = 0; i < kCount; ++i) all[i] = i;
  EXPECT_EQ(got1.seqs, all);
  EXPECT_EQ(got2.seqs, all);
  EXPECT_TRUE(got1.notices.empty());
  EXPECT_TRUE(got2.notices.empty());

  // Nothing lost silently: every message either arrived in order or was counted in a notice
  // that arrived before any later message.
  ASSERT_FALSE(slow_got.seqs.empty());
  EXPECT_EQ(slow_got.seqs.back(), kCount - 1);
  EXPECT_TRUE(strictly_increasing(slow_got.seqs));
  ASSERT_FALSE(slow_got.notices.empty());
  std::uint64_t noticed = 0;
  for (auto n : slow_got.notices) noticed += n;
  EXPECT_EQ(slow_got.seqs.size() + noticed, static_cast<std::size_t>(kCount));
  EXPECT_LT(slow_got.seqs.size(), static_cast<std::size_t>(kCount) / 2);

  const auto after = hub.stats();
  EXPECT_EQ(after.dropped, noticed);
  for (const auto& c : after.per_client) EXPECT_EQ(c.dropped, c.id == slow_id ? noticed : 0u);

  // The broadcaster never waited for the stalled socket: all 500 calls together took a small
  // fraction of the stall (a blocking fan-out would have taken about the whole stall, or hung).
  // Wall time, so preemption on a loaded machine counts too: hence the generous bound (typically
  // 1-3 % here, 11 % under ThreadSanitizer).
  const double fraction = std::chrono::duration<double>(in_broadcast).count() /
                          std::chrono::duration<double>(stall).count();
  EXPECT_LT(fraction, 0.2) << "in broadcast " << std::chrono::duration<double>(in_broadcast).count()
                           << " s of " << std::chrono::duration<double>(stall).count() << " s";
  std::sort(calls.begin(), calls.end());
  const auto us = [](std::chrono::nanoseconds d) {
    return std::chrono::duration<double, std::micro>(d).count();
  };
  std::cout << "[          ] broadcast: " << kCount << " calls, median " << us(calls[kCount / 2])
            << " us, p99 " << us(calls[kCount * 99 / 100]) << " us, longest " << us(calls.back())
            << " us, total " << 100.0 * fraction << " % of a "
            << std::chrono::duration<double>(stall).count() << " s stall; slow client got "
            << slow_got.seqs.size() << ", dropped " << noticed << " in " << slow_got.notices.size()
            << " notice(s)\n";
}

TEST(HttpWebSocket, ClientMessagesReachOnMessageAndCallbacksSeeTheClient) {
  std::mutex mutex;
  std::vector<std::pair<StreamClientId, std::string>> messages;
  std::vector<std::string> connected_queries;
  std::atomic<int> disconnected{0};
  StreamHubOptions options;
  options.on_message = [&](StreamClientId id, const std::string& text) {
    const std::lock_guard lock(mutex);
    messages.emplace_back(id, text);
  };
  options.on_connect = [&](StreamClientId, const Request& r) {
    const std::lock_guard lock(mutex);
    connected_queries.push_back(r.query.count("rate") ? r.query.at("rate") : "");
  };
  options.on_disconnect = [&](StreamClientId) { ++disconnected; };
  StreamHub hub(options);
  ServerOptions server_options = test_options();
  server_options.max_ws_message_bytes = 64;
  TestServer s(server_options, &hub);
  {
    WsClient client(s.port(), "/api/v1/stream?rate=5");
    ASSERT_TRUE(client.open());
    ASSERT_TRUE(eventually([&] { return hub.stats().clients == 1; }));
    const StreamClientId id = hub.stats().per_client.front().id;
    client.write("{\"subscribe\":[\"poses\"]}");
    client.write(std::string(64, 'a'));  // exactly the limit
    ASSERT_TRUE(eventually([&] {
      const std::lock_guard lock(mutex);
      return messages.size() == 2;
    }));
    EXPECT_EQ(messages[0], std::make_pair(id, std::string("{\"subscribe\":[\"poses\"]}")));
    EXPECT_EQ(connected_queries, std::vector<std::string>{"5"});
    EXPECT_EQ(hub.stats().per_client.front().received, 2u);
    EXPECT_TRUE(hub.send(id, message(1)));
    EXPECT_EQ(client.read(), message(1));
  }
  EXPECT_TRUE(eventually([&] { return disconnected == 1 && hub.stats().clients == 0; }));
}

TEST(HttpWebSocket, OversizedClientMessageClosesWith1009) {
  StreamHub hub;
  ServerOptions options = test_options();
  options.max_ws_message_bytes = 64;
  TestServer s(options, &hub);
  WsClient client(s.port(), kPath);
  ASSERT_TRUE(client.open());
  client.write(std::string(65, 'a'));
  EXPECT_FALSE(client.read().has_value());
  EXPECT_FALSE(client.timed_out());
  EXPECT_EQ(client.close_code(), 1009);
  EXPECT_TRUE(eventually([&] { return hub.stats().clients == 0; }));
}

TEST(HttpWebSocket, UpgradesAreCheckedForOriginAndByTheAdmitHook) {
  StreamHubOptions hub_options;
  hub_options.admit = [](const Request& r) -> std::optional<Response> {
    if (r.query.count("token") && r.query.at("token") == "wrong") {
      return json_error(401, "unauthorized", "bad token");
    }
    return std::nullopt;
  };
  StreamHub hub(hub_options);
  TestServer s(test_options(), &hub);
  WsClient foreign(s.port(), kPath, "http://evil.example");
  EXPECT_FALSE(foreign.open());
  EXPECT_EQ(foreign.declined_status(), 403);
  WsClient rebinding(s.port(), kPath, "http://evil.example:" + std::to_string(s.port()));
  EXPECT_EQ(rebinding.declined_status(), 403);
  WsClient refused(s.port(), std::string(kPath) + "?token=wrong");
  EXPECT_EQ(refused.declined_status(), 401);
  WsClient same(s.port(), kPath, "http://" + s.host());
  EXPECT_TRUE(same.open());
  WsClient no_origin(s.port(), kPath);
  EXPECT_TRUE(no_origin.open());
  EXPECT_TRUE(eventually([&] { return hub.stats().clients == 2; }));
  EXPECT_EQ(s.server.stats().rejected.origin_refused, 2u);
  // A plain GET of the stream path is an ordinary request for the handler.
  EXPECT_EQ(request(s.port(), "GET", kPath).status, 200);
}

TEST(HttpWebSocket, WithoutAHubTheStreamPathIs404) {
  TestServer s;
  WsClient client(s.port(), kPath);
  EXPECT_FALSE(client.open());
  EXPECT_EQ(client.declined_status(), 404);
}

TEST(HttpWebSocket, StopReturnsWithClientsConnectedEvenAStalledOne) {
  std::atomic<int> disconnected{0};
  StreamHubOptions hub_options;
  hub_options.on_disconnect = [&](StreamClientId) { ++disconnected; };
  StreamHub hub(hub_options);
  auto s = std::make_unique<TestServer>(test_options(), &hub);
  WsClient reading(s->port(), kPath);
  WsClient stalled(s->port(), kPath, "", 4096);
  ASSERT_TRUE(eventually([&] { return hub.stats().clients == 2; }));
  for (int seq = 0; seq < 200; ++seq) hub.broadcast(message(seq, 4096));
  ASSERT_TRUE(reading.read().has_value());
  const auto start = std::chrono::steady_clock::now();
  s->server.stop();
  EXPECT_LT(std::chrono::steady_clock::now() - start, 3s);
  EXPECT_EQ(hub.stats().clients, 0u);
  EXPECT_EQ(disconnected.load(), 2);
  hub.broadcast(message(999));  // no clients: nothing to do, nothing to crash
  while (reading.read(2s)) {
  }
  EXPECT_FALSE(reading.timed_out());
  s.reset();
}

// A handler still running when stop() is called: stop() gives up waiting after its grace period,
// joins the thread once the handler returns, and the WebSocket client still registered leaves
// the hub before the io_context goes (a concurrent broadcast must not touch a dead session).
TEST(HttpWebSocket, StopWithABusyHandlerStillReleasesTheStreamClients) {
  std::atomic<int> disconnected{0};
  StreamHubOptions hub_options;
  hub_options.on_disconnect = [&](StreamClientId) { ++disconnected; };
  StreamHub hub(hub_options);
  std::atomic<bool> in_handler{false};
  auto server = std::make_unique<HttpServer>(
      test_options(),
      [&](const Request&) {
        in_handler = true;
        std::this_thread::sleep_for(2500ms);
        return Response{};
      },
      &hub);
  server->start();
  WsClient client(server->bound_port(), kPath);
  ASSERT_TRUE(client.open());
  ASSERT_TRUE(eventually([&] { return hub.stats().clients == 1; }));
  std::thread slow_request([port = server->bound_port()] {
    try {
      (void)request(port, "GET", "/api/v1/slow");
    } catch (const std::exception&) {  // closed by stop(): expected
    }
  });
  ASSERT_TRUE(eventually([&] { return in_handler.load(); }));
  std::atomic<bool> done{false};
  std::thread broadcaster([&] {
    while (!done) hub.broadcast(message(1));
  });
  const auto start = std::chrono::steady_clock::now();
  server->stop();
  const auto elapsed = std::chrono::steady_clock::now() - start;
  EXPECT_GE(elapsed, 1500ms);  // it did wait for the handler
  EXPECT_LT(elapsed, 5s);
  EXPECT_EQ(hub.stats().clients, 0u);
  EXPECT_EQ(disconnected.load(), 1);
  server.reset();  // destroys the io_context while the broadcaster keeps going
  done = true;
  broadcaster.join();
  slow_request.join();
}

}  // namespace
}  // namespace hitch::http

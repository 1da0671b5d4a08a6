// hitch::http without sockets: the value types and JSON errors, request-target parsing, the
// Host and Origin policies, option validation, and the per-client queue policy of the hub.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "hitch/http/message.hpp"
#include "hitch/http/server_options.hpp"
#include "hitch/http/stream_hub.hpp"
#include "policy.hpp"
#include "server_fixture.hpp"
#include "stream_client.hpp"
#include "support/invalid_argument.hpp"
#include "text.hpp"

namespace hitch::http {
namespace {

using testing::invalid_argument_message;
using testing::http::capacity;

TEST(HttpValues, JsonErrorIsValidJsonWithCodeAndEscapedMessage) {
  const Response r = json_error(422, "bad_point", "point \"7\"\tat\\x\n\x01 \xff end");
  EXPECT_EQ(r.status, 422);
  EXPECT_EQ(r.content_type, "application/json");
  const auto json = nlohmann::json::parse(r.body);
  EXPECT_EQ(json["error"]["code"], "bad_point");
  EXPECT_EQ(json["error"]["message"], "point \"7\"\tat\\x\n\x01 \xEF\xBF\xBD end");
}

TEST(HttpValues, JsonQuoteKeepsValidUtf8AndReplacesInvalidSequences) {
  EXPECT_EQ(json_quote("a\xC3\xA9\xE2\x82\xAC\xF0\x9F\x9A\x9C"),
            "\"a\xC3\xA9\xE2\x82\xAC\xF0\x9F\x9A\x9C\"");
  EXPECT_EQ(json_quote("\xC0\xAF"), "\"\xEF\xBF\xBD\xEF\xBF\xBD\"");  // overlong '/'
  EXPECT_EQ(json_quote("\xED\xA0\x80"), "\"\xEF\xBF\xBD\xEF\xBF\xBD\xEF\xBF\xBD\"");  // surrogate
  EXPECT_EQ(json_quote("\xE2\x82"), "\"\xEF\xBF\xBD\xEF\xBF\xBD\"");                  // truncated
  EXPECT_EQ(json_quote(std::string_view("\0", 1)), "\"\\u0000\"");
}

TEST(HttpValues, RequestHeaderLookupIsCaseInsensitive) {
  Request r;
  r.headers = {{"content-type", "text/csv"}, {"x-a", "1"}, {"x-a", "2"}};
  EXPECT_EQ(r.header("Content-Type"), "text/csv");
  EXPECT_EQ(r.header("X-A"), "1");
  EXPECT_FALSE(r.header("authorization").has_value());
}

TEST(HttpValues, TargetPathAndQueryAreDecoded) {
  const auto t = detail::parse_target("/api/v1/runs%20x?from=2024-05-01T00%3A00&flag&q=a+b&q=c&=v");
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->path, "/api/v1/runs x");
  EXPECT_EQ(t->query.at("from"), "2024-05-01T00:00");
  EXPECT_EQ(t->query.at("flag"), "");
  EXPECT_EQ(t->query.at("q"), "a b");  // the first of repeated keys
  EXPECT_EQ(t->query.at(""), "v");
  EXPECT_EQ(detail::parse_target("/a+b")->path, "/a+b");  // '+' is literal in a path
}

TEST(HttpValues, MalformedTargetsAreRefused) {
  EXPECT_FALSE(detail::parse_target("").has_value());
  EXPECT_FALSE(detail::parse_target("*").has_value());
  EXPECT_FALSE(detail::parse_target("http://example.com/").has_value());
  EXPECT_FALSE(detail::parse_target("/a%2").has_value());
  EXPECT_FALSE(detail::parse_target("/a%zz").has_value());
  EXPECT_FALSE(detail::parse_target("/a%00b").has_value());
  EXPECT_FALSE(detail::parse_target("/a?x=%0").has_value());
}

TEST(HttpValues, AuthorityParsing) {
  EXPECT_EQ(detail::parse_authority("LocalHost:8080")->host, "localhost");
  EXPECT_EQ(detail::parse_authority("LocalHost:8080")->port, 8080u);
  EXPECT_EQ(detail::parse_authority("[::1]:80")->host, "::1");
  EXPECT_FALSE(detail::parse_authority("tractor.local")->port.has_value());
  for (const char* bad : {"", ":80", "a:0", "a:65536", "a:8x", "::1", "[::1", "a b", "a/b"}) {
    EXPECT_FALSE(detail::parse_authority(bad).has_value()) << bad;
  }
}

TEST(HttpValues, DefaultHostPolicyAcceptsOnlyOurNamesWithOurPort) {
  const detail::HostPolicy policy{{}, "127.0.0.1", 8080};
  for (const char* ok : {"127.0.0.1:8080", "localhost:8080", "LOCALHOST:8080", "[::1]:8080"}) {
    EXPECT_TRUE(detail::host_allowed(ok, policy, "127.0.0.1")) << ok;
  }
  for (const char* bad : {"evil.example:8080", "localhost:8081", "localhost", "127.0.0.2:8080", "",
                          "localhost.:8080"}) {
    EXPECT_FALSE(detail::host_allowed(bad, policy, "127.0.0.1")) << bad;
  }
  const detail::HostPolicy any{{}, "0.0.0.0", 8080};  // the address the client connected to
  EXPECT_TRUE(detail::host_allowed("192.168.1.20:8080", any, "192.168.1.20"));
  EXPECT_FALSE(detail::host_allowed("0.0.0.0:8080", any, "192.168.1.20"));
  EXPECT_TRUE(detail::host_allowed("localhost", detail::HostPolicy{{}, "127.0.0.1", 80}, ""));
}

TEST(HttpValues, ConfiguredHostsReplaceTheDefaults) {
  const detail::HostPolicy policy{{"tractor.local", "tablet.local:9000"}, "0.0.0.0", 8080};
  EXPECT_TRUE(detail::host_allowed("tractor.local:8080", policy, "10.0.0.2"));
  EXPECT_TRUE(detail::host_allowed("Tractor.Local", policy, "10.0.0.2"));
  EXPECT_TRUE(detail::host_allowed("tablet.local:9000", policy, "10.0.0.2"));
  EXPECT_FALSE(detail::host_allowed("tablet.local:8080", policy, "10.0.0.2"));
  EXPECT_FALSE(detail::host_allowed("localhost:8080", policy, "10.0.0.2"));
  EXPECT_TRUE(detail::host_allowed("whatever:1", detail::HostPolicy{{"*"}, "0.0.0.0", 8080}, ""));
}

TEST(HttpValues, OriginPolicyIsSameOriginPlusTheList) {
  const std::vector<std::string> none;
  EXPECT_TRUE(detail::origin_allowed("http://127.0.0.1:8080", "127.0.0.1:8080", none));
  EXPECT_TRUE(detail::origin_allowed("http://LOCALHOST:8080", "localhost:8080", none));
  EXPECT_TRUE(detail::origin_allowed("http://tractor.local", "tractor.local:80", none));
  EXPECT_TRUE(detail::origin_allowed("https://tractor.local", "tractor.local", none));
  EXPECT_FALSE(detail::origin_allowed("http://evil.example", "127.0.0.1:8080", none));
  EXPECT_FALSE(detail::origin_allowed("http://127.0.0.1:9999", "127.0.0.1:8080", none));
  EXPECT_FALSE(detail::origin_allowed("null", "127.0.0.1:8080", none));
  EXPECT_FALSE(detail::origin_allowed("file://", "127.0.0.1:8080", none));
  EXPECT_FALSE(detail::origin_allowed("http://127.0.0.1:8080/x", "127.0.0.1:8080", none));
  const std::vector<std::string> list{"http://tablet.local:3000/"};
  EXPECT_TRUE(detail::origin_allowed("http://tablet.local:3000", "127.0.0.1:8080", list));
  EXPECT_TRUE(detail::origin_allowed("http://127.0.0.1:8080", "127.0.0.1:8080", list));
  EXPECT_FALSE(detail::origin_allowed("http://tablet.local:3001", "127.0.0.1:8080", list));
}

TEST(HttpValues, OptionsValidationNamesTheField) {
  EXPECT_EQ(invalid_argument_message([] { ServerOptions{}.validate(); }), "");
  const auto bad = [](auto edit) {
    ServerOptions o;
    edit(o);
    return invalid_argument_message([&] { o.validate(); });
  };
  EXPECT_NE(bad([](ServerOptions& o) { o.address = "localhost"; }).find("address"),
            std::string::npos);
  EXPECT_NE(bad([](ServerOptions& o) { o.threads = 0; }).find("threads"), std::string::npos);
  EXPECT_NE(bad([](ServerOptions& o) { o.max_header_bytes = 10; }).find("max_header_bytes"),
            std::string::npos);
  EXPECT_NE(
      bad([](ServerOptions& o) { o.max_body_bytes = std::size_t{2} << 30; }).find("max_body_bytes"),
      std::string::npos);
  EXPECT_NE(
      bad([](ServerOptions& o) { o.read_timeout = std::chrono::seconds(0); }).find("read_timeout"),
      std::string::npos);
  EXPECT_NE(bad([](ServerOptions& o) { o.max_connections = 0; }).find("max_connections"),
            std::string::npos);
  EXPECT_NE(bad([](ServerOptions& o) { o.max_ws_message_bytes = 1; }).find("max_ws_message_bytes"),
            std::string::npos);
  EXPECT_NE(
      bad([](ServerOptions& o) { o.allowed_origins = {"tablet.local"}; }).find("allowed_origins"),
      std::string::npos);
  EXPECT_NE(bad([](ServerOptions& o) { o.allowed_hosts = {"a b"}; }).find("allowed_hosts"),
            std::string::npos);
  EXPECT_NE(bad([](ServerOptions& o) { o.static_dir = "/nonexistent/hitch"; }).find("static_dir"),
            std::string::npos);
  EXPECT_NE(bad([](ServerOptions& o) { o.ws_path = "stream"; }).find("ws_path"), std::string::npos);
  EXPECT_NE(invalid_argument_message([] { StreamHub hub(capacity(0)); }).find("queue_capacity"),
            std::string::npos);
}

// The queue policy on its own: full queue -> the oldest goes, counted; the writer is told once,
// just before the next message; one wake per idle period.
TEST(HttpValues, StreamQueueDropsOldestAndNoticesBeforeTheNextMessage) {
  int wakes = 0;
  detail::StreamClient client(7, "127.0.0.1", 3, [&wakes] { ++wakes; });
  const auto msg = [](int i) { return std::make_shared<const std::string>(std::to_string(i)); };
  std::uint64_t lost = 0;
  for (int i = 1; i <= 5; ++i) lost += client.push(msg(i));
  EXPECT_EQ(lost, 2u);
  EXPECT_EQ(wakes, 1);
  auto frame = client.next();
  ASSERT_TRUE(frame.text);
  EXPECT_TRUE(frame.notice);
  EXPECT_EQ(nlohmann::json::parse(*frame.text),
            nlohmann::json({{"type", "dropped"}, {"count", 2}}));
  for (const char* expected : {"3", "4", "5"}) {
    frame = client.next();
    ASSERT_TRUE(frame.text);
    EXPECT_FALSE(frame.notice);
    EXPECT_EQ(*frame.text, expected);
    client.written(frame);
  }
  EXPECT_FALSE(client.next().text);  // idle: the next push wakes the writer again
  client.push(msg(6));
  EXPECT_EQ(wakes, 2);
  const auto stats = client.stats();
  EXPECT_EQ(stats.sent, 3u);
  EXPECT_EQ(stats.dropped, 2u);
  EXPECT_EQ(stats.queued, 1u);
  client.close();
  EXPECT_EQ(client.push(msg(7)), 0u);
  EXPECT_FALSE(client.next().text);
  EXPECT_EQ(wakes, 2);
}

TEST(HttpValues, BroadcastWithoutClientsIsANoOp) {
  StreamHub hub;
  hub.broadcast("{}");
  EXPECT_FALSE(hub.send(1, "{}"));
  const auto stats = hub.stats();
  EXPECT_EQ(stats.clients, 0u);
  EXPECT_EQ(stats.sent, 0u);
}

}  // namespace
}  // namespace hitch::http

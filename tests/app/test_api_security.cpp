// End to end: the access rules of docs/api.md ("Authentication") on a real socket against the
// whole service in process: the token matrix on every POST route, open loopback reads, the read
// rule for other addresses (through Api::handle, since a test on 127.0.0.1 cannot connect from
// elsewhere), Host and Origin checks, the WebSocket upgrade's Origin check, and the generated
// token file.

#include <sys/stat.h>

#include <fstream>
#include <sstream>

#include "api/api.hpp"
#include "api_fixture.hpp"
#include "hitch/runtime/runtime.hpp"

namespace hitch::app::api_test {
namespace {

using hitch::testing::http::WsClient;

class ApiSecurity : public SharedService<ApiSecurity> {};

/// A request body for each POST route that the route refuses (so that an accepted token
/// changes nothing): bad mode, unknown members, an invalid trajectory, an unknown id.
std::string refused_body(std::string_view path) {
  if (path == "/api/v1/mode") return R"({"mode": "warp"})";
  if (path == "/api/v1/trajectories") return R"({"points": [[0, 0]]})";
  if (path == "/api/v1/trajectories/{id}/activate") return "";
  return R"({"unexpected": 1})";
}

Headers auth(std::string_view token) { return {{"Authorization", "Bearer " + std::string(token)}}; }

TEST_F(ApiSecurity, EveryPostRouteNeedsTheOperatorToken) {
  const json before = svc_->status();
  int post_routes = 0;
  for (const RouteInfo& route : api_routes()) {
    if (route.method != "POST") continue;
    ++post_routes;
    EXPECT_TRUE(route.needs_operator) << route.path;
    const std::string target = fill_id(route.path, "traj-404");
    const std::string body = refused_body(route.path);
    const auto send = [&](Headers headers) {
      if (!body.empty()) headers.emplace_back("Content-Type", "application/json");
      return svc_->request("POST", target, headers, body);
    };
    Reply r = send({});
    EXPECT_EQ(r.status, 401) << target;
    EXPECT_EQ(error_code(r), "unauthorized") << target;
    EXPECT_EQ(r.header("www-authenticate").value_or("").rfind("Bearer", 0), 0u) << target;

    for (const std::string& wrong :
         {std::string("op-token-0123456789abcdefghijklM"), std::string(kOperatorToken) + "x",
          std::string("x"), std::string()}) {
      r = send(auth(wrong));
      EXPECT_EQ(r.status, 401) << target << " token '" << wrong << "'";
      EXPECT_TRUE(r.header("www-authenticate").has_value()) << target;
    }
    r = send({{"Authorization", "Basic " + std::string(kOperatorToken)}});
    EXPECT_EQ(r.status, 401) << target << " (not a bearer token)";

    r = send(auth(kReadToken));
    EXPECT_EQ(r.status, 403) << target;
    EXPECT_EQ(error_code(r), "forbidden") << target << " " << r.body;

    r = send(auth(kOperatorToken));
    EXPECT_NE(r.status, 401) << target << " " << r.body;
    EXPECT_NE(r.status, 403) << target << " " << r.body;
    EXPECT_GE(r.status, 400) << target << " (the body is refused)";
    EXPECT_LT(r.status, 500) << target << " " << r.body;
    // The scheme is case-insensitive and spaces around the token do not matter.
    r = send({{"Authorization", "bearer  " + std::string(kOperatorToken) + " "}});
    EXPECT_NE(r.status, 401) << target;
  }
  EXPECT_EQ(post_routes, 7);
  const json after = svc_->status();
  EXPECT_EQ(after["mode"], before["mode"]);
  EXPECT_EQ(after["supervisor"]["state"], before["supervisor"]["state"]);
  EXPECT_EQ(after["run"], before["run"]);
  EXPECT_TRUE(svc_->get_json("/api/v1/trajectories")["trajectories"].empty());

  // And an accepted operator request does what it says.
  const Reply r = svc_->post("/api/v1/disengage");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(svc_->status()["supervisor"]["state"], "standby");
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged());
}

TEST_F(ApiSecurity, LoopbackReadsNeedNoToken) {
  const std::int64_t run = svc_->status()["run"]["id"].get<std::int64_t>();
  for (const RouteInfo& route : api_routes()) {
    if (route.method != "GET") continue;
    const std::string target =
        fill_id(route.path, route.path.find("trajectories") != std::string_view::npos
                                ? "figure-8"
                                : std::to_string(run));
    const Reply r = svc_->get(target);
    if (target == "/api/v1/trajectories/figure-8") {
      EXPECT_EQ(r.status, 404) << target;  // the built-in path is not in the store
    } else if (target == "/api/v1/stream") {
      EXPECT_EQ(r.status, 426) << target;  // a plain GET: past the access check, told to upgrade
    } else {
      EXPECT_EQ(r.status, 200) << target << " " << r.body.substr(0, 200);
    }
    // A wrong token on a loopback read is still just a loopback read.
    EXPECT_EQ(svc_->get(target, auth("not-the-token-at-all")).status, r.status) << target;
  }
}

http::Request network_get(std::string path, std::string_view token = {}) {
  http::Request r;
  r.method = "GET";
  r.path = r.target = std::move(path);
  r.remote_address = "192.168.1.20";
  r.loopback = false;
  if (!token.empty()) r.headers.emplace_back("authorization", "Bearer " + std::string(token));
  return r;
}

TEST_F(ApiSecurity, NetworkReadsNeedATokenUnlessOpen) {
  Api& api = svc_->service().api();
  for (const char* path : {"/api/v1/status", "/api/v1/runs", "/api/v1/trajectories", "/metrics",
                           "/api/v1/openapi.json"}) {
    http::Response r = api.handle(network_get(path));
    EXPECT_EQ(r.status, 401) << path;
    EXPECT_NE(r.body.find("\"unauthorized\""), std::string::npos) << r.body;
    const bool challenge = std::any_of(r.headers.begin(), r.headers.end(), [](const auto& h) {
      return h.first == "WWW-Authenticate" && h.second.rfind("Bearer", 0) == 0;
    });
    EXPECT_TRUE(challenge) << path;
    EXPECT_EQ(api.handle(network_get(path, "wrong-token-wrong-token")).status, 401) << path;
    EXPECT_EQ(api.handle(network_get(path, kReadToken)).status, 200) << path;
    EXPECT_EQ(api.handle(network_get(path, kOperatorToken)).status, 200) << path;
  }
  // A POST from the network with the operator token works as from loopback (here: refused body).
  http::Request post = network_get("/api/v1/mode", kOperatorToken);
  post.method = "POST";
  post.headers.emplace_back("content-type", "application/json");
  post.body = R"({"mode": "warp"})";
  EXPECT_EQ(api.handle(post).status, 400);
  post.headers[0].second = "Bearer " + std::string(kReadToken);
  EXPECT_EQ(api.handle(post).status, 403);

  // The stream: the token may come as access_token (browsers cannot set headers there).
  http::Request upgrade = network_get("/api/v1/stream");
  const std::optional<http::Response> refused = api.admit_stream(upgrade);
  ASSERT_TRUE(refused.has_value());
  EXPECT_EQ(refused->status, 401);
  upgrade.query["access_token"] = std::string(kReadToken);
  EXPECT_FALSE(api.admit_stream(upgrade).has_value());
  upgrade.query["access_token"] = "wrong-token-wrong-token";
  EXPECT_TRUE(api.admit_stream(upgrade).has_value());
  EXPECT_FALSE(api.admit_stream(network_get("/api/v1/stream", kOperatorToken)).has_value());
  // A query token is not accepted on the ordinary routes.
  http::Request query_token = network_get("/api/v1/status");
  query_token.query["access_token"] = std::string(kReadToken);
  EXPECT_EQ(api.handle(query_token).status, 401);
}

TEST(ApiOpenReads, NetworkReadsOpenWithOpenReadsButPostsStillNeedTheToken) {
  LiveService svc([](ServeConfig& c) { c.http.open_reads = true; });
  Api& api = svc.service().api();
  EXPECT_EQ(api.handle(network_get("/api/v1/status")).status, 200);
  EXPECT_EQ(api.handle(network_get("/api/v1/runs")).status, 200);
  EXPECT_FALSE(api.admit_stream(network_get("/api/v1/stream")).has_value());
  http::Request post = network_get("/api/v1/disengage");
  post.method = "POST";
  EXPECT_EQ(api.handle(post).status, 401);
}

TEST_F(ApiSecurity, ForeignHostAndCrossSiteOriginAreRefused) {
  const std::string self = "127.0.0.1:" + std::to_string(svc_->port());
  for (const std::string& host :
       {std::string("evil.example"), std::string("evil.example:") + std::to_string(svc_->port()),
        std::string("127.0.0.1:1")}) {
    const Reply r = svc_->get("/api/v1/status", {{"Host", host}});
    EXPECT_EQ(r.status, 403) << host;
    EXPECT_EQ(error_code(r), "host_refused") << r.body;
  }
  EXPECT_EQ(
      svc_->get("/api/v1/status", {{"Host", "localhost:" + std::to_string(svc_->port())}}).status,
      200);

  const json before = svc_->status();
  Headers cross = auth(kOperatorToken);
  cross.emplace_back("Origin", "http://evil.example");
  cross.emplace_back("Content-Type", "application/json");
  Reply r = svc_->request("POST", "/api/v1/disengage", cross, "{}");
  EXPECT_EQ(r.status, 403);
  EXPECT_EQ(error_code(r), "origin_refused") << r.body;
  cross[1].second = "http://" + self + ".evil.example";
  EXPECT_EQ(svc_->request("POST", "/api/v1/disengage", cross, "{}").status, 403);
  EXPECT_EQ(svc_->status()["supervisor"]["state"], before["supervisor"]["state"]);
  // A cross-site Origin on a read is not refused (reads change nothing).
  EXPECT_EQ(svc_->get("/api/v1/status", {{"Origin", "http://evil.example"}}).status, 200);

  // Same origin: accepted (here the engage is refused by the supervisor, not by the server).
  Headers same = auth(kOperatorToken);
  same.emplace_back("Origin", "http://" + self);
  same.emplace_back("Content-Type", "application/json");
  r = svc_->request("POST", "/api/v1/engage", same, "{}");
  EXPECT_EQ(r.status, 409) << r.body;
  EXPECT_EQ(body_json(r)["error"]["refusal"], "already_engaged");
}

TEST_F(ApiSecurity, WebSocketUpgradeWithAForeignOriginIsRefused) {
  const std::string self = "http://127.0.0.1:" + std::to_string(svc_->port());
  {
    WsClient evil(svc_->port(), "/api/v1/stream", "http://evil.example");
    EXPECT_FALSE(evil.open());
    EXPECT_EQ(evil.declined_status(), 403);
  }
  WsClient same(svc_->port(), "/api/v1/stream", self);
  ASSERT_TRUE(same.open());
  const std::optional<std::string> hello = same.read();
  ASSERT_TRUE(hello.has_value());
  EXPECT_EQ(json::parse(*hello, nullptr, false)["type"], "hello");
}

TEST(ApiTokenFile, GeneratedPrivateOnceAndReadBack) {
  TempDir dir;
  std::string token;
  {
    ServeConfig c = test_config(dir.path());
    c.http.token.clear();
    c.http.read_token.clear();
    Service first(c);
    EXPECT_TRUE(first.token_generated());
    const std::filesystem::path file = dir.path() / "api-token";
    EXPECT_EQ(first.token_origin(), file.string());
    struct stat st {};
    ASSERT_EQ(::stat(file.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0600u);
    std::ifstream in(file);
    std::getline(in, token);
    ASSERT_EQ(token.size(), 64u);
    EXPECT_EQ(token.find_first_not_of("0123456789abcdef"), std::string::npos) << token;
  }
  ServeConfig c = test_config(dir.path());
  c.http.token.clear();
  c.http.read_token.clear();
  Service second(c);
  EXPECT_FALSE(second.token_generated());
  second.start();
  const unsigned short port = second.http_port();
  const auto post = [&](std::string_view t) {
    return hitch::testing::http::request(
        port, "POST", "/api/v1/mode",
        {{"Authorization", "Bearer " + std::string(t)}, {"Content-Type", "application/json"}},
        R"({"mode": "warp"})");
  };
  EXPECT_EQ(post(token).status, 400);  // the token read back is the operator token
  EXPECT_EQ(post(kOperatorToken).status, 401);
  second.stop();
}

TEST(ApiTokenFile, ReadableByOthersIsRefusedNamingTheFile) {
  TempDir dir;
  const std::filesystem::path file = dir.path() / "api-token";
  {
    std::ofstream out(file);
    out << std::string(64, 'a') << "\n";
  }
  ASSERT_EQ(::chmod(file.c_str(), 0644), 0);
  ServeConfig c = test_config(dir.path());
  c.http.token.clear();
  try {
    Service service(c);
    ADD_FAILURE() << "a token file with mode 0644 was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("0644"), std::string::npos) << e.what();
  }
  // A private one with the same content is accepted and used.
  ASSERT_EQ(::chmod(file.c_str(), 0600), 0);
  Service service(c);
  EXPECT_FALSE(service.token_generated());
  EXPECT_EQ(service.token_origin(), file.string());
}

// The dashboard's folder (http.static_dir) is served outside /api/ and /metrics, and nothing
// outside it: the routes keep their answers, a path escaping the folder is refused.
TEST(ApiStaticFiles, TheDashboardFolderIsServedBesideTheApi) {
  TempDir web;
  {
    std::ofstream index(web.path() / "index.html");
    index << "<!doctype html><title>hitch</title>";
  }
  {
    std::ofstream secret(web.path().parent_path() / "hitch-static-outside.txt");
    secret << "outside";
  }
  LiveService svc([&](ServeConfig& c) { c.http.static_dir = web.path().string(); });
  const Reply page = svc.get("/");
  EXPECT_EQ(page.status, 200);
  EXPECT_EQ(page.body, "<!doctype html><title>hitch</title>");
  EXPECT_NE(page.header("content-type").value_or("").find("text/html"), std::string::npos);
  EXPECT_EQ(svc.get("/index.html").status, 200);
  EXPECT_EQ(svc.get("/missing.js").status, 404);
  EXPECT_NE(svc.get("/../hitch-static-outside.txt").body, "outside");
  EXPECT_NE(svc.get("/%2e%2e/hitch-static-outside.txt").body, "outside");
  const Reply status = svc.get("/api/v1/status");
  EXPECT_EQ(status.status, 200);
  EXPECT_TRUE(body_json(status).contains("mode"));
  EXPECT_EQ(svc.get("/metrics").status, 200);
  std::filesystem::remove(web.path().parent_path() / "hitch-static-outside.txt");
}

}  // namespace
}  // namespace hitch::app::api_test

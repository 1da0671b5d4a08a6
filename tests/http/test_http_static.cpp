// Static files through the server: index.html for folders, MIME types, HEAD, and every way out of
// the folder refused (.., encoded .., a symlink pointing outside); /api/ and /metrics and other
// methods still reach the handler.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "beast_client.hpp"
#include "server_fixture.hpp"

namespace hitch::http {
namespace {

namespace fs = std::filesystem;
using testing::http::Connection;
using testing::http::request;
using testing::http::test_options;
using testing::http::TestServer;

void write_file(const fs::path& path, const std::string& content) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << content;
}

class HttpStatic : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "hitch-http-static-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    base_ = pattern;
    const fs::path web = base_ / "web";
    write_file(web / "index.html", "<!doctype html><title>hitch</title>");
    write_file(web / "app.js", "console.log(1);");
    write_file(web / "assets" / "index-C1qkK3x3.js", "console.log(2);");
    write_file(web / "assets" / "my-app.js", "console.log(3);");
    write_file(web / "assets" / "user-examples.json", "[]");
    write_file(web / "lib" / "index-C1qkK3x3.js", "console.log(4);");
    write_file(web / "app.js.map", "{}");
    write_file(web / "style.css", "body{}");
    write_file(web / "icon.svg", "<svg/>");
    write_file(web / "logo.png", std::string("\x89PNG\r\n\x1a\n", 8));
    write_file(web / "data.json", "[1]");
    write_file(web / "font.woff2", "wOF2");
    write_file(web / "favicon.ico", "ico");
    write_file(web / "blob.bin", "bin");
    write_file(web / "docs" / "index.html", "<p>docs</p>");
    write_file(web / "empty" / "readme.txt", "no index here");
    write_file(web / ".env", "TOKEN=secret");
    write_file(base_ / "secret.txt", "TOP-SECRET");
    fs::create_symlink(base_ / "secret.txt", web / "leak.txt");
    fs::create_symlink(base_, web / "up");
    fs::create_symlink(web / "app.js", web / "alias.js");  // inside: allowed
    ServerOptions options = test_options();
    options.static_dir = web.string();
    server_ = std::make_unique<TestServer>(options);
  }
  void TearDown() override {
    server_.reset();
    std::error_code ec;
    fs::remove_all(base_, ec);
  }
  unsigned short port() const { return server_->port(); }
  /// The request target sent verbatim (the client does not normalise it).
  testing::http::Reply get(const std::string& target) { return request(port(), "GET", target); }

  fs::path base_;
  std::unique_ptr<TestServer> server_;
};

TEST_F(HttpStatic, FoldersServeTheirIndexHtml) {
  for (const char* target : {"/", "/index.html", "/?v=3"}) {
    const auto reply = get(target);
    EXPECT_EQ(reply.status, 200) << target;
    EXPECT_EQ(reply.body, "<!doctype html><title>hitch</title>");
    EXPECT_EQ(reply.header("content-type"), "text/html; charset=utf-8");
    EXPECT_EQ(reply.header("x-content-type-options"), "nosniff");
  }
  EXPECT_EQ(get("/docs").body, "<p>docs</p>");
  EXPECT_EQ(get("/docs/").body, "<p>docs</p>");
  EXPECT_EQ(get("/empty/").status, 404);
  EXPECT_EQ(server_->recorder->size(), 0u);
}

TEST_F(HttpStatic, MimeTypesFollowTheExtension) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"/app.js", "text/javascript; charset=utf-8"},
      {"/app.js.map", "application/json"},
      {"/style.css", "text/css; charset=utf-8"},
      {"/icon.svg", "image/svg+xml"},
      {"/logo.png", "image/png"},
      {"/data.json", "application/json"},
      {"/font.woff2", "font/woff2"},
      {"/favicon.ico", "image/x-icon"},
      {"/blob.bin", "application/octet-stream"},
      {"/alias.js", "text/javascript; charset=utf-8"},
  };
  for (const auto& [target, type] : cases) {
    const auto reply = get(target);
    EXPECT_EQ(reply.status, 200) << target;
    EXPECT_EQ(reply.header("content-type"), type) << target;
  }
  EXPECT_EQ(get("/logo.png").body, std::string("\x89PNG\r\n\x1a\n", 8));
}

// Content-hashed bundle files may be kept by the browser; the page and other names are
// revalidated, so that an updated service never runs under yesterday's page.
TEST_F(HttpStatic, HashedAssetsAreImmutableAndThePageIsRevalidated) {
  EXPECT_EQ(get("/assets/index-C1qkK3x3.js").header("cache-control"),
            "public, max-age=31536000, immutable");
  for (const char* target : {"/", "/index.html", "/app.js", "/assets/my-app.js", "/icon.svg",
                             "/assets/user-examples.json", "/lib/index-C1qkK3x3.js"}) {
    const auto reply = get(target);
    EXPECT_EQ(reply.status, 200) << target;
    EXPECT_EQ(reply.header("cache-control"), "no-cache") << target;
  }
}

TEST_F(HttpStatic, HeadSendsTheLengthWithoutTheBody) {
  Connection c(port());
  const auto reply = c.request("HEAD", "/app.js");
  EXPECT_EQ(reply.status, 200);
  EXPECT_EQ(reply.header("content-length"), "15");
  EXPECT_TRUE(reply.body.empty());
  EXPECT_EQ(c.request("GET", "/app.js").body, "console.log(1);");  // same connection: in sync
}

TEST_F(HttpStatic, TraversalAttemptsAreRefused) {
  for (const char* target :
       {"/../etc/passwd", "/../../../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd",
        "/%2E%2E/secret.txt", "/docs/../../secret.txt", "/docs/%2e%2e/%2e%2e/secret.txt",
        "/docs/..%2f..%2fsecret.txt", "/leak.txt", "/up/secret.txt", "/up"}) {
    const auto reply = get(target);
    EXPECT_EQ(reply.status, 403) << target;
    EXPECT_EQ(nlohmann::json::parse(reply.body)["error"]["code"], "forbidden") << target;
    EXPECT_EQ(reply.body.find("TOP-SECRET"), std::string::npos);
  }
  for (const char* target : {"/missing.js", "/.env", "/docs/.hidden", "/etc/passwd"}) {
    const auto reply = get(target);
    EXPECT_EQ(reply.status, 404) << target;
    EXPECT_EQ(nlohmann::json::parse(reply.body)["error"]["code"], "not_found") << target;
  }
  EXPECT_EQ(get("/a%00b").status, 400);
  EXPECT_EQ(server_->recorder->size(), 0u);
}

TEST_F(HttpStatic, ApiMetricsAndOtherMethodsReachTheHandler) {
  EXPECT_EQ(get("/api/v1/status").status, 200);
  EXPECT_EQ(get("/api").status, 200);
  EXPECT_EQ(get("/metrics").status, 200);
  EXPECT_EQ(request(port(), "POST", "/index.html", {}, "x").status, 200);
  const auto seen = server_->recorder->requests();
  ASSERT_EQ(seen.size(), 4u);
  EXPECT_EQ(seen[0].path, "/api/v1/status");
  EXPECT_EQ(seen[2].path, "/metrics");
  EXPECT_EQ(seen[3].method, "POST");
}

}  // namespace
}  // namespace hitch::http

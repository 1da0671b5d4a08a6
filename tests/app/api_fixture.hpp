#pragma once
// Shared by the end-to-end API tests (test_api_*.cpp): the whole `hitch serve` service in
// process (hitch::app::Service on 127.0.0.1, port 0, a fresh data folder, the embedded virtual
// vehicle), a JSON client on real sockets (the Beast test client) and a deadline-bounded wait on
// GET /api/v1/status instead of fixed sleeps.

#include <gtest/gtest.h>
#include <stdlib.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "beast_client.hpp"
#include "serve_config.hpp"
#include "service.hpp"
#include "support/temp_dir.hpp"

namespace hitch::app::api_test {

using hitch::testing::http::Headers;
using hitch::testing::http::Reply;
using nlohmann::json;

/// Known tokens (32 printable characters each, different from each other).
inline constexpr std::string_view kOperatorToken = "op-token-0123456789abcdefghijklm";
inline constexpr std::string_view kReadToken = "rd-token-0123456789abcdefghijklm";
static_assert(kOperatorToken.size() == 32 && kReadToken.size() == 32);

inline constexpr std::chrono::seconds kEngageTimeout{30};  // ~2 s normally; a loaded machine

using hitch::testing::TempDir;

/// The configuration of the tests: defaults, an ephemeral loopback port, `data_dir`, the two
/// known tokens.
inline ServeConfig test_config(const std::filesystem::path& data_dir) {
  ServeConfig c = default_serve_config();
  c.http_listen = "127.0.0.1:0";
  c.data_dir = data_dir.string();
  c.http.token = std::string(kOperatorToken);
  c.http.read_token = std::string(kReadToken);
  return c;
}

/// The body parsed as JSON; a discarded value when it is not JSON.
inline json body_json(const Reply& r) { return json::parse(r.body, nullptr, false); }

/// error.code of an error body ("" when absent).
inline std::string error_code(const Reply& r) {
  const json j = body_json(r);
  if (j.is_object() && j.contains("error") && j["error"].is_object() &&
      j["error"].contains("code") && j["error"]["code"].is_string()) {
    return j["error"]["code"].get<std::string>();
  }
  return {};
}

/// Calls `done` until it is true (true) or the deadline passes (false): for what is written to
/// the store asynchronously (samples and events reach SQLite in batches).
inline bool poll_until(const std::function<bool()>& done,
                       std::chrono::milliseconds timeout = kEngageTimeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    if (done()) return true;
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

/// A started Service with its own data folder, and a client for it.
class LiveService {
 public:
  using Tweak = std::function<void(ServeConfig&)>;

  explicit LiveService(const Tweak& tweak = {}) {
    config_ = test_config(dir_.path());
    if (tweak) tweak(config_);
    service_ = std::make_unique<Service>(config_);
    service_->start();
    port_ = service_->http_port();
  }
  ~LiveService() {
    if (service_) service_->stop();
  }
  LiveService(const LiveService&) = delete;
  LiveService& operator=(const LiveService&) = delete;

  [[nodiscard]] Service& service() noexcept { return *service_; }
  [[nodiscard]] unsigned short port() const noexcept { return port_; }
  [[nodiscard]] const ServeConfig& config() const noexcept { return config_; }
  [[nodiscard]] const std::filesystem::path& data_dir() const noexcept { return dir_.path(); }

  /// Any request on a new connection.
  Reply request(std::string_view method, std::string_view target, const Headers& headers = {},
                std::string body = {}) const {
    return hitch::testing::http::request(port_, method, target, headers, std::move(body));
  }
  /// GET without a token (loopback reads are open).
  Reply get(std::string_view target, const Headers& headers = {}) const {
    return request("GET", target, headers);
  }
  json get_json(std::string_view target) const { return body_json(get(target)); }
  /// POST with the operator token; `content_type` empty: no Content-Type header.
  Reply post(std::string_view target, std::string body = {},
             std::string_view content_type = "application/json",
             std::string_view token = kOperatorToken) const {
    Headers h;
    if (!token.empty()) h.emplace_back("Authorization", "Bearer " + std::string(token));
    if (!content_type.empty() && !body.empty()) {
      h.emplace_back("Content-Type", std::string(content_type));
    }
    return request("POST", target, h, std::move(body));
  }
  Reply post_json(std::string_view target, const json& body) const {
    return post(target, body.dump());
  }

  [[nodiscard]] json status() const { return get_json("/api/v1/status"); }

  /// Polls GET /api/v1/status until `pred` holds (true) or the deadline passes (false).
  bool wait_until(const std::function<bool(const json&)>& pred,
                  std::chrono::milliseconds timeout = kEngageTimeout) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      const json s = status();
      if (s.is_object() && pred(s)) return true;
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  /// Waits for the supervisor to be engaged in `mode` (after the warm-up: ~1.2 s).
  bool wait_engaged(std::string_view mode = "centralized") const {
    return wait_until([mode](const json& s) {
      return s["supervisor"]["state"] == "engaged" && s["mode"] == mode && s["run"].is_object();
    });
  }
  /// Waits until at least `n` more samples have completed than now.
  bool wait_samples(std::uint64_t n) const {
    const std::uint64_t start = status()["loop"]["samples"].get<std::uint64_t>();
    return wait_until(
        [&](const json& s) { return s["loop"]["samples"].get<std::uint64_t>() >= start + n; });
  }
  /// Brings the service to `mode`, engaged (switching mode, engaging as needed), and waits
  /// until the run of that engagement has begun (a switch while engaged ends the run and begins
  /// the next on the telemetry thread, a moment after the loop accepted it).
  void ensure_engaged(std::string_view mode = "centralized") const {
    json s = status();
    const json run_before = s["run"];
    bool new_run = false;
    if (s["mode"] != mode) {
      const Reply r = post_json("/api/v1/mode", {{"mode", mode}});
      ASSERT_EQ(r.status, 200) << r.body;
      new_run = true;
    }
    s = status();
    if (s["supervisor"]["state"] != "engaged") {
      const Reply r = post("/api/v1/engage");
      ASSERT_EQ(r.status, 200) << r.body;
    }
    ASSERT_TRUE(wait_until([&](const json& now) {
      return now["supervisor"]["state"] == "engaged" && now["mode"] == mode &&
             now["run"].is_object() && (!new_run || now["run"] != run_before);
    })) << status().dump();
    // The run's id is reserved at once but its row is written by the store's thread: wait
    // until the store has it too (GET /api/v1/runs/{id} answers 404 for a few ms before).
    const std::string run = "/api/v1/runs/" + status()["run"]["id"].dump();
    ASSERT_TRUE(poll_until([&] { return get(run).status == 200; })) << run;
  }
  /// Brings the service to standby (disengaged) in `mode`.
  void ensure_standby(std::string_view mode = "centralized") const {
    if (status()["supervisor"]["state"] == "engaged") {
      const Reply r = post("/api/v1/disengage");
      ASSERT_EQ(r.status, 200) << r.body;
    }
    if (status()["mode"] != mode) {
      const Reply r = post_json("/api/v1/mode", {{"mode", mode}});
      ASSERT_EQ(r.status, 200) << r.body;
    }
    ASSERT_TRUE(wait_until([mode](const json& s) {
      return s["supervisor"]["state"] == "standby" && s["mode"] == mode && s["run"].is_null();
    })) << status().dump();
  }

 private:
  TempDir dir_;
  ServeConfig config_;
  std::unique_ptr<Service> service_;
  unsigned short port_ = 0;
};

/// One LiveService shared by the tests of a suite (SetUpTestSuite), engaged before the first
/// test. `Derived` may define `static void tweak(ServeConfig&)` to change the configuration.
template <class Derived>
class SharedService : public ::testing::Test {
 public:
  static void tweak(ServeConfig& /*config*/) {}

 protected:
  static void SetUpTestSuite() {
    svc_ = new LiveService([](ServeConfig& c) { Derived::tweak(c); });
    ASSERT_TRUE(svc_->wait_engaged()) << svc_->status().dump();
    ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged());  // and the run is in the store
  }
  static void TearDownTestSuite() {
    delete svc_;
    svc_ = nullptr;
  }
  void SetUp() override { ASSERT_NE(svc_, nullptr); }

  static inline LiveService* svc_ = nullptr;
};

inline std::int64_t now_unix_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

inline bool finite_number(const json& v) { return v.is_number() && std::isfinite(v.get<double>()); }

/// Where `actual` differs from `expected`, a JSON object literal of the members to check
/// (recursively; other members of `actual` are not compared): "" when every one matches.
inline std::string mismatch(const json& actual, const json& expected, const std::string& at = "") {
  if (!expected.is_object()) {
    return actual == expected
               ? ""
               : at + " is " + actual.dump() + ", expected " + expected.dump() + "; ";
  }
  if (!actual.is_object()) return at + " is " + actual.dump() + ", expected an object; ";
  std::string out;
  for (const auto& [key, value] : expected.items()) {
    const auto it = actual.find(key);
    out +=
        it == actual.end() ? at + "/" + key + " is absent; " : mismatch(*it, value, at + "/" + key);
  }
  return out;
}
#define EXPECT_MEMBERS(actual, expected_json) \
  EXPECT_EQ(::hitch::app::api_test::mismatch((actual), ::nlohmann::json::parse(expected_json)), "")

/// `text` with every "{id}" replaced by `id`.
inline std::string fill_id(std::string_view pattern, std::string_view id) {
  std::string out(pattern);
  for (std::size_t at = out.find("{id}"); at != std::string::npos; at = out.find("{id}")) {
    out.replace(at, 4, id);
  }
  return out;
}

}  // namespace hitch::app::api_test

// End to end: the live stream (WebSocket /api/v1/stream, docs/api.md "Live stream") against the
// whole service in process: the hello, telemetry at 10 Hz with the values of the embedded
// virtual vehicle, events, and a slow reader that loses only its own messages while the control
// loop and the other clients carry on.

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "api_fixture.hpp"
#include "hitch/runtime/runtime.hpp"

namespace hitch::app::api_test {
namespace {

using hitch::testing::http::WsClient;
using Clock = std::chrono::steady_clock;

class ApiStream : public SharedService<ApiStream> {};

json parse(const std::optional<std::string>& message) {
  return message ? json::parse(*message, nullptr, false) : json();
}

/// The value of an unlabelled series in the /metrics text (NaN when absent).
double metric(const LiveService& svc, std::string_view name) {
  std::istringstream in(svc.get("/metrics").body);
  for (std::string line; std::getline(in, line);) {
    if (line.size() > name.size() && line.compare(0, name.size(), name) == 0 &&
        line[name.size()] == ' ') {
      return std::strtod(line.c_str() + name.size() + 1, nullptr);
    }
  }
  return std::nan("");
}

double distance(const json& a, const json& b) {
  return std::hypot(a["x_m"].get<double>() - b["x_m"].get<double>(),
                    a["y_m"].get<double>() - b["y_m"].get<double>());
}

/// Reads until a message of `type` (and `kind`, for events) arrives; nullopt at the deadline.
std::optional<json> read_until(WsClient& ws, std::string_view type, std::string_view kind = {},
                               std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    const json m = parse(ws.read(std::chrono::seconds(3)));
    if (!m.is_object()) return std::nullopt;  // closed or silent for 3 s
    if (m["type"] == type && (kind.empty() || m["kind"] == kind)) return m;
  }
  return std::nullopt;
}

TEST_F(ApiStream, HelloThenTelemetryAtTenHertzWithValues) {
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("centralized"));
  const json status = svc_->status();
  WsClient ws(svc_->port());
  ASSERT_TRUE(ws.open());
  const json hello = parse(ws.read());
  ASSERT_TRUE(hello.is_object());
  EXPECT_EQ(hello["type"], "hello");
  EXPECT_EQ(hello["version"], status["version"]);
  EXPECT_DOUBLE_EQ(hello["rate_hz"].get<double>(), 10.0);
  ASSERT_TRUE(hello["status"].is_object());
  EXPECT_EQ(hello["status"]["mode"], "centralized");
  EXPECT_EQ(hello["status"]["supervisor"]["state"], "engaged");

  std::vector<json> telemetry;
  const auto start = Clock::now();
  while (Clock::now() - start < std::chrono::seconds(2)) {
    const json m = parse(ws.read(std::chrono::seconds(2)));
    ASSERT_TRUE(m.is_object()) << "the stream went silent";
    if (Clock::now() - start < std::chrono::seconds(2) && m["type"] == "telemetry") {
      telemetry.push_back(m);
    }
  }
  EXPECT_GE(telemetry.size(), 15u);
  EXPECT_LE(telemetry.size(), 25u);
  ASSERT_GE(telemetry.size(), 2u);
  for (std::size_t i = 1; i < telemetry.size(); ++i) {
    EXPECT_EQ(telemetry[i]["index"].get<std::uint64_t>(),
              telemetry[i - 1]["index"].get<std::uint64_t>() + 1);  // 10 Hz: every sample
  }

  const json& t = telemetry.back();
  EXPECT_EQ(t["mode"], "centralized");
  EXPECT_EQ(t["state"], "engaged");
  EXPECT_EQ(t["steering"], true);
  EXPECT_EQ(t["faults"], json::array());
  EXPECT_EQ(t["run_id"], svc_->status()["run"]["id"]);
  EXPECT_NEAR(t["time_unix_ms"].get<double>(), static_cast<double>(now_unix_ms()), 5000.0);
  for (const char* body : {"tractor", "trailer"}) {
    SCOPED_TRACE(body);
    const json& est = t["estimate"][body];
    ASSERT_TRUE(finite_number(est["x_m"]) && finite_number(est["y_m"]) &&
                finite_number(est["psi_rad"]))
        << est.dump();
    ASSERT_TRUE(t["truth"].is_object()) << "the embedded vehicle publishes its true poses";
    const json& truth = t["truth"][body];
    ASSERT_TRUE(finite_number(truth["x_m"]) && finite_number(truth["y_m"])) << truth.dump();
    EXPECT_LT(distance(est, truth), 3.0) << est.dump() << " vs " << truth.dump();
    const json& ref = t["reference"][body];
    ASSERT_TRUE(finite_number(ref["x_m"]) && finite_number(ref["y_m"])) << ref.dump();
    EXPECT_LT(distance(ref, truth), 10.0) << "engaged: following the path";
    ASSERT_TRUE(finite_number(t["error_m"][body])) << t["error_m"].dump();
    EXPECT_LT(std::abs(t["error_m"][body].get<double>()), 5.0);
    EXPECT_TRUE(finite_number(t["command_rad"][body]));
    EXPECT_TRUE(t["on_curve"][body].is_boolean());
    const json& horizon = t["horizon_m"][body];
    ASSERT_TRUE(horizon.is_array());
    EXPECT_GT(horizon.size(), 1u);
    for (const json& p : horizon) {
      ASSERT_EQ(p.size(), 2u);
      EXPECT_TRUE(finite_number(p[0]) && finite_number(p[1]));
    }
    // The plan starts near the vehicle.
    EXPECT_LT(std::hypot(horizon[0][0].get<double>() - est["x_m"].get<double>(),
                         horizon[0][1].get<double>() - est["y_m"].get<double>()),
              3.0);
  }
  for (const char* k : {"mu", "kappa", "eta"}) EXPECT_TRUE(finite_number(t["slip"][k])) << k;
  const json& timing = t["timing_s"];
  EXPECT_TRUE(finite_number(timing["lateness"]));
  EXPECT_TRUE(finite_number(timing["loop"]));
  EXPECT_TRUE(finite_number(timing["estimator"]["preparation"]));
  ASSERT_EQ(timing["agents"].size(), 1u) << timing.dump();
  EXPECT_EQ(timing["agents"][0]["agent"], "centralized");
  EXPECT_TRUE(finite_number(timing["agents"][0]["preparation"]));
  EXPECT_TRUE(finite_number(timing["agents"][0]["feedback"]));
  EXPECT_GE(timing["agents"][0]["preparation"].get<double>(), 0.0);
  EXPECT_LT(timing["agents"][0]["feedback"].get<double>(), 0.1);
  EXPECT_EQ(timing["agents"][0]["fallback"], false);
  EXPECT_TRUE(finite_number(t["progress_m"]));
}

TEST_F(ApiStream, ModeSwitchIsStreamedAsAnEvent) {
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("centralized"));
  WsClient ws(svc_->port());
  ASSERT_TRUE(ws.open());
  ASSERT_EQ(parse(ws.read())["type"], "hello");
  const Reply r = svc_->post_json("/api/v1/mode", {{"mode", "decentralized"}});
  ASSERT_EQ(r.status, 200) << r.body;
  const std::optional<json> event = read_until(ws, "event", "mode_changed");
  ASSERT_TRUE(event.has_value());
  EXPECT_EQ((*event)["detail"], json({{"from", "centralized"}, {"to", "decentralized"}}));
  EXPECT_TRUE((*event)["sample_index"].is_number_integer());
  EXPECT_NEAR((*event)["time_unix_ms"].get<double>(), static_cast<double>(now_unix_ms()), 5000.0);
  const std::optional<json> next = read_until(ws, "telemetry");
  ASSERT_TRUE(next.has_value());
  EXPECT_EQ((*next)["mode"], "decentralized");
  EXPECT_EQ((*next)["timing_s"]["agents"].size(), 2u);
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("centralized"));
}

TEST_F(ApiStream, ASlowReaderLosesOnlyItsOwnMessages) {
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("centralized"));
  const runtime::RuntimeCounters before = svc_->service().runtime().counters();
  const double dropped_before = metric(*svc_, "hitch_stream_messages_dropped_total");
  ASSERT_FALSE(std::isnan(dropped_before));

  WsClient slow(svc_->port(), "/api/v1/stream", {}, 4096);  // and it never reads, for now
  ASSERT_TRUE(slow.open());
  WsClient normal(svc_->port());
  ASSERT_TRUE(normal.open());
  ASSERT_EQ(parse(normal.read())["type"], "hello");

  // The normal client reads for at least 6 s, and until the hub has dropped messages of the
  // slow one (its queue and the kernel's buffers hold some seconds of telemetry).
  const auto start = Clock::now();
  std::size_t received = 0;
  std::uint64_t last_index = 0;
  double max_lateness_s = 0.0;
  double dropped_now = dropped_before;
  auto next_metrics = start;
  while (Clock::now() - start < std::chrono::seconds(6) || dropped_now <= dropped_before) {
    ASSERT_LT(Clock::now() - start, std::chrono::seconds(25)) << "the hub never dropped";
    const json m = parse(normal.read(std::chrono::seconds(2)));
    ASSERT_TRUE(m.is_object()) << "the normal client stopped receiving";
    ASSERT_NE(m["type"], "dropped") << "the normal client lost messages: " << m.dump();
    if (m["type"] == "telemetry") {
      const std::uint64_t index = m["index"].get<std::uint64_t>();
      if (received > 0) {
        EXPECT_EQ(index, last_index + 1) << "a gap in the normal client's stream";
      }
      last_index = index;
      ++received;
      max_lateness_s = std::max(max_lateness_s, m["timing_s"]["lateness"].get<double>());
    }
    if (Clock::now() >= next_metrics) {
      dropped_now = metric(*svc_, "hitch_stream_messages_dropped_total");
      next_metrics = Clock::now() + std::chrono::milliseconds(500);
    }
  }
  const double elapsed_s = std::chrono::duration<double>(Clock::now() - start).count();
  EXPECT_GE(static_cast<double>(received), 8.0 * elapsed_s) << elapsed_s << " s";
  EXPECT_LE(static_cast<double>(received), 12.0 * elapsed_s + 2.0) << elapsed_s << " s";
  // A generous bound: this 2-core machine, running other tests at once, shows stalls of up to
  // ~95 ms with no client at all (docs/benchmarks.md); a loop waiting for a socket would stall
  // for seconds. The lateness itself is measured in hitch_stream_bench, not asserted here.
  EXPECT_LT(max_lateness_s, 0.25) << "the loop was held up while a client did not read";
  const runtime::RuntimeCounters after = svc_->service().runtime().counters();
  EXPECT_EQ(after.telemetry_dropped, 0u);
  EXPECT_EQ(after.telemetry_dropped, before.telemetry_dropped);
  EXPECT_LE(after.overruns, before.overruns + 1);  // at most one missed period (machine load)
  EXPECT_EQ(svc_->status()["stream"]["clients"], 2);
  RecordProperty("slow_reader_s", std::to_string(elapsed_s));
  RecordProperty("normal_client_messages", std::to_string(received));
  RecordProperty("max_lateness_ms", std::to_string(max_lateness_s * 1e3));

  // Now the slow client reads: what the kernel held, then the notice of what it lost.
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  std::optional<json> notice;
  bool hello_first = false;
  for (int i = 0; !notice && Clock::now() < deadline; ++i) {
    const json m = parse(slow.read(std::chrono::seconds(3)));
    ASSERT_TRUE(m.is_object()) << "the slow client was closed: " << slow.close_code();
    if (i == 0) hello_first = m["type"] == "hello";
    if (m["type"] == "dropped") notice = m;
  }
  EXPECT_TRUE(hello_first);
  ASSERT_TRUE(notice.has_value()) << "no dropped notice";
  EXPECT_GT((*notice)["count"].get<std::int64_t>(), 0);
  RecordProperty("dropped_notice_count", (*notice)["count"].dump());
  EXPECT_LE((*notice)["count"].get<double>(),
            metric(*svc_, "hitch_stream_messages_dropped_total") - dropped_before);
  // And it is live again: the next telemetry is current.
  const std::optional<json> live = read_until(slow, "telemetry");
  ASSERT_TRUE(live.has_value());
  EXPECT_GE((*live)["index"].get<std::uint64_t>() + 40, last_index);
}

TEST_F(ApiStream, ClientMessagesAreIgnoredAndTooLargeOnesClose1009) {
  WsClient ws(svc_->port());
  ASSERT_TRUE(ws.open());
  ASSERT_EQ(parse(ws.read())["type"], "hello");
  ws.write(R"({"type": "subscribe", "mode": "off"})");  // read and ignored
  ASSERT_TRUE(read_until(ws, "telemetry").has_value());
  EXPECT_EQ(svc_->status()["mode"], "centralized");
  ws.write(std::string(5000, 'x'));  // over 4 KiB
  std::optional<std::string> m;
  for (int i = 0; i < 100 && (m = ws.read(std::chrono::seconds(3))); ++i) {
  }
  EXPECT_FALSE(m.has_value());
  EXPECT_FALSE(ws.timed_out());
  EXPECT_EQ(ws.close_code(), 1009);
}

}  // namespace
}  // namespace hitch::app::api_test

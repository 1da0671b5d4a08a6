// End to end: every route of docs/api.md on a real socket against the whole service in process
// (the embedded virtual vehicle, guidance engaged by itself after the estimator warm-up), with
// the values it answers: status, mode switching and runs, engage/disengage and refusals, run
// history (list filters, metadata, samples as JSON and CSV, summaries, events), /metrics,
// openapi.json against the route table, 404 and 405.

#include <time.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "api/api.hpp"
#include "api_fixture.hpp"
#include "hitch/control/path/figure_eight.hpp"
#include "hitch/trajectory/import.hpp"

namespace hitch::app::api_test {
namespace {

/// RFC 3339 text of Unix milliseconds, UTC ("Z") or shifted to a +HH:00 offset (the '+'
/// percent-encoded: in a query it would be a space).
std::string rfc3339(std::int64_t unix_ms, int offset_hours = 0) {
  const std::int64_t local_ms = unix_ms + std::int64_t{offset_hours} * 3'600'000;
  const time_t seconds = static_cast<time_t>(local_ms / 1000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char text[64];
  std::size_t n = std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &tm);
  n += static_cast<std::size_t>(
      std::snprintf(text + n, sizeof text - n, ".%03d", static_cast<int>(local_ms % 1000)));
  if (offset_hours == 0) return std::string(text, n) + "Z";
  return std::string(text, n) + "%2B" + (offset_hours < 10 ? "0" : "") +
         std::to_string(offset_hours) + ":00";
}

/// The run history helpers over one shared Service (per suite).
template <class Derived>
class RunsFixture : public SharedService<Derived> {
 protected:
  using SharedService<Derived>::svc_;
  static json run(std::int64_t id) { return svc_->get_json("/api/v1/runs/" + std::to_string(id)); }
  static std::int64_t current_run() {
    return svc_->status()["run"]["id"].template get<std::int64_t>();
  }
  /// Stops the current run and waits until the store has it ended with all its samples.
  static json stop_run_and_wait_stored() {
    const Reply r = svc_->post("/api/v1/runs/stop");
    EXPECT_EQ(r.status, 200) << r.body;
    const std::int64_t id = body_json(r)["run_id"].get<std::int64_t>();
    json info;
    EXPECT_TRUE(poll_until([&] {
      info = run(id);
      return info["state"] == "ended";
    })) << info.dump();
    return info;
  }
};

class ApiRoutes : public RunsFixture<ApiRoutes> {};

TEST_F(ApiRoutes, StatusReportsEngagedGuidanceOnTheBuiltinFigureEight) {
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("centralized"));
  const Reply reply = svc_->get("/api/v1/status");
  ASSERT_EQ(reply.status, 200);
  EXPECT_EQ(reply.header("content-type").value_or(""), "application/json");
  EXPECT_EQ(reply.header("cache-control").value_or(""), "no-store");
  const json s = body_json(reply);
  ASSERT_TRUE(s.is_object()) << reply.body;
  EXPECT_EQ(s["version"], HITCH_EXPECTED_VERSION);
  EXPECT_MEMBERS(s, R"({"mode": "centralized", "engaged": true, "faults": [],
      "supervisor": {"state": "engaged", "steering": true, "faults": []}, "link": {"running": true},
      "trajectory": {"id": "figure-8", "name": "figure-8", "version": 0, "source": "builtin",
                     "closed": true},
      "loop": {"period_s": 0.1, "telemetry_dropped": 0, "scheduling": "normal"},
      "storage": {"degraded": false, "dropped": 0, "last_error": ""},
      "stream": {"clients": 0, "rate_hz": 10.0}})");
  EXPECT_GT(s["uptime_s"].get<double>(), 0.5);
  EXPECT_NEAR(s["time_unix_ms"].get<double>(), static_cast<double>(now_unix_ms()), 60'000.0);

  const json& link = s["link"];
  EXPECT_EQ(link["transport"].get<std::string>().rfind("socketpair", 0), 0u) << link.dump();
  for (const char* age : {"tractor_gnss_age_s", "trailer_gnss_age_s", "tractor_steer_age_s",
                          "trailer_feedback_age_s"}) {
    ASSERT_TRUE(finite_number(link[age])) << age << " " << link.dump();
    EXPECT_GE(link[age].get<double>(), 0.0) << age;
    EXPECT_LT(link[age].get<double>(), 0.3) << age;  // engaged: none is stale
  }
  const std::uint64_t received = link["frames"]["received"].get<std::uint64_t>();
  EXPECT_GT(received, 0u);
  EXPECT_GE(received, link["frames"]["accepted"].get<std::uint64_t>());
  EXPECT_TRUE(svc_->wait_until([&](const json& later) {
    return later["link"]["frames"]["received"].get<std::uint64_t>() > received;
  }));

  const json& est = s["estimator"];
  for (const char* k : {"mu", "kappa", "eta"}) {
    ASSERT_TRUE(finite_number(est[k])) << k << " " << est.dump();
    EXPECT_GT(est[k].get<double>(), 0.0) << k;
    EXPECT_LT(est[k].get<double>(), 2.0) << k;
  }
  // Engaged: the estimator's last solve succeeded, or had no new fix to work with.
  EXPECT_TRUE(est["status"] == "converged" || est["status"] == "acceptable" ||
              est["status"] == "invalid_input")
      << est.dump();
  ASSERT_TRUE(est["new_fix"]["tractor"].is_boolean() && est["new_fix"]["trailer"].is_boolean())
      << est.dump();
  if (est["status"] == "invalid_input") {  // only for want of a fix, never on a fresh one
    EXPECT_FALSE(est["new_fix"]["tractor"].get<bool>() && est["new_fix"]["trailer"].get<bool>())
        << est.dump();
  }

  EXPECT_NEAR(s["trajectory"]["length_m"].get<double>(), control::make_figure_eight().length_m(),
              1e-9);
  EXPECT_GE(s["run"]["id"].get<std::int64_t>(), 1);
  EXPECT_GE(s["loop"]["samples"].get<std::uint64_t>(), 12u);  // past the warm-up
}

TEST_F(ApiRoutes, ModeSwitchChangesTheModeAndStartsANewRun) {
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("centralized"));
  const std::int64_t before = current_run();
  const Reply r = svc_->post_json("/api/v1/mode", {{"mode", "decentralized"}});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.body, R"({"accepted":true,"mode":"decentralized","state":"engaged"})");
  ASSERT_TRUE(svc_->wait_until([&](const json& s) {
    return s["mode"] == "decentralized" && s["run"].is_object() && s["run"]["id"] != before;
  })) << svc_->status().dump();
  const std::int64_t after = current_run();
  EXPECT_GT(after, before);

  json old;
  ASSERT_TRUE(poll_until([&] {
    old = run(before);
    return old["state"] == "ended";
  })) << old.dump();
  EXPECT_MEMBERS(old, R"({"reason": "mode switched to decentralized", "outcome": "stopped",
                          "controller": "centralized"})");
  EXPECT_TRUE(old["ended_unix_ms"].is_number_integer());
  ASSERT_TRUE(poll_until([&] { return run(after)["state"] == "running"; }));  // written async

  const json runs = svc_->get_json("/api/v1/runs");
  ASSERT_FALSE(runs["runs"].empty());
  EXPECT_EQ(runs["runs"][0]["id"], after);  // newest first
  EXPECT_MEMBERS(runs["runs"][0], R"({"controller": "decentralized", "state": "running"})");
  EXPECT_EQ(runs["runs"][1]["id"], before);
  EXPECT_EQ(runs["runs"][1]["reason"], "mode switched to decentralized");

  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("centralized"));
}

TEST_F(ApiRoutes, EngageDisengageAndTheirRefusals) {
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("centralized"));
  Reply r = svc_->post("/api/v1/disengage");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.body, R"({"accepted":true,"mode":"centralized","state":"standby"})");
  EXPECT_TRUE(svc_->wait_until([](const json& s) { return s["run"].is_null(); }));
  EXPECT_EQ(svc_->status()["engaged"], false);

  r = svc_->post("/api/v1/disengage", "{}");
  ASSERT_EQ(r.status, 409) << r.body;
  EXPECT_MEMBERS(body_json(r), R"({"error": {"code": "refused", "refusal": "not_engaged",
                                            "faults": [], "state": "standby"}})");
  EXPECT_FALSE(body_json(r)["error"]["message"].get<std::string>().empty());

  r = svc_->post_json("/api/v1/mode", {{"mode", "off"}});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(body_json(r)["mode"], "off");
  EXPECT_EQ(svc_->status()["mode"], "off");
  r = svc_->post("/api/v1/engage");
  ASSERT_EQ(r.status, 409) << r.body;
  EXPECT_MEMBERS(body_json(r),
                 R"({"error": {"code": "refused", "refusal": "mode_off", "mode": "off"}})");
  EXPECT_EQ(svc_->status()["supervisor"]["state"], "standby");

  r = svc_->post_json("/api/v1/mode", {{"mode", "centralized"}});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.body, R"({"accepted":true,"mode":"centralized","state":"standby"})");
  r = svc_->post("/api/v1/engage", "{}");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(body_json(r)["state"], "engaged");
  EXPECT_TRUE(svc_->wait_engaged());
  r = svc_->post("/api/v1/engage");
  ASSERT_EQ(r.status, 409) << r.body;
  EXPECT_EQ(body_json(r)["error"]["refusal"], "already_engaged");
}

TEST_F(ApiRoutes, RunsStartAndStopAnswerTheRunId) {
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("centralized"));
  const std::int64_t running = current_run();
  Reply r = svc_->post("/api/v1/runs/stop");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(body_json(r)["run_id"], running);
  EXPECT_EQ(body_json(r)["state"], "standby");
  json info;
  ASSERT_TRUE(poll_until([&] {
    info = run(running);
    return info["state"] == "ended";
  })) << info.dump();
  EXPECT_EQ(info["reason"], "disengaged");

  r = svc_->post("/api/v1/runs/stop");
  ASSERT_EQ(r.status, 409) << r.body;
  EXPECT_EQ(body_json(r)["error"]["refusal"], "not_engaged");

  r = svc_->post("/api/v1/runs/start", "{}");
  ASSERT_EQ(r.status, 200) << r.body;
  const json started = body_json(r);
  EXPECT_EQ(started["state"], "engaged");
  ASSERT_TRUE(started["run_id"].is_number_integer()) << r.body;
  EXPECT_GT(started["run_id"].get<std::int64_t>(), running);
  EXPECT_EQ(current_run(), started["run_id"].get<std::int64_t>());
  // The id is reserved at once; the store's thread writes the row a moment later (a GET of
  // it may answer 404 for a few ms: not read-your-writes).
  json row;
  EXPECT_TRUE(poll_until([&] {
    row = run(started["run_id"].get<std::int64_t>());
    return row["state"] == "running";
  })) << row.dump();
}

TEST_F(ApiRoutes, RunsListFiltersByControllerTimeAndPages) {
  // At least one run of each of two structures, and at least three runs.
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("decentralized"));
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("centralized"));
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("decentralized"));
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("centralized"));
  const json all = svc_->get_json("/api/v1/runs");
  const std::int64_t total = all["total"].get<std::int64_t>();
  ASSERT_GE(total, 4);
  ASSERT_EQ(static_cast<std::int64_t>(all["runs"].size()), total);
  EXPECT_TRUE(all["next_offset"].is_null());
  for (std::size_t i = 1; i < all["runs"].size(); ++i) {
    EXPECT_LT(all["runs"][i]["id"].get<std::int64_t>(),
              all["runs"][i - 1]["id"].get<std::int64_t>());
  }

  std::int64_t by_controller = 0;
  for (const char* c : {"centralized", "decentralized"}) {
    const json page = svc_->get_json(std::string("/api/v1/runs?controller=") + c);
    EXPECT_GE(page["total"].get<std::int64_t>(), 1) << c;
    for (const json& item : page["runs"]) EXPECT_EQ(item["controller"], c);
    by_controller += page["total"].get<std::int64_t>();
  }
  EXPECT_EQ(by_controller, total);
  EXPECT_EQ(svc_->get_json("/api/v1/runs?controller=distributed")["total"], 0);
  EXPECT_EQ(svc_->get_json("/api/v1/runs?trajectory=figure-8")["total"], total);
  EXPECT_EQ(svc_->get_json("/api/v1/runs?trajectory=traj-404")["total"], 0);

  // Pages: limit and offset, next_offset until the last page.
  json page = svc_->get_json("/api/v1/runs?limit=1");
  ASSERT_EQ(page["runs"].size(), 1u);
  EXPECT_EQ(page["runs"][0]["id"], all["runs"][0]["id"]);
  EXPECT_EQ(page["next_offset"], 1);
  EXPECT_EQ(page["total"], total);
  page = svc_->get_json("/api/v1/runs?limit=2&offset=1");
  ASSERT_EQ(page["runs"].size(), 2u);
  EXPECT_EQ(page["runs"][0]["id"], all["runs"][1]["id"]);
  EXPECT_EQ(page["next_offset"], 3);
  page = svc_->get_json("/api/v1/runs?limit=1&offset=" + std::to_string(total - 1));
  ASSERT_EQ(page["runs"].size(), 1u);
  EXPECT_EQ(page["runs"][0]["id"], all["runs"][total - 1]["id"]);
  EXPECT_TRUE(page["next_offset"].is_null());
  EXPECT_TRUE(svc_->get_json("/api/v1/runs?offset=" + std::to_string(total))["runs"].empty());

  // Time filters on the start time: `from` inclusive, `to` exclusive, ms or RFC 3339.
  const json& middle = all["runs"][1];
  const std::int64_t t = middle["started_unix_ms"].get<std::int64_t>();
  std::int64_t newer = 0, older = 0;
  for (const json& item : all["runs"]) {
    (item["started_unix_ms"].get<std::int64_t>() >= t ? newer : older) += 1;
  }
  const json from = svc_->get_json("/api/v1/runs?from=" + std::to_string(t));
  EXPECT_EQ(from["total"], newer);
  EXPECT_TRUE(std::any_of(from["runs"].begin(), from["runs"].end(),
                          [&](const json& i) { return i["id"] == middle["id"]; }));
  const json to = svc_->get_json("/api/v1/runs?to=" + std::to_string(t));
  EXPECT_EQ(to["total"], older);
  for (const json& item : to["runs"]) EXPECT_LT(item["started_unix_ms"].get<std::int64_t>(), t);
  EXPECT_EQ(svc_->get_json("/api/v1/runs?from=" + rfc3339(t))["total"], newer) << rfc3339(t);
  EXPECT_EQ(svc_->get_json("/api/v1/runs?to=" + rfc3339(t))["total"], older);
  EXPECT_EQ(svc_->get_json("/api/v1/runs?from=" + rfc3339(t, 2))["total"], newer) << rfc3339(t, 2);
  EXPECT_EQ(svc_->get_json("/api/v1/runs?from=2000-01-01T00:00:00Z")["total"], total);
  EXPECT_EQ(svc_->get_json("/api/v1/runs?from=2999-01-01T00:00:00Z")["total"], 0);
  EXPECT_EQ(svc_->get_json("/api/v1/runs?to=" + std::to_string(t) +
                           "&from=" + std::to_string(t))["total"],
            0);
}

TEST_F(ApiRoutes, RunMetadataOfTheRunningRun) {
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("centralized"));
  const std::int64_t id = current_run();
  const Reply reply = svc_->get("/api/v1/runs/" + std::to_string(id));
  ASSERT_EQ(reply.status, 200) << reply.body;
  const json r = body_json(reply);
  EXPECT_EQ(r["id"], id);
  EXPECT_MEMBERS(r, R"({"controller": "centralized", "trajectory_id": "figure-8",
      "scenario_or_transport": "inproc wet-grass seed 1", "state": "running",
      "ended_unix_ms": null, "outcome": null, "reason": null,
      "config": {"vehicle": {"transport": "inproc"}, "http": {"token": "***", "read_token": "***"}}})");
  EXPECT_LE(r["started_unix_ms"].get<std::int64_t>(), now_unix_ms());
  EXPECT_GT(r["started_unix_ms"].get<std::int64_t>(), now_unix_ms() - 600'000);
  EXPECT_TRUE(r["sample_count"].is_number_integer());
  // The configuration stored with a run never holds a token's value.
  EXPECT_EQ(reply.body.find(kOperatorToken), std::string::npos);
  EXPECT_EQ(reply.body.find(kReadToken), std::string::npos);
}

TEST_F(ApiRoutes, SamplesAsJsonAndCsv) {
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("centralized"));
  ASSERT_TRUE(svc_->wait_samples(30));
  const json info = stop_run_and_wait_stored();
  const std::int64_t id = info["id"].get<std::int64_t>();
  const std::int64_t n = info["sample_count"].get<std::int64_t>();
  ASSERT_GE(n, 25) << info.dump();
  const std::string base = "/api/v1/runs/" + std::to_string(id) + "/samples";

  const Reply reply = svc_->get(base);
  ASSERT_EQ(reply.status, 200) << reply.body.substr(0, 200);
  const json j = body_json(reply);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["run_id"], id);
  const json& columns = j["columns"];
  ASSERT_EQ(columns.size(), 51u) << columns.dump();
  EXPECT_EQ(columns[0], "index");
  EXPECT_EQ(columns[1], "t_s");
  const auto col = [&](std::string_view name) {
    return static_cast<std::size_t>(std::find(columns.begin(), columns.end(), name) -
                                    columns.begin());
  };
  for (const char* name : {"mode", "state", "x_t_m", "tractor_error_m", "true_x_t_m"}) {
    EXPECT_LT(col(name), columns.size()) << name;
  }
  const json& rows = j["rows"];
  ASSERT_EQ(static_cast<std::int64_t>(rows.size()), n);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), columns.size());
    EXPECT_EQ(rows[i][0], i);
    if (i > 0) {
      EXPECT_GE(rows[i][1].get<double>(), rows[i - 1][1].get<double>());
    }
    EXPECT_EQ(rows[i][col("mode")], "centralized");
    EXPECT_TRUE(finite_number(rows[i][col("true_x_t_m")])) << "simulated run: truth recorded";
  }
  EXPECT_NEAR(info["duration_s"].get<double>(), rows.back()[1].get<double>(), 1e-4);  // t_s: 0.1 ms

  const json every = svc_->get_json(base + "?every=10");
  ASSERT_EQ(static_cast<std::int64_t>(every["rows"].size()), (n + 9) / 10);
  for (const json& row : every["rows"]) EXPECT_EQ(row[0].get<std::int64_t>() % 10, 0);
  const json ranged = svc_->get_json(base + "?from_s=1&to_s=2");
  EXPECT_GE(ranged["rows"].size(), 8u);
  EXPECT_LE(ranged["rows"].size(), 12u);
  for (const json& row : ranged["rows"]) {
    EXPECT_GE(row[1].get<double>(), 1.0);
    EXPECT_LE(row[1].get<double>(), 2.0);
  }
  EXPECT_EQ(svc_->get_json(base + "?limit=5")["rows"].size(), 5u);

  const Reply csv = svc_->get(base + "?format=csv");
  ASSERT_EQ(csv.status, 200);
  EXPECT_EQ(csv.header("content-type").value_or("").rfind("text/csv", 0), 0u);
  EXPECT_NE(csv.header("content-disposition").value_or("").find("attachment"), std::string::npos);
  std::istringstream lines(csv.body);
  std::string header;
  std::getline(lines, header);
  std::string expected;
  for (const json& c : columns) expected += (expected.empty() ? "" : ",") + c.get<std::string>();
  EXPECT_EQ(header, expected);
  std::int64_t data_lines = 0;
  for (std::string line; std::getline(lines, line);) data_lines += line.empty() ? 0 : 1;
  EXPECT_EQ(data_lines, n);
  const Reply accept = svc_->get(base, {{"Accept", "text/csv"}});
  ASSERT_EQ(accept.status, 200);
  EXPECT_EQ(accept.body, csv.body);
  EXPECT_EQ(accept.header("content-type"), csv.header("content-type"));
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("centralized"));
}

TEST_F(ApiRoutes, SummaryComputedWhileRunningStoredOnceEnded) {
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("centralized"));
  ASSERT_TRUE(svc_->wait_samples(10));
  const std::int64_t id = current_run();
  const std::string target = "/api/v1/runs/" + std::to_string(id) + "/summary";
  Reply r = svc_->get(target);
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.header("x-hitch-summary").value_or(""), "computed-from-samples");
  json s = body_json(r);
  EXPECT_EQ(s["controller"], "centralized");
  ASSERT_TRUE(s["errors_m"].is_object()) << r.body;
  EXPECT_TRUE(s["errors_m"]["tractor"].is_object());
  EXPECT_TRUE(s["errors_m"]["trailer"].is_object());
  EXPECT_GT(s["samples"].get<std::int64_t>(), 0);

  const json info = stop_run_and_wait_stored();
  ASSERT_EQ(info["id"], id);
  r = svc_->get(target);
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.header("x-hitch-summary").value_or(""), "stored");
  s = body_json(r);
  EXPECT_EQ(s["controller"], "centralized");
  ASSERT_TRUE(s["errors_m"].is_object()) << r.body;
  EXPECT_EQ(s["samples"], info["sample_count"]);  // every sample of the run was summarised
  ASSERT_TRUE(s["timing_ms"].is_array());
  ASSERT_FALSE(s["timing_ms"].empty());
  EXPECT_EQ(s["timing_ms"][0]["agent"], "centralized");
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("centralized"));
}

TEST_F(ApiRoutes, EventsOfARunHoldItsModeAndStateChanges) {
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("centralized"));
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("distributed"));  // begins a run: mode_changed
  const std::int64_t id = current_run();
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_standby("distributed"));  // ends it: state_changed
  const std::string target = "/api/v1/runs/" + std::to_string(id) + "/events";
  json events;
  const auto has = [&](std::string_view kind) {
    for (const json& e : events["events"]) {
      if (e["kind"] == kind) return true;
    }
    return false;
  };
  ASSERT_TRUE(poll_until([&] {
    events = svc_->get_json(target);
    return has("mode_changed") && has("state_changed");
  })) << events.dump();
  EXPECT_EQ(events["run_id"], id);
  for (const json& e : events["events"]) {
    EXPECT_TRUE(e["wall_unix_ms"].is_number_integer()) << e.dump();
    EXPECT_TRUE(e["sample_index"].is_number_integer()) << e.dump();
    EXPECT_TRUE(e["kind"].is_string()) << e.dump();
    EXPECT_TRUE(e["detail"].is_object()) << e.dump();
    EXPECT_NEAR(e["wall_unix_ms"].get<double>(), static_cast<double>(now_unix_ms()), 600'000.0);
  }
  const json one = svc_->get_json(target + "?limit=1");
  ASSERT_EQ(one["events"].size(), 1u);
  EXPECT_EQ(one["events"][0], events["events"][0]);
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("centralized"));
}

TEST_F(ApiRoutes, MetricsIsPrometheusText) {
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("centralized"));
  const Reply r = svc_->get("/metrics");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.header("content-type").value_or("").rfind("text/plain", 0), 0u);
  EXPECT_NE(r.header("content-type").value_or("").find("version=0.0.4"), std::string::npos);
  EXPECT_NE(r.body.find("\nhitch_loop_lateness_seconds_bucket{"), std::string::npos);
  EXPECT_NE(r.body.find("\nhitch_solver_preparation_seconds_bucket{agent=\"centralized\""),
            std::string::npos);
  EXPECT_NE(r.body.find("# TYPE hitch_loop_lateness_seconds histogram"), std::string::npos);
  EXPECT_EQ(r.body.back(), '\n');
}

TEST_F(ApiRoutes, OpenApiDocumentHasExactlyTheRoutes) {
  const Reply r = svc_->get("/api/v1/openapi.json");
  ASSERT_EQ(r.status, 200);
  const json doc = body_json(r);
  ASSERT_TRUE(doc.is_object()) << "openapi.json is not valid JSON";
  EXPECT_EQ(doc["openapi"].get<std::string>().rfind("3.1", 0), 0u);
  std::map<std::string, std::set<std::string>> expected;
  for (const RouteInfo& route : api_routes()) {
    std::string method(route.method);
    std::transform(method.begin(), method.end(), method.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    expected[std::string(route.path)].insert(method);
  }
  expected["/api/v1/stream"].insert("get");  // in the table too: a GET without upgrade is 426
  const Reply plain = svc_->get("/api/v1/stream");
  EXPECT_EQ(plain.status, 426);
  EXPECT_EQ(error_code(plain), "upgrade_required");
  EXPECT_EQ(plain.header("upgrade").value_or(""), "websocket");
  std::map<std::string, std::set<std::string>> documented;
  const std::set<std::string> verbs = {"get", "put", "post", "delete", "head", "patch"};
  ASSERT_TRUE(doc["paths"].is_object());
  for (const auto& [path, item] : doc["paths"].items()) {
    documented[path];  // a path without operations still counts
    for (const auto& [key, op] : item.items()) {
      if (verbs.count(key) != 0) documented[path].insert(key);
    }
  }
  EXPECT_EQ(documented, expected);
}

TEST_F(ApiRoutes, UnknownRoutesAndIdsAre404WrongMethodsAre405) {
  for (const char* target :
       {"/api/v1/nope", "/nope", "/api/v1/runs/999999", "/api/v1/runs/999999/samples",
        "/api/v1/runs/999999/summary", "/api/v1/runs/999999/events",
        "/api/v1/trajectories/traj-999", "/api/v1/status/extra", "/api/v2/status"}) {
    const Reply r = svc_->get(target);
    EXPECT_EQ(r.status, 404) << target;
    EXPECT_EQ(error_code(r), "not_found") << target << " " << r.body;
  }
  const struct {
    const char* method;
    const char* target;
    const char* allow;
  } wrong[] = {{"POST", "/api/v1/status", "GET"},
               {"GET", "/api/v1/mode", "POST"},
               {"GET", "/api/v1/engage", "POST"},
               {"DELETE", "/api/v1/trajectories", "GET, POST"},
               {"GET", "/api/v1/trajectories/traj-1/activate", "POST"},
               {"PUT", "/api/v1/runs/1", "GET"},
               {"POST", "/metrics", "GET"}};
  for (const auto& w : wrong) {
    const Reply r = svc_->request(w.method, w.target,
                                  {{"Authorization", "Bearer " + std::string(kOperatorToken)}}, "");
    EXPECT_EQ(r.status, 405) << w.method << " " << w.target;
    EXPECT_EQ(error_code(r), "method_not_allowed") << r.body;
    EXPECT_EQ(r.header("allow").value_or("<none>"), w.allow) << w.method << " " << w.target;
  }
}

// ---- Trajectories: a Service of their own (activation changes what the runs above expect).

/// The docs' closed rectangle with half-circle ends of radius 10 m (docs/trajectories.md).
std::string rectangle(std::string_view name, double l = 40.0) {
  char text[512];
  std::snprintf(text, sizeof text, R"({"name": "%s", "closed": true, "segments": [
      {"type": "line", "start": [0, -10], "end": [%g, -10]},
      {"type": "arc", "center": [%g, 0], "radius": 10, "start_angle_deg": -90, "sweep_deg": 180},
      {"type": "line", "start": [%g, 10], "end": [0, 10]},
      {"type": "arc", "center": [0, 0], "radius": 10, "start_angle_deg": 90, "sweep_deg": 180}]})",
                std::string(name).c_str(), l, l, l);
  return text;
}

std::string figure_eight(std::string_view name) {
  return trajectory::export_segments_json(control::make_figure_eight(), name);
}

class ApiTrajectories : public RunsFixture<ApiTrajectories> {};

void expect_preview(const json& preview, bool closed) {
  ASSERT_TRUE(preview.is_array());
  ASSERT_GE(preview.size(), 3u);
  for (const json& p : preview) {
    ASSERT_EQ(p.size(), 2u);
    EXPECT_TRUE(finite_number(p[0]) && finite_number(p[1])) << p.dump();
  }
  if (closed) {
    EXPECT_EQ(preview.front(), preview.back());
  }
}

TEST_F(ApiTrajectories, UploadJsonSegmentsCreatedOnceThenFound) {
  const std::string body = figure_eight("fig8-upload");
  Reply r = svc_->post("/api/v1/trajectories", body);
  ASSERT_EQ(r.status, 201) << r.body;
  const json first = body_json(r);
  EXPECT_MEMBERS(first, R"({"created": true, "geometry": {"closed": true}, "trajectory":
      {"name": "fig8-upload", "version": 1, "format": "json_segments", "active": false}})");
  const json& rec = first["trajectory"];
  EXPECT_EQ(rec["id"].get<std::string>().rfind("traj-", 0), 0u) << rec.dump();
  EXPECT_EQ(rec["content_hash"].get<std::string>().size(), 64u);
  EXPECT_NEAR(rec["created_unix_ms"].get<double>(), static_cast<double>(now_unix_ms()), 60'000.0);
  EXPECT_NEAR(first["geometry"]["length_m"].get<double>(), control::make_figure_eight().length_m(),
              1e-6);
  expect_preview(first["preview_m"], true);

  r = svc_->post("/api/v1/trajectories", body);
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(body_json(r)["created"], false);
  EXPECT_EQ(body_json(r)["trajectory"], rec);

  r = svc_->post("/api/v1/trajectories", rectangle("headland loop"));
  ASSERT_EQ(r.status, 201) << r.body;
  const json rect = body_json(r);
  EXPECT_NEAR(rect["geometry"]["length_m"].get<double>(), 80.0 + 20.0 * M_PI, 1e-6);
  EXPECT_EQ(rect["geometry"]["elements"], 4);
  EXPECT_NE(rect["trajectory"]["id"], rec["id"]);
  // Different content under the same name: the next version of the same id.
  r = svc_->post("/api/v1/trajectories", rectangle("headland loop", 50.0));
  ASSERT_EQ(r.status, 201) << r.body;
  EXPECT_EQ(body_json(r)["trajectory"]["id"], rect["trajectory"]["id"]);
  EXPECT_EQ(body_json(r)["trajectory"]["version"], 2);
}

TEST_F(ApiTrajectories, UploadCsvAndGeoJson) {
  Reply r = svc_->post("/api/v1/trajectories?name=row-12&closed=false",
                       "x_m,y_m\n0,0\n10,0.2\n20,0.5\n30,0.6\n", "text/csv");
  ASSERT_EQ(r.status, 201) << r.body;
  json j = body_json(r);
  EXPECT_MEMBERS(j, R"({"trajectory": {"name": "row-12", "format": "csv"},
                        "geometry": {"closed": false}})");
  EXPECT_NEAR(j["geometry"]["length_m"].get<double>(),
              std::hypot(10, 0.2) + std::hypot(10, 0.3) + std::hypot(10, 0.1), 1e-9);
  ASSERT_EQ(j["preview_m"].size(), 4u);

  r = svc_->post("/api/v1/trajectories?name=row-12-wgs84",
                 "# recorded\nlon_deg,lat_deg\n8.0230000,52.2820000\n8.0233700,52.2820100\n"
                 "8.0237400,52.2820150\n",
                 "text/csv");
  ASSERT_EQ(r.status, 201) << r.body;
  j = body_json(r);
  EXPECT_NEAR(j["preview_m"][0][0].get<double>(), 0.0, 1e-6);  // the field origin
  EXPECT_NEAR(j["preview_m"][0][1].get<double>(), 0.0, 1e-6);

  const std::string geojson = R"({"type": "Feature", "properties": {"name": "row 13"},
    "geometry": {"type": "LineString", "coordinates":
      [[8.0230, 52.2820, 61.2], [8.02337, 52.28201, 61.3], [8.02374, 52.282015]]}})";
  r = svc_->post("/api/v1/trajectories", geojson, "application/geo+json");
  ASSERT_EQ(r.status, 201) << r.body;
  j = body_json(r);
  EXPECT_MEMBERS(j, R"({"trajectory": {"name": "row 13", "format": "geojson"}})");
  ASSERT_EQ(j["preview_m"].size(), 3u);
  EXPECT_NEAR(j["preview_m"][0][0].get<double>(), 0.0, 1e-6);
  // 0.00037 deg of longitude at 52.282 N is ~25.2 m east; 0.00001 deg of latitude ~1.1 m north.
  EXPECT_NEAR(j["preview_m"][1][0].get<double>(), 25.2, 0.3);
  EXPECT_NEAR(j["preview_m"][1][1].get<double>(), 1.11, 0.05);
}

TEST_F(ApiTrajectories, ListFetchAndDryRun) {
  Reply r = svc_->post("/api/v1/trajectories", rectangle("listed loop"));
  ASSERT_EQ(r.status, 201) << r.body;
  const std::string id = body_json(r)["trajectory"]["id"];
  json list = svc_->get_json("/api/v1/trajectories")["trajectories"];
  ASSERT_TRUE(list.is_array());
  const std::size_t count = list.size();
  const auto listed =
      std::find_if(list.begin(), list.end(), [&](const json& t) { return t["id"] == id; });
  ASSERT_NE(listed, list.end());
  std::set<std::string> keys;
  for (const auto& [k, v] : listed->items()) keys.insert(k);
  EXPECT_EQ(keys, (std::set<std::string>{"id", "version", "name", "content_hash", "format",
                                         "created_unix_ms", "active"}));

  r = svc_->get("/api/v1/trajectories/" + id);
  ASSERT_EQ(r.status, 200) << r.body;
  json one = body_json(r);
  EXPECT_EQ(one["id"], id);
  EXPECT_MEMBERS(one, R"({"name": "listed loop", "version": 1,
                          "definition": {"name": "listed loop", "closed": true}})");
  ASSERT_EQ(one["definition"]["segments"].size(), 4u);
  EXPECT_EQ(one["definition"]["segments"][1]["radius"], 10);
  expect_preview(one["preview_m"], true);
  EXPECT_EQ(svc_->get_json("/api/v1/trajectories/" + id + "?version=1")["version"], 1);
  EXPECT_EQ(svc_->get("/api/v1/trajectories/" + id + "?version=9").status, 404);

  r = svc_->post("/api/v1/trajectories?dry_run=true", rectangle("dry loop", 30.0));
  ASSERT_EQ(r.status, 200) << r.body;
  const json dry = body_json(r);
  EXPECT_MEMBERS(dry, R"({"valid": true, "stored": false})");
  EXPECT_NEAR(dry["geometry"]["length_m"].get<double>(), 60.0 + 20.0 * M_PI, 1e-6);
  expect_preview(dry["preview_m"], true);
  list = svc_->get_json("/api/v1/trajectories")["trajectories"];
  EXPECT_EQ(list.size(), count);
  for (const json& t : list) EXPECT_NE(t["name"], "dry loop");
}

TEST_F(ApiTrajectories, ActivateRefusedWhileEngagedAcceptedAfterDisengage) {
  Reply r = svc_->post("/api/v1/trajectories", figure_eight("fig8-active"));
  ASSERT_EQ(r.status, 201) << r.body;
  const std::string id = body_json(r)["trajectory"]["id"];
  const std::string activate = "/api/v1/trajectories/" + id + "/activate";
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("centralized"));
  r = svc_->post(activate);
  ASSERT_EQ(r.status, 409) << r.body;
  EXPECT_MEMBERS(body_json(r), R"({"error": {"code": "refused", "refusal": "engaged"}})");
  EXPECT_EQ(svc_->status()["trajectory"]["source"], "builtin");

  ASSERT_NO_FATAL_FAILURE(svc_->ensure_standby("centralized"));
  r = svc_->post(activate + "?version=1");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_MEMBERS(body_json(r), R"({"accepted": true, "state": "standby", "remembered": true,
                                   "trajectory": {"active": true, "version": 1}})");
  EXPECT_EQ(body_json(r)["trajectory"]["id"], id);
  const json t = svc_->status()["trajectory"];
  EXPECT_EQ(t["id"], id);
  EXPECT_MEMBERS(t, R"({"version": 1, "name": "fig8-active", "source": "store"})");
  EXPECT_NEAR(t["length_m"].get<double>(), control::make_figure_eight().length_m(), 1e-6);
  for (const json& item : svc_->get_json("/api/v1/trajectories")["trajectories"]) {
    EXPECT_EQ(item["active"], item["id"] == id) << item.dump();
  }
  EXPECT_MEMBERS(svc_->get_json("/api/v1/trajectories/active"),
                 R"({"version": 1, "name": "fig8-active", "source": "store"})");
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("centralized"));
  EXPECT_EQ(run(current_run())["trajectory_id"], id);

  // Back to the built-in path by its id: the stored one is no longer active.
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_standby("centralized"));
  r = svc_->post("/api/v1/trajectories/figure-8/activate");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_MEMBERS(body_json(r), R"({"accepted": true, "remembered": true,
                                   "trajectory": {"id": "figure-8", "source": "builtin"}})");
  EXPECT_MEMBERS(svc_->status()["trajectory"], R"({"id": "figure-8", "source": "builtin"})");
  const json active = svc_->get_json("/api/v1/trajectories/active");
  EXPECT_MEMBERS(active, R"({"id": "figure-8", "version": 0, "source": "builtin",
                            "geometry": {"closed": true}})");
  EXPECT_NEAR(active["geometry"]["length_m"].get<double>(), control::make_figure_eight().length_m(),
              1e-6);
  expect_preview(active["preview_m"], true);
  for (const json& item : svc_->get_json("/api/v1/trajectories")["trajectories"]) {
    EXPECT_FALSE(item["active"].get<bool>()) << item.dump();
  }
}

}  // namespace
}  // namespace hitch::app::api_test

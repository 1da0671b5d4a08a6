// End to end: the path as the API shows it (docs/api.md): an engagement far from the active path
// refused 409 with the figures; the progress along an open path in the status, the live stream
// and the stored samples; the end of the path (path_complete: standby, the run completed, a
// refused engagement).

#include <cmath>

#include "api_fixture.hpp"
#include "hitch/control/path/headland_pattern.hpp"
#include "hitch/trajectory/export.hpp"

namespace hitch::app::api_test {
namespace {

using hitch::testing::http::WsClient;
using Clock = std::chrono::steady_clock;

json parse(const std::optional<std::string>& message) {
  return message ? json::parse(*message, nullptr, false) : json();
}

/// The column index of `name` in a samples answer (-1: none).
int column(const json& samples, std::string_view name) {
  const json& c = samples["columns"];
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c[i] == name) return static_cast<int>(i);
  }
  return -1;
}

/// After a hand-back at the end of the path: the status is standby with path_complete and no
/// trip fault, and run `run_id` has ended (returned).
json expect_standby_and_ended_run(LiveService& svc, std::int64_t run_id) {
  const json done = svc.status();
  EXPECT_EQ(done["supervisor"]["state"], "standby");
  EXPECT_EQ(done["supervisor"]["path_complete"], true);
  EXPECT_EQ(done["supervisor"]["trip_faults"], json::array());
  EXPECT_TRUE(poll_until(
      [&] { return svc.get_json("/api/v1/runs/" + std::to_string(run_id))["state"] == "ended"; }));
  return svc.get_json("/api/v1/runs/" + std::to_string(run_id));
}

TEST(ApiPath, EngagingFarFromTheActivatedPathIsRefusedWithTheFigures) {
  // The embedded vehicle stays where it is when a path is activated.
  LiveService svc([](ServeConfig& c) { c.place_on_activated_path = false; });
  ASSERT_TRUE(svc.wait_engaged()) << svc.status().dump();
  // The figure-8 is closed: it has no end, so no remaining and no time to go.
  const json eight = svc.status()["progress"];
  EXPECT_TRUE(finite_number(eight["done_m"])) << eight.dump();
  EXPECT_TRUE(eight["remaining_m"].is_null()) << eight.dump();
  EXPECT_TRUE(eight["time_to_go_s"].is_null()) << eight.dump();

  // A straight 200 m north of the figure-8, activated while disengaged.
  Reply r = svc.post("/api/v1/trajectories", R"({"name": "far away", "closed": false, "segments":
      [{"type": "line", "start": [-20, 200], "end": [30, 200]}]})");
  ASSERT_EQ(r.status, 201) << r.body;
  const std::string id = body_json(r)["trajectory"]["id"];
  ASSERT_NO_FATAL_FAILURE(svc.ensure_standby());
  r = svc.post("/api/v1/trajectories/" + id + "/activate");
  ASSERT_EQ(r.status, 200) << r.body;

  r = svc.post("/api/v1/engage");
  ASSERT_EQ(r.status, 409) << r.body;
  const json e = body_json(r)["error"];
  EXPECT_MEMBERS(body_json(r), R"({"error": {"code": "refused", "refusal": "not_on_path",
                                    "faults": [], "state": "standby",
                                    "acquisition": {"body": "tractor", "max_cross_track_m": 0.5,
                                                    "duration_s": 0}}})");
  const json& a = e["acquisition"];
  EXPECT_GT(a["cross_track_m"].get<double>(), 150.0) << a.dump();
  EXPECT_TRUE(finite_number(a["heading_error_deg"])) << a.dump();
  EXPECT_NEAR(a["max_heading_deg"].get<double>(), 20.0, 1e-9);
  EXPECT_TRUE(finite_number(a["remaining_m"])) << "an open path";
  const std::string message = e["message"];
  EXPECT_EQ(message.rfind("engage refused: the tractor is ", 0), 0u) << message;
  EXPECT_NE(message.find(" m from the path (limit 0.50 m), heading error "), std::string::npos)
      << message;
  EXPECT_NE(message.find("drive onto the path, in its direction of travel, first"),
            std::string::npos)
      << message;
  const json after = svc.status();
  EXPECT_EQ(after["supervisor"]["state"], "standby");
  EXPECT_EQ(after["engaged"], false);
  EXPECT_TRUE(after["run"].is_null()) << "no run begins";
}

TEST(ApiPath, AnOpenPathShowsItsProgressAndEndsTheRunCompleted) {
  // The embedded vehicle starts on the configured path, 5 m in: 10 m (~10 s) to its end.
  LiveService svc([](ServeConfig& c) {
    c.runtime.path = std::make_shared<const control::Path>(
        control::Path::from_segments({control::LineSegment{{0.0, 0.0}, {15.0, 0.0}}}, false));
  });
  ASSERT_TRUE(svc.wait_engaged()) << svc.status().dump();
  const std::int64_t run_id = svc.status()["run"]["id"];
  WsClient ws(svc.port());
  ASSERT_TRUE(ws.open());

  // The status: done + remaining is the length, time to go is remaining / (mu v).
  const json s = svc.status();
  const json& p = s["progress"];
  ASSERT_TRUE(finite_number(p["done_m"]) && finite_number(p["remaining_m"])) << p.dump();
  EXPECT_NEAR(p["done_m"].get<double>() + p["remaining_m"].get<double>(), 15.0, 1e-9);
  EXPECT_GT(p["remaining_m"].get<double>(), 2.0);
  EXPECT_NEAR(p["time_to_go_s"].get<double>(),
              p["remaining_m"].get<double>() / s["estimator"]["mu"].get<double>(), 1e-9);
  EXPECT_EQ(s["supervisor"]["path_complete"], false);
  EXPECT_TRUE(s["supervisor"]["off_path"].is_null());

  // The stream: progress in every telemetry message, then the path_complete event.
  double last_remaining = 1e9;
  int telemetry = 0;
  std::optional<json> complete;
  const auto deadline = Clock::now() + std::chrono::seconds(40);
  while (!complete && Clock::now() < deadline) {
    const json m = parse(ws.read(std::chrono::seconds(3)));
    ASSERT_TRUE(m.is_object()) << "the stream went silent";
    if (m["type"] == "telemetry" && m["state"] == "engaged") {
      const json& q = m["progress"];
      ASSERT_TRUE(finite_number(q["remaining_m"])) << q.dump();
      EXPECT_LE(q["remaining_m"].get<double>(), last_remaining + 0.05) << "decreasing";
      last_remaining = q["remaining_m"].get<double>();
      EXPECT_EQ(m["path_complete"], false);
      ++telemetry;
    } else if (m["type"] == "event" && m["kind"] == "path_complete") {
      complete = m;
    }
  }
  ASSERT_TRUE(complete.has_value()) << "no path_complete event";
  EXPECT_GT(telemetry, 20);
  EXPECT_EQ((*complete)["run_id"], run_id);
  EXPECT_MEMBERS(*complete, R"({"detail": {"path": {"body": "tractor"}}})");
  EXPECT_LE((*complete)["detail"]["path"]["remaining_m"].get<double>(), 0.1);
  std::optional<json> after;
  while (!after && Clock::now() < deadline) {
    const json m = parse(ws.read(std::chrono::seconds(3)));
    ASSERT_TRUE(m.is_object());
    if (m["type"] == "telemetry") after = m;
  }
  ASSERT_TRUE(after.has_value());
  EXPECT_EQ((*after)["state"], "standby");
  EXPECT_EQ((*after)["path_complete"], true);
  EXPECT_EQ((*after)["steering"], false);

  // The status and the run: standby, not a fault; the run completed.
  ASSERT_TRUE(svc.wait_until([](const json& x) { return x["run"].is_null(); }));
  const json run = expect_standby_and_ended_run(svc, run_id);
  EXPECT_EQ(run["outcome"], "completed") << run.dump();
  EXPECT_EQ(run["reason"].get<std::string>().rfind(
                "path complete: the tractor reached the end of the path at 1", 0),
            0u)
      << run.dump();

  // The stored samples carry the progress, in the last three columns.
  const json samples = svc.get_json("/api/v1/runs/" + std::to_string(run_id) + "/samples");
  const int done_c = column(samples, "path_done_m");
  const int remaining_c = column(samples, "path_remaining_m");
  const int ttg_c = column(samples, "time_to_go_s");
  ASSERT_EQ(done_c, static_cast<int>(samples["columns"].size()) - 3) << samples["columns"].dump();
  ASSERT_EQ(remaining_c, done_c + 1);
  ASSERT_EQ(ttg_c, done_c + 2);
  const json& rows = samples["rows"];
  ASSERT_GT(rows.size(), 20u);
  double previous = -1.0;
  for (const json& row : rows) {
    ASSERT_TRUE(finite_number(row[done_c]) && finite_number(row[remaining_c])) << row.dump();
    EXPECT_NEAR(row[done_c].get<double>() + row[remaining_c].get<double>(), 15.0, 1e-3);
    EXPECT_GE(row[done_c].get<double>(), previous - 0.05);
    previous = row[done_c].get<double>();
    EXPECT_TRUE(finite_number(row[ttg_c]));
  }
  EXPECT_GT(previous, 14.8) << "the last sample is at the end";
  const std::string csv =
      svc.get("/api/v1/runs/" + std::to_string(run_id) + "/samples?format=csv").body;
  EXPECT_NE(csv.substr(0, csv.find('\n')).find(",path_done_m,path_remaining_m,time_to_go_s"),
            std::string::npos);

  // Engaging again on the completed path: 409 path_complete with the tractor's figures.
  const Reply r = svc.post("/api/v1/engage");
  ASSERT_EQ(r.status, 409) << r.body;
  EXPECT_MEMBERS(body_json(r), R"({"error": {"refusal": "path_complete",
                                             "path": {"body": "tractor"}}})");
  const std::string message = body_json(r)["error"]["message"];
  EXPECT_NE(message.find("activate a path, or drive back onto this one"), std::string::npos)
      << message;
}

TEST(ApiPath, AFieldPatternUploadedAsGeoJsonIsDrivenToItsEnd) {
  // A field engineer's day in the embedded simulation: upload a pattern as GeoJSON (two 15 m
  // passes 3 m apart joined by a bulb turn of 4 m), activate it (the virtual vehicle is brought
  // to its start), engage once the estimator has found the vehicle there, and let it drive to
  // the end: the run ends completed, with no fault, on the line.
  LiveService svc;
  ASSERT_TRUE(svc.wait_engaged()) << svc.status().dump();
  ASSERT_NO_FATAL_FAILURE(svc.ensure_standby());
  control::HeadlandPatternOptions pattern;
  pattern.passes = 2;
  pattern.pass_length_m = 15.0;
  const control::Path path = control::make_headland_pattern(pattern);
  const std::string geojson = trajectory::export_geojson(
      trajectory::sample_path(path, 0.5), false, "two passes", svc.config().runtime.field_origin);
  Reply r = svc.post("/api/v1/trajectories", geojson, "application/geo+json");
  ASSERT_EQ(r.status, 201) << r.body;
  const std::string id = body_json(r)["trajectory"]["id"];
  r = svc.post("/api/v1/trajectories/" + id + "/activate");
  ASSERT_EQ(r.status, 200) << r.body;

  // The estimator restarts on the vehicle's new position and warms up (~1.2 s): engage.
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  do {
    r = svc.post("/api/v1/engage");
    if (r.status == 200) break;
    EXPECT_EQ(r.status, 409) << r.body;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  } while (Clock::now() < deadline);
  ASSERT_EQ(r.status, 200) << r.body << svc.status().dump();
  ASSERT_TRUE(svc.wait_until([](const json& s) { return s["run"].is_object(); }));
  const std::int64_t run_id = svc.status()["run"]["id"];

  // About 50 m at 0.9 m/s; then the hand-back.
  ASSERT_TRUE(
      svc.wait_until([](const json& s) { return s["run"].is_null(); }, std::chrono::seconds(120)))
      << svc.status().dump();
  const json run = expect_standby_and_ended_run(svc, run_id);
  EXPECT_EQ(run["outcome"], "completed") << run.dump();
  const json summary = svc.get_json("/api/v1/runs/" + std::to_string(run_id) + "/summary");
  const json& trailer = summary["errors_m"]["trailer"];
  EXPECT_LT(trailer["straight"]["mean"].get<double>(), 0.03) << summary.dump();
  EXPECT_LT(trailer["curved"]["mean"].get<double>(), 0.06) << summary.dump();
  EXPECT_LT(trailer["curved"]["max"].get<double>(), 0.20) << summary.dump();
  EXPECT_GT(summary["samples"].get<int>(), 400);
}

}  // namespace
}  // namespace hitch::app::api_test

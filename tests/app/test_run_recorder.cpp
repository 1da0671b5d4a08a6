// Runs recorded from runtime telemetry into a real SQLite file: begin on engage, a new run on a
// mode switch, the safe state ends a run with its faults, every sample and event stored, the
// summary in the `hitch sim --json` shape.

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "hitch/db/store.hpp"
#include "run_recorder.hpp"
#include "summary_json.hpp"

namespace hitch::app {
namespace {

runtime::RuntimeEvent state_event(std::uint64_t k, runtime::SupervisorState from,
                                  runtime::SupervisorState to, runtime::Mode mode,
                                  std::uint32_t faults = 0) {
  runtime::RuntimeEvent e;
  e.kind = runtime::EventKind::kStateChanged;
  e.sample_index = k;
  e.time_ns = 1'000'000'000 + static_cast<std::int64_t>(k) * 100'000'000;
  e.from_state = from;
  e.to_state = to;
  e.from_mode = e.to_mode = mode;
  e.faults = faults;
  return e;
}

runtime::SampleTelemetry sample(std::uint64_t k, runtime::Mode mode) {
  runtime::SampleTelemetry t;
  t.index = k;
  t.started_ns = 1'000'000'000 + static_cast<std::int64_t>(k) * 100'000'000;
  t.mode = mode;
  t.state = runtime::SupervisorState::kEngaged;
  t.steering = true;
  t.tractor_error_m = 0.01 * static_cast<double>(k % 7);
  t.trailer_error_m = 0.02;
  t.tractor_on_curve = k % 2 == 0;
  t.estimate << static_cast<double>(k), 2.0, 0.3, 4.0, 5.0, 0.6;
  t.agents.count = 1;
  t.agents.items[0].agent = control::AgentId::kCentralized;
  t.agents.items[0].status = control::SolveStatus::kConverged;
  t.agents.items[0].preparation_s = 25e-6;
  t.agents.items[0].feedback_s = 4e-6;
  t.agents.items[0].overall_s = 29e-6;
  return t;
}

TEST(RunRecorder, RecordsRunsSamplesEventsAndSummaries) {
  const auto dir = std::filesystem::temp_directory_path() / "hitch_run_recorder_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto file = dir / "hitch.db";
  using runtime::Mode;
  using runtime::SupervisorState;
  {
    db::StoreWriter writer(file, db::StoreOptions{});
    RunContext ctx;
    ctx.scenario_or_transport = "inproc wet-grass seed 1";
    RunRecorder rec(writer, ctx);
    // Standby samples are not part of a run.
    rec.on_sample(sample(0, Mode::kCentralized));
    rec.on_event(
        state_event(5, SupervisorState::kStandby, SupervisorState::kEngaged, Mode::kCentralized));
    EXPECT_NE(rec.current_run(), 0);
    for (std::uint64_t k = 5; k <= 20; ++k) rec.on_sample(sample(k, Mode::kCentralized));
    runtime::RuntimeEvent mode_switch;
    mode_switch.kind = runtime::EventKind::kModeChanged;
    mode_switch.sample_index = 21;
    mode_switch.from_mode = Mode::kCentralized;
    mode_switch.to_mode = Mode::kDecentralized;
    mode_switch.time_ns = 1'000'000'000 + 21 * 100'000'000LL;
    rec.on_event(mode_switch);
    for (std::uint64_t k = 21; k <= 30; ++k) rec.on_sample(sample(k, Mode::kDecentralized));
    rec.on_event(state_event(31, SupervisorState::kEngaged, SupervisorState::kSafeState,
                             Mode::kDecentralized, runtime::fault::kTractorGnssStale));
    EXPECT_EQ(rec.current_run(), 0);
    rec.on_sample(sample(31, Mode::kDecentralized));  // safe state: not recorded
    writer.close();
  }
  db::Store store = db::Store::open_read_only(file);
  EXPECT_EQ(store.integrity_check(), "ok");
  const db::RunPage page = store.list_runs(db::RunFilter{});
  ASSERT_EQ(page.total, 2);
  const db::RunInfo* first = nullptr;
  const db::RunInfo* second = nullptr;
  for (const db::RunInfo& r : page.runs)
    (r.start.controller == "centralized" ? first : second) = &r;
  ASSERT_TRUE(first && second);
  EXPECT_EQ(first->start.scenario_or_transport, "inproc wet-grass seed 1");
  EXPECT_EQ(first->sample_count, 16);
  EXPECT_EQ(second->start.controller, "decentralized");
  EXPECT_EQ(second->sample_count, 10);
  ASSERT_TRUE(first->end && second->end);
  EXPECT_EQ(first->end->outcome, db::RunOutcome::kStopped);
  EXPECT_EQ(first->end->reason, "mode switched to decentralized");
  EXPECT_EQ(second->end->outcome, db::RunOutcome::kSafeState);
  EXPECT_EQ(second->end->reason, "safe state: tractor_gnss_stale");

  // Samples: run-local index and time, the mapped fields.
  const std::vector<db::SampleRow> rows = store.samples(first->id, 0.0, 1e9);
  ASSERT_EQ(rows.size(), 16u);
  EXPECT_EQ(rows.front().index, 0);
  EXPECT_DOUBLE_EQ(rows.front().t_s, 0.0);
  EXPECT_NEAR(rows.back().t_s, 1.5, 1e-9);
  EXPECT_DOUBLE_EQ(rows[3].x_t_m, 8.0);
  EXPECT_EQ(rows[3].agent_count, 1);
  EXPECT_DOUBLE_EQ(rows[3].agents[0].preparation_s, 25e-6);

  // The summary is a `hitch sim --json` document of the run.
  const control::RunSummary s = summary_from_json(nlohmann::json::parse(first->end->summary_json));
  EXPECT_EQ(s.controller, "centralized");
  EXPECT_EQ(s.metrics.samples, 16);
  EXPECT_NEAR(s.metrics.errors.trailer_straight.mean_m, 0.02, 1e-12);

  // Events: the mode switch belongs to the first run, the safe state to the second.
  const std::vector<db::EventRow> events = store.events(second->id);
  ASSERT_FALSE(events.empty());
  bool safe = false;
  for (const db::EventRow& e : events) {
    safe |=
        e.kind == "state_changed" && nlohmann::json::parse(e.detail_json).at("to") == "safe_state";
  }
  EXPECT_TRUE(safe);
  std::filesystem::remove_all(dir);
}

TEST(RunRecorder, TheEndOfThePathCompletesARunAndAnOffPathTripNamesItsFigures) {
  const auto dir = std::filesystem::temp_directory_path() / "hitch_run_recorder_path_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto file = dir / "hitch.db";
  using runtime::Mode;
  using runtime::SupervisorState;
  runtime::PathFigures end;
  end.body = runtime::Body::kTractor;
  end.s_m = 236.62;
  end.remaining_m = 0.04;
  runtime::PathFigures off;
  off.body = runtime::Body::kTrailer;
  off.cross_track_m = 1.034;
  off.heading_error_rad = 0.2;
  off.duration_s = 0.5;
  off.max_cross_track_m = 1.0;
  off.max_heading_rad = control::deg_to_rad(45.0);
  {
    db::StoreWriter writer(file, db::StoreOptions{});
    RunRecorder rec(writer, RunContext{});
    // Run 1 ends at the end of the path: the loop's path_complete event, then the state change.
    rec.on_event(
        state_event(1, SupervisorState::kStandby, SupervisorState::kEngaged, Mode::kCentralized));
    runtime::SampleTelemetry t = sample(2, Mode::kCentralized);
    t.path_progress = {236.5, 0.12, 0.13};
    rec.on_sample(t);
    runtime::RuntimeEvent complete;
    complete.kind = runtime::EventKind::kPathComplete;
    complete.sample_index = 3;
    complete.time_ns = 1'300'000'000;
    complete.figures = end;
    rec.on_event(complete);
    runtime::RuntimeEvent handed_back =
        state_event(3, SupervisorState::kEngaged, SupervisorState::kStandby, Mode::kCentralized);
    handed_back.path_complete = true;
    handed_back.figures = end;
    rec.on_event(handed_back);
    EXPECT_EQ(rec.current_run(), 0);
    // Run 2 ends off the path.
    rec.on_event(
        state_event(10, SupervisorState::kStandby, SupervisorState::kEngaged, Mode::kCentralized));
    rec.on_sample(sample(11, Mode::kCentralized));
    runtime::RuntimeEvent tripped =
        state_event(12, SupervisorState::kEngaged, SupervisorState::kSafeState, Mode::kCentralized,
                    runtime::fault::kOffPath);
    tripped.figures = off;
    rec.on_event(tripped);
    writer.close();
  }
  db::Store store = db::Store::open_read_only(file);
  const db::RunPage page = store.list_runs(db::RunFilter{});
  ASSERT_EQ(page.total, 2);
  const db::RunInfo& completed = page.runs[1];  // newest first
  const db::RunInfo& off_path = page.runs[0];
  ASSERT_TRUE(completed.end && off_path.end);
  EXPECT_EQ(completed.end->outcome, db::RunOutcome::kCompleted);
  EXPECT_EQ(completed.end->reason,
            "path complete: the tractor reached the end of the path at 236.6 m (0.04 m left)");
  EXPECT_EQ(off_path.end->outcome, db::RunOutcome::kSafeState);
  EXPECT_EQ(off_path.end->reason,
            "safe state: off_path (trailer 1.03 m from the path (limit 1.00 m), heading error "
            "11.5 deg (limit 45 deg), for 0.50 s)");
  // The progress columns of the sample, and the figures in the events' details.
  const std::vector<db::SampleRow> rows = store.samples(completed.id, 0.0, 1e9);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].path_done_m, 236.5);
  EXPECT_EQ(rows[0].path_remaining_m, 0.12);
  EXPECT_EQ(rows[0].time_to_go_s, 0.13);
  bool saw_complete = false, saw_reason = false;
  for (const db::EventRow& e : store.events(completed.id)) {
    const nlohmann::json d = nlohmann::json::parse(e.detail_json);
    if (e.kind == "path_complete") {
      saw_complete = true;
      EXPECT_EQ(d.at("path").at("body"), "tractor");
      EXPECT_DOUBLE_EQ(d.at("path").at("remaining_m").get<double>(), 0.04);
    }
    if (e.kind == "state_changed" && d.at("to") == "standby") {
      saw_reason = d.at("reason") == "path_complete";
    }
  }
  EXPECT_TRUE(saw_complete);
  EXPECT_TRUE(saw_reason);
  bool saw_figures = false;
  for (const db::EventRow& e : store.events(off_path.id)) {
    const nlohmann::json d = nlohmann::json::parse(e.detail_json);
    if (e.kind == "state_changed" && d.at("to") == "safe_state") {
      saw_figures = true;
      EXPECT_EQ(d.at("off_path").at("body"), "trailer");
      EXPECT_DOUBLE_EQ(d.at("off_path").at("duration_s").get<double>(), 0.5);
      EXPECT_NEAR(d.at("off_path").at("heading_error_deg").get<double>(), 11.459, 1e-3);
    }
  }
  EXPECT_TRUE(saw_figures);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace hitch::app

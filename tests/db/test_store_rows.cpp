// Round trips of runs, samples and events; run listing filters and pages; time ranges and
// decimation; the abort recovery at open.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "db/store_test_support.hpp"
#include "hitch/db/store.hpp"

namespace hitch::db {
namespace {

using testing::make_sample;
using testing::make_start;
using testing::TempDir;

StoreErrorKind error_kind(const std::function<void()>& f) {
  try {
    f();
  } catch (const StoreError& e) {
    return e.kind();
  }
  ADD_FAILURE() << "no StoreError";
  return StoreErrorKind::kMisuse;
}

TEST(StoreRuns, BeginEndAndGetRoundTripEveryField) {
  TempDir dir;
  Store store = Store::open(dir / "s.sqlite");
  const RunStart start = make_start("centralized", 1'700'000'123'456, "traj-42");
  const std::int64_t id = store.begin_run(start);
  EXPECT_GT(id, 0);
  std::optional<RunInfo> run = store.get_run(id);
  ASSERT_TRUE(run);
  EXPECT_EQ(run->state, RunState::kRunning);
  EXPECT_FALSE(run->end);
  EXPECT_EQ(run->start.controller, start.controller);
  EXPECT_EQ(run->start.trajectory_id, start.trajectory_id);
  EXPECT_EQ(run->start.scenario_or_transport, start.scenario_or_transport);
  EXPECT_EQ(run->start.started_unix_ms, start.started_unix_ms);
  EXPECT_EQ(run->start.config_json, start.config_json);
  EXPECT_EQ(run->sample_count, 0);
  EXPECT_FALSE(run->first_sample_t_s);

  const RunEnd end{1'700'000'999'000, RunOutcome::kSafeState, "faults: tractor_gnss_stale",
                   R"({"tractor":{"rms_m":0.05}})"};
  store.end_run(id, end);
  run = store.get_run(id);
  EXPECT_EQ(run->state, RunState::kEnded);
  ASSERT_TRUE(run->end);
  EXPECT_EQ(run->end->ended_unix_ms, end.ended_unix_ms);
  EXPECT_EQ(run->end->outcome, RunOutcome::kSafeState);
  EXPECT_EQ(run->end->reason, end.reason);
  EXPECT_EQ(run->end->summary_json, end.summary_json);

  EXPECT_EQ(error_kind([&] { store.end_run(id, end); }), StoreErrorKind::kNotFound) << "ended";
  EXPECT_EQ(error_kind([&] { store.end_run(999, end); }), StoreErrorKind::kNotFound);
  EXPECT_FALSE(store.get_run(999));
  for (RunOutcome o : {RunOutcome::kCompleted, RunOutcome::kStopped, RunOutcome::kAborted,
                       RunOutcome::kSafeState}) {
    const std::int64_t r = store.begin_run(start);
    store.end_run(r, RunEnd{1, o, "", "{}"});
    EXPECT_EQ(store.get_run(r)->end->outcome, o);
  }
}

TEST(StoreRuns, ExplicitIdsAreKeptAndATakenOneIsAConstraintError) {
  TempDir dir;
  Store store = Store::open(dir / "s.sqlite");
  EXPECT_EQ(store.max_run_id(), 0);
  EXPECT_EQ(store.begin_run(make_start(), 40), 40);
  EXPECT_EQ(store.begin_run(make_start()), 41);
  EXPECT_EQ(store.max_run_id(), 41);
  EXPECT_EQ(error_kind([&] { store.begin_run(make_start(), 40); }), StoreErrorKind::kConstraint);
}

TEST(StoreRuns, ListFiltersByTimeControllerAndTrajectoryNewestFirst) {
  TempDir dir;
  Store store = Store::open(dir / "s.sqlite");
  const char* controllers[] = {"centralized", "decentralized", "distributed"};
  for (int i = 0; i < 30; ++i) {  // started at 1000 + 10 i ms
    store.begin_run(make_start(controllers[i % 3], 1000 + 10 * i, i % 2 ? "traj-1" : "traj-2"));
  }
  RunFilter f;
  EXPECT_EQ(store.list_runs(f).total, 30);
  EXPECT_EQ(store.list_runs(f).runs.front().start.started_unix_ms, 1290) << "newest first";

  f.from_unix_ms = 1100;  // i >= 10
  f.to_unix_ms = 1200;    // i < 20
  RunPage p = store.list_runs(f);
  EXPECT_EQ(p.total, 10);
  ASSERT_EQ(p.runs.size(), 10u);
  EXPECT_EQ(p.runs.front().start.started_unix_ms, 1190);
  EXPECT_EQ(p.runs.back().start.started_unix_ms, 1100);
  EXPECT_FALSE(p.next_offset);

  f.controller = "distributed";  // i % 3 == 2 within 10..19: 11, 14, 17
  p = store.list_runs(f);
  ASSERT_EQ(p.total, 3);
  EXPECT_EQ(p.runs[0].start.started_unix_ms, 1170);
  f.trajectory_id = "traj-1";  // and odd: 11, 17
  p = store.list_runs(f);
  ASSERT_EQ(p.total, 2);
  for (const RunInfo& r : p.runs) {
    EXPECT_EQ(r.start.controller, "distributed");
    EXPECT_EQ(r.start.trajectory_id, "traj-1");
  }
  f = {};
  f.trajectory_id = "traj-3";
  EXPECT_EQ(store.list_runs(f).total, 0);
  EXPECT_TRUE(store.list_runs(f).runs.empty());
}

TEST(StoreRuns, PagesCoverEveryRunOnceAndTheLimitIsBounded) {
  TempDir dir;
  Store store = Store::open(dir / "s.sqlite");
  for (int i = 0; i < 25; ++i) store.begin_run(make_start("distributed", 5000 + (i % 5)));
  RunFilter f;
  f.limit = 10;
  std::vector<std::int64_t> seen;
  std::optional<std::int64_t> offset = 0;
  int pages = 0;
  while (offset) {
    f.offset = *offset;
    const RunPage p = store.list_runs(f);
    EXPECT_EQ(p.total, 25);
    for (const RunInfo& r : p.runs) seen.push_back(r.id);
    offset = p.next_offset;
    ++pages;
  }
  EXPECT_EQ(pages, 3);
  ASSERT_EQ(seen.size(), 25u);
  EXPECT_EQ(std::set<std::int64_t>(seen.begin(), seen.end()).size(), 25u) << "no repeats";
  // Same start times: newest first, then the larger id first.
  for (std::size_t i = 1; i < seen.size(); ++i) {
    const RunInfo a = *store.get_run(seen[i - 1]);
    const RunInfo b = *store.get_run(seen[i]);
    EXPECT_TRUE(a.start.started_unix_ms > b.start.started_unix_ms ||
                (a.start.started_unix_ms == b.start.started_unix_ms && a.id > b.id));
  }
  f.offset = 25;
  EXPECT_TRUE(store.list_runs(f).runs.empty());
  f.limit = 0;
  EXPECT_THROW((void)store.list_runs(f), std::invalid_argument);
  f.limit = kMaxRunPageSize + 1;
  EXPECT_THROW((void)store.list_runs(f), std::invalid_argument);
  f.limit = kMaxRunPageSize;
  f.offset = -1;
  EXPECT_THROW((void)store.list_runs(f), std::invalid_argument);
}

TEST(StoreSamples, EveryFieldRoundTripsIncludingNonFiniteValuesAndAbsentParts) {
  TempDir dir;
  Store store = Store::open(dir / "s.sqlite");
  const std::int64_t run = store.begin_run(make_start());
  std::vector<SampleRow> rows;
  for (int i = 0; i < 5; ++i) rows.push_back(make_sample(run, i));
  const double inf = std::numeric_limits<double>::infinity();
  rows[1].lateness_s = inf;
  rows[1].gnss_to_command_s = -inf;
  rows[1].tractor_error_m = std::numeric_limits<double>::quiet_NaN();
  rows[1].mu = std::numeric_limits<double>::denorm_min();
  rows[1].kappa = std::numeric_limits<double>::max();
  rows[1].faults = 0xFFFFFFFFu;
  rows[1].wall_unix_ns = std::numeric_limits<std::int64_t>::max();
  rows[1].x_t_m = -0.0;  // packed fields keep the sign of zero ...
  rows[1].psi_i_rad = std::numeric_limits<double>::signaling_NaN();
  rows[1].trailer_error_m = -0.0;  // ... SQLite's REAL columns do not (documented)
  rows[2].has_truth = false;       // a vehicle run: no true poses
  rows[2].true_x_t_m = rows[2].true_y_t_m = rows[2].true_x_i_m = rows[2].true_y_i_m = 0.0;
  rows[3].agent_count = 1;  // one agent (centralized)
  rows[3].agents[1] = {};
  rows[4].agent_count = 0;  // not engaged: no solve
  rows[4].agents[0] = rows[4].agents[1] = {};
  store.append_samples(rows);

  const std::vector<SampleRow> back = store.samples(run, -inf, inf);
  ASSERT_EQ(back.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) testing::expect_same_sample(back[i], rows[i]);
  EXPECT_TRUE(std::isnan(back[1].tractor_error_m));
  EXPECT_TRUE(std::signbit(back[1].x_t_m));
  EXPECT_FALSE(std::signbit(back[1].trailer_error_m)) << "-0.0 -> +0.0 in a REAL column";

  const RunInfo info = *store.get_run(run);
  EXPECT_EQ(info.sample_count, 5);
  EXPECT_EQ(info.first_sample_t_s, 0.0);
  EXPECT_EQ(info.last_sample_t_s, rows[4].t_s);
  EXPECT_EQ(info.last_sample_wall_unix_ns, std::numeric_limits<std::int64_t>::max());
}

TEST(StoreSamples, TimeRangeAndDecimationSelectExactlyTheMatchingIndices) {
  TempDir dir;
  Store store = Store::open(dir / "s.sqlite");
  const std::int64_t run = store.begin_run(make_start());
  const std::int64_t other = store.begin_run(make_start());
  std::vector<SampleRow> rows;
  for (int i = 0; i < 3000; ++i) rows.push_back(make_sample(run, i));
  for (std::size_t k = 0; k < rows.size(); k += 500)
    store.append_samples(std::span(rows).subspan(k, 500));
  store.append_samples(std::vector<SampleRow>{make_sample(other, 0), make_sample(other, 1)});
  EXPECT_EQ(store.get_run(run)->sample_count, 3000);

  struct Case {
    double from_s, to_s;
    std::int64_t every, limit;
  };
  for (const Case c : {Case{0.0, 1e9, 1, 1'000'000}, Case{10.0, 20.0, 1, 1'000'000},
                       Case{10.05, 19.95, 7, 1'000'000}, Case{0.0, 299.9, 10, 1'000'000},
                       Case{123.4, 250.0, 25, 3}, Case{50.0, 40.0, 1, 10}}) {
    std::vector<std::int64_t> expected;  // the same doubles, filtered here
    for (const SampleRow& r : rows) {
      if (r.t_s >= c.from_s && r.t_s <= c.to_s && r.index % c.every == 0 &&
          static_cast<std::int64_t>(expected.size()) < c.limit) {
        expected.push_back(r.index);
      }
    }
    const std::vector<SampleRow> got = store.samples(run, c.from_s, c.to_s, c.every, c.limit);
    std::vector<std::int64_t> indices;
    for (const SampleRow& r : got) {
      EXPECT_EQ(r.run_id, run);
      indices.push_back(r.index);
    }
    EXPECT_EQ(indices, expected) << c.from_s << ".." << c.to_s << " every " << c.every;
  }
  EXPECT_EQ(store.samples(run, 0.0, 1e9, 10).size(), 300u);
  EXPECT_EQ(store.samples(other, 0.0, 1e9).size(), 2u);
  EXPECT_TRUE(store.samples(999, 0.0, 1e9).empty());
  EXPECT_THROW((void)store.samples(run, 0.0, 1.0, 0), std::invalid_argument);
  EXPECT_THROW((void)store.samples(run, 0.0, 1.0, 1, 0), std::invalid_argument);
}

TEST(StoreSamples, ABatchWithARefusedRowIsRolledBackWhole) {
  TempDir dir;
  Store store = Store::open(dir / "s.sqlite");
  const std::int64_t run = store.begin_run(make_start());
  store.append_samples(std::vector<SampleRow>{make_sample(run, 0), make_sample(run, 1)});
  const std::vector<SampleRow> repeated = {make_sample(run, 2), make_sample(run, 1)};
  EXPECT_EQ(error_kind([&] { store.append_samples(repeated); }), StoreErrorKind::kConstraint);
  const std::vector<SampleRow> orphan = {make_sample(run, 3), make_sample(12345, 0)};
  EXPECT_EQ(error_kind([&] { store.append_samples(orphan); }), StoreErrorKind::kConstraint);
  EXPECT_EQ(store.samples(run, 0.0, 1e9).size(), 2u);
  EXPECT_EQ(store.get_run(run)->sample_count, 2);
  store.append_samples(std::vector<SampleRow>{make_sample(run, 2)});  // the store carries on
  EXPECT_EQ(store.get_run(run)->sample_count, 3);
  EXPECT_EQ(store.integrity_check(), "ok");
}

// StoreOptions::max_page_count (a quota, and the tests' full disk): SQLite refuses to grow the
// file with SQLITE_FULL; the transaction is rolled back whole and the file stays sound.
TEST(StoreSamples, AFullQuotaIsReportedAsFullAndLeavesTheFileSound) {
  TempDir dir;
  const auto file = dir / "s.sqlite";
  { (void)Store::open(file); }
  StoreOptions o;
  o.max_page_count = 1;  // below the current size: raised to it
  Store store = Store::open(file, o);
  EXPECT_GT(store.pragmas().max_page_count, 1);
  const std::int64_t run = store.begin_run(make_start());
  std::vector<SampleRow> rows;
  for (int i = 0; i < 2000; ++i) rows.push_back(make_sample(run, i));
  EXPECT_EQ(error_kind([&] { store.append_samples(rows); }), StoreErrorKind::kFull);
  EXPECT_EQ(store.get_run(run)->sample_count, 0);
  EXPECT_EQ(store.integrity_check(), "ok");
  store.set_max_page_count(0);
  store.append_samples(rows);
  EXPECT_EQ(store.get_run(run)->sample_count, 2000);
}

TEST(StoreEvents, RoundTripInOrderWithAndWithoutARun) {
  TempDir dir;
  Store store = Store::open(dir / "s.sqlite");
  const std::int64_t run = store.begin_run(make_start());
  const std::vector<EventRow> events = {
      {run, 1'700'000'000'000'000'001, 12, "mode_changed", R"({"from":"off","to":"distributed"})"},
      {0, 1'700'000'000'000'000'002, 13, "request_refused", R"({"refusal":"fault_active"})"},
      {run, 1'700'000'000'000'000'003, 14, "fault_raised", R"({"faults":["tractor_gnss_stale"]})"},
  };
  store.append_events(events);
  const std::vector<EventRow> in_run = store.events(run);
  ASSERT_EQ(in_run.size(), 2u);
  for (const auto& [got, want] : {std::pair{in_run[0], events[0]}, {in_run[1], events[2]}}) {
    EXPECT_EQ(got.run_id, want.run_id);
    EXPECT_EQ(got.wall_unix_ns, want.wall_unix_ns);
    EXPECT_EQ(got.sample_index, want.sample_index);
    EXPECT_EQ(got.kind, want.kind);
    EXPECT_EQ(got.detail_json, want.detail_json);
  }
  const std::vector<EventRow> outside = store.events(0);
  ASSERT_EQ(outside.size(), 1u);
  EXPECT_EQ(outside[0].run_id, 0);
  EXPECT_EQ(outside[0].kind, "request_refused");
  EXPECT_EQ(store.events(run, 1).size(), 1u);
  EXPECT_THROW((void)store.events(run, 0), std::invalid_argument);
  EXPECT_EQ(error_kind([&] {
              store.append_events(std::vector<EventRow>{{77, 1, 1, "x", "{}"}});
            }),
            StoreErrorKind::kConstraint);
}

// What a killed process leaves: runs still "running". The next open marks them aborted at their
// last committed sample; a second read-write Store on a file in use must not do that.
TEST(StoreRuns, RunsLeftRunningAreMarkedAbortedByTheNextFirstOpen) {
  TempDir dir;
  const auto file = dir / "s.sqlite";
  std::int64_t with_samples = 0, without = 0, ended = 0;
  {
    Store store = Store::open(file);
    ended = store.begin_run(make_start());
    store.end_run(ended, RunEnd{5, RunOutcome::kCompleted, "", "{}"});
    with_samples = store.begin_run(make_start());
    std::vector<SampleRow> rows;
    for (int i = 0; i < 10; ++i) rows.push_back(make_sample(with_samples, i));
    store.append_samples(rows);
    without = store.begin_run(make_start("centralized", 1'600'000'000'000));
    Store second = Store::open(file);  // while the first is open: nothing is aborted
    EXPECT_TRUE(second.runs_aborted_at_open().empty());
    EXPECT_EQ(second.get_run(with_samples)->state, RunState::kRunning);
  }  // no end_run: as if killed
  Store store = Store::open(file);
  EXPECT_EQ(store.runs_aborted_at_open(), (std::vector<std::int64_t>{with_samples, without}));
  const RunInfo a = *store.get_run(with_samples);
  EXPECT_EQ(a.state, RunState::kAborted);
  ASSERT_TRUE(a.end);
  EXPECT_EQ(a.end->outcome, RunOutcome::kAborted);
  EXPECT_EQ(a.end->ended_unix_ms, make_sample(with_samples, 9).wall_unix_ns / 1'000'000);
  EXPECT_NE(a.end->reason.find("without ending the run"), std::string::npos);
  EXPECT_EQ(a.sample_count, 10);
  EXPECT_EQ(store.get_run(without)->end->ended_unix_ms, 1'600'000'000'000) << "its start";
  EXPECT_EQ(store.get_run(ended)->state, RunState::kEnded);
  EXPECT_TRUE(Store::open_read_only(file).runs_aborted_at_open().empty());
}

}  // namespace
}  // namespace hitch::db

// The writer thread: batches, run bookkeeping, overflow, full disk (max_page_count), a reader
// on its own connection while the writer commits.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "db/store_test_support.hpp"
#include "hitch/db/store.hpp"
#include "hitch/db/store_writer.hpp"

namespace hitch::db {
namespace {

using namespace std::chrono_literals;
using testing::make_sample;
using testing::make_start;
using testing::TempDir;
using testing::wait_until;

StoreOptions fast_options() {
  StoreOptions o;
  o.batch_interval_ms = 20;
  o.retry_interval_ms = 100;
  return o;
}

TEST(StoreWriter, WritesRunsSamplesAndEventsInBatches) {
  TempDir dir;
  const auto file = dir / "s.sqlite";
  std::int64_t id = 0;
  {
    StoreWriter writer(file, fast_options());
    EXPECT_TRUE(writer.runs_aborted_at_open().empty());
    EXPECT_FALSE(writer.submit(make_sample(0, 0))) << "no run yet";
    EXPECT_TRUE(writer.submit(EventRow{0, 1, 0, "started", "{}"})) << "outside runs";
    id = writer.begin_run(make_start());
    EXPECT_EQ(id, 1);
    EXPECT_EQ(writer.stats().current_run_id, id);
    for (int i = 0; i < 1000; ++i) {
      ASSERT_TRUE(writer.submit(make_sample(999, i))) << "run_id is the writer's";
      if (i % 100 == 0) writer.submit(EventRow{0, 2 + i, i, "mode_changed", "{}"});
    }
    EXPECT_TRUE(writer.flush());
    const WriterStats s = writer.stats();
    EXPECT_EQ(s.samples_written, 1000u);
    EXPECT_EQ(s.events_written, 11u);
    EXPECT_EQ(s.samples_ignored, 1u);
    EXPECT_EQ(s.dropped(), 0u);
    EXPECT_GE(s.batches, 1u);
    EXPECT_FALSE(s.degraded);
    EXPECT_EQ(s.queued, 0u);
    EXPECT_TRUE(writer.end_run(RunEnd{123, RunOutcome::kCompleted, "done", R"({"ok":true})"}));
    EXPECT_FALSE(writer.end_run(RunEnd{})) << "no run open";
    EXPECT_EQ(writer.stats().current_run_id, 0);
  }
  Store store = Store::open_read_only(file);
  const RunInfo run = *store.get_run(id);
  EXPECT_EQ(run.state, RunState::kEnded);
  EXPECT_EQ(run.end->summary_json, R"({"ok":true})");
  EXPECT_EQ(run.sample_count, 1000);
  const std::vector<SampleRow> rows = store.samples(id, 0.0, 1e9);
  ASSERT_EQ(rows.size(), 1000u);
  SampleRow expected = make_sample(id, 517);
  testing::expect_same_sample(rows[517], expected);
  EXPECT_EQ(store.events(id).size(), 10u);
  EXPECT_EQ(store.events(0).size(), 1u);
}

TEST(StoreWriter, CloseEndsAForgottenRunAndANewRunSupersedesAnOpenOne) {
  TempDir dir;
  const auto file = dir / "s.sqlite";
  std::int64_t first = 0, second = 0;
  {
    StoreWriter writer(file, fast_options());
    first = writer.begin_run(make_start());
    writer.submit(make_sample(0, 0));
    second = writer.begin_run(make_start());
    writer.submit(make_sample(0, 0));
    writer.submit(make_sample(0, 1));
  }  // destructor: close()
  Store store = Store::open(file);
  EXPECT_TRUE(store.runs_aborted_at_open().empty());
  const RunInfo a = *store.get_run(first);
  EXPECT_EQ(a.end->outcome, RunOutcome::kStopped);
  EXPECT_EQ(a.end->reason, "superseded by run " + std::to_string(second));
  EXPECT_EQ(a.sample_count, 1);
  const RunInfo b = *store.get_run(second);
  EXPECT_EQ(b.end->outcome, RunOutcome::kStopped);
  EXPECT_EQ(b.end->reason, "writer closed without end_run");
  EXPECT_EQ(b.sample_count, 2);
  StoreWriter again(file, fast_options());
  EXPECT_EQ(again.begin_run(make_start()), second + 1) << "ids continue after the file's";
}

TEST(StoreWriter, AFullQueueDropsAndCountsWithoutBlocking) {
  TempDir dir;
  StoreOptions o;
  o.queue_capacity = 100;
  o.batch_max = 1000;           // never reached: the writer sleeps ...
  o.batch_interval_ms = 60000;  // ... until flushed
  StoreWriter writer(dir / "s.sqlite", o);
  writer.begin_run(make_start());
  ASSERT_TRUE(writer.flush());  // the begin is written: the writer sleeps from here on
  int accepted = 0;
  for (int i = 0; i < 150; ++i) accepted += writer.submit(make_sample(0, i));
  EXPECT_EQ(accepted, 100);
  EXPECT_FALSE(writer.submit(EventRow{0, 1, 1, "x", "{}"}));
  WriterStats s = writer.stats();
  EXPECT_EQ(s.queued, 100u);
  EXPECT_EQ(s.samples_dropped, 50u);
  EXPECT_EQ(s.events_dropped, 1u);
  EXPECT_TRUE(writer.flush()) << "the rows it accepted are written";
  s = writer.stats();
  EXPECT_EQ(s.samples_written, 100u);
  EXPECT_TRUE(writer.submit(make_sample(0, 150)));
  EXPECT_TRUE(writer.flush());
}

TEST(StoreWriter, ABatchIsCommittedWhenBatchMaxRowsWait) {
  TempDir dir;
  StoreOptions o;
  o.batch_max = 50;
  o.batch_interval_ms = 60000;
  StoreWriter writer(dir / "s.sqlite", o);
  writer.begin_run(make_start());
  ASSERT_TRUE(writer.flush());
  for (int i = 0; i < 50; ++i) writer.submit(make_sample(0, i));
  EXPECT_TRUE(wait_until([&] { return writer.stats().samples_written == 50; }))
      << "without waiting for the 60 s period";
  EXPECT_EQ(writer.stats().batches, 1u);
}

// SQLite reports SQLITE_FULL when the file would grow beyond max_page_count, as on a full
// disk. The writer degrades: it drops and counts, the producer goes on at full speed, the file
// stays sound; once there is room again the next retry succeeds and it recovers.
TEST(StoreWriterFullDisk, DegradesDropsAndRecoversWithoutBlockingTheProducer) {
  TempDir dir;
  const auto file = dir / "s.sqlite";
  StoreWriter writer(file, fast_options());
  const std::int64_t run = writer.begin_run(make_start());
  std::chrono::nanoseconds slowest{0};
  int i = 0;
  auto produce = [&](int n) {
    for (int k = 0; k < n; ++k, ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      writer.submit(make_sample(0, i));
      slowest = std::max(slowest, std::chrono::steady_clock::now() - t0);
    }
  };
  produce(100);
  ASSERT_TRUE(writer.flush());
  writer.set_max_page_count(1);  // raised to the current size: the file cannot grow any more
  while (!writer.stats().degraded && i < 200'000) {
    produce(50);
    std::this_thread::sleep_for(2ms);
  }
  ASSERT_TRUE(writer.stats().degraded) << "the quota was never reached";
  produce(2000);  // while degraded
  EXPECT_FALSE(writer.flush(5s)) << "waits until they are handled: dropped";
  WriterStats s = writer.stats();
  EXPECT_TRUE(s.degraded);
  EXPECT_EQ(s.degraded_episodes, 1u);
  EXPECT_GE(s.samples_written, 100u);
  EXPECT_GE(s.samples_dropped, 2000u);
  EXPECT_EQ(s.samples_written + s.samples_dropped, static_cast<std::uint64_t>(i));
  EXPECT_NE(s.last_error.find("full"), std::string::npos) << s.last_error;
  // A generous bound: submit() never waits for the disk or the 100 ms retry period.
  EXPECT_LT(slowest, 50ms);
  {
    Store reader = Store::open_read_only(file);
    EXPECT_EQ(reader.integrity_check(), "ok");
    EXPECT_EQ(reader.get_run(run)->sample_count, static_cast<std::int64_t>(s.samples_written));
  }

  writer.set_max_page_count(0);  // room again: the next retry with rows to write succeeds
  ASSERT_TRUE(wait_until([&] {
    produce(10);
    return !writer.stats().degraded;
  }));
  EXPECT_TRUE(writer.flush());
  const std::uint64_t before = writer.stats().samples_written;
  produce(500);
  EXPECT_TRUE(writer.flush());
  const WriterStats after = writer.stats();
  EXPECT_EQ(after.samples_written, before + 500);
  EXPECT_EQ(after.samples_written + after.samples_dropped, static_cast<std::uint64_t>(i));
  EXPECT_EQ(after.degraded_episodes, 1u);
  writer.end_run(RunEnd{1, RunOutcome::kCompleted, "", "{}"});
  writer.close();
  Store store = Store::open(file);
  EXPECT_EQ(store.integrity_check(), "ok");
  EXPECT_EQ(store.get_run(run)->state, RunState::kEnded);
  EXPECT_EQ(store.get_run(run)->sample_count, static_cast<std::int64_t>(after.samples_written));
}

// Runs begun and ended while the disk is full are kept in memory and written on recovery.
TEST(StoreWriterFullDisk, RunsBegunAndEndedWhileDegradedAreWrittenOnRecovery) {
  TempDir dir;
  const auto file = dir / "s.sqlite";
  StoreWriter writer(file, fast_options());
  writer.begin_run(make_start());
  ASSERT_TRUE(writer.flush());
  writer.set_max_page_count(1);
  for (int i = 0; !writer.stats().degraded && i < 100'000; ++i) {
    writer.submit(make_sample(0, i));
    if (i % 50 == 0) std::this_thread::sleep_for(2ms);
  }
  ASSERT_TRUE(writer.stats().degraded);
  // Fill the runs table's page too, so that even a run insert fails.
  std::vector<std::int64_t> ids;
  for (int k = 0; k < 40; ++k) {
    ids.push_back(writer.begin_run(make_start("centralized", 1000 + k, std::string(200, 'x'))));
    writer.submit(make_sample(0, 0));
  }
  writer.end_run(RunEnd{2000, RunOutcome::kSafeState, "bus off", "{}"});
  EXPECT_FALSE(writer.flush(5s));
  EXPECT_TRUE(writer.stats().degraded);
  writer.set_max_page_count(0);
  ASSERT_TRUE(wait_until([&] { return !writer.stats().degraded; }));
  writer.close();
  Store store = Store::open(file);
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const std::optional<RunInfo> r = store.get_run(ids[k]);
    ASSERT_TRUE(r) << "run " << ids[k] << " was kept in memory";
    ASSERT_TRUE(r->end);
    EXPECT_EQ(r->end->outcome, k + 1 < ids.size() ? RunOutcome::kStopped : RunOutcome::kSafeState);
  }
  EXPECT_EQ(store.integrity_check(), "ok");
}

// WAL: a reader on its own connection sees committed batches while the writer goes on, and is
// never refused (no SQLITE_BUSY): counts only grow and match the writer's at the end.
TEST(StoreConcurrency, AReadConnectionQueriesWhileTheWriterCommits) {
  TempDir dir;
  const auto file = dir / "s.sqlite";
  StoreWriter writer(file, fast_options());
  const std::int64_t run = writer.begin_run(make_start());
  ASSERT_TRUE(writer.flush());
  std::atomic<bool> done{false};
  std::thread producer([&] {
    for (int i = 0; i < 20'000; ++i) {
      while (!writer.submit(make_sample(0, i))) std::this_thread::sleep_for(1ms);
      if (i % 200 == 0) std::this_thread::sleep_for(1ms);
    }
    writer.flush();
    done = true;
  });
  Store reader = Store::open_read_only(file);
  std::int64_t last = 0;
  int queries = 0, growth = 0;
  while (!done) {
    const std::int64_t count = reader.get_run(run)->sample_count;
    const auto rows = reader.samples(run, 0.0, 1e9, 10);
    EXPECT_GE(count, last);
    EXPECT_GE(static_cast<std::int64_t>(rows.size()), last / 10) << "counter and rows agree";
    growth += count > last;
    last = count;
    ++queries;
  }
  producer.join();
  EXPECT_EQ(reader.get_run(run)->sample_count, 20'000);
  EXPECT_EQ(reader.samples(run, 0.0, 1e9).size(), 20'000u);
  EXPECT_GT(growth, 1) << queries << " queries saw the run grow";
}

}  // namespace
}  // namespace hitch::db

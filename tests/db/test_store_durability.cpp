// The synchronous choice, observed through a counting VFS: sample batches commit without an
// fsync (WAL + synchronous=NORMAL), a run's start and end (and trajectory changes) commit with
// one (synchronous=FULL for that transaction), and the connection is back to NORMAL after.

#include <gtest/gtest.h>

#include "db/counting_vfs.hpp"
#include "db/store_test_support.hpp"
#include "hitch/db/store.hpp"
#include "hitch/db/store_writer.hpp"

namespace hitch::db {
namespace {

using testing::CountingVfs;
using testing::make_sample;
using testing::make_start;

TEST(StoreDurability, RunStartAndEndAreFsyncedSampleBatchesAreNot) {
  testing::TempDir dir;
  std::atomic<int>& syncs = CountingVfs::syncs();
  StoreOptions o;
  o.vfs = CountingVfs::kName;
  Store store = Store::open(dir / "s.sqlite", o);
  EXPECT_GT(syncs.load(), 0) << "the migration is committed durably";

  syncs = 0;
  const std::int64_t run = store.begin_run(make_start());
  EXPECT_GE(syncs.load(), 1) << "begin_run";
  EXPECT_EQ(store.pragmas().synchronous, 1);

  syncs = 0;
  for (int batch = 0; batch < 5; ++batch) {
    std::vector<SampleRow> rows;
    for (int i = 0; i < 20; ++i) rows.push_back(make_sample(run, batch * 20 + i));
    store.append_samples(rows);
  }
  store.append_events(std::vector<EventRow>{{run, 1, 1, "fault_raised", "{}"}});
  EXPECT_EQ(syncs.load(), 0) << "batches: no fsync (NORMAL; the WAL is synced at checkpoints)";

  syncs = 0;
  store.end_run(run, RunEnd{1, RunOutcome::kCompleted, "", "{}"});
  EXPECT_GE(syncs.load(), 1) << "end_run: the WAL is fsynced, and with it every batch before";
  EXPECT_EQ(store.pragmas().synchronous, 1) << "back to NORMAL";

  syncs = 0;
  store.put_trajectory("field", "json", "{}");
  EXPECT_GE(syncs.load(), 1);
  syncs = 0;
  try {
    store.end_run(run, RunEnd{});  // refused: rolled back, and NORMAL again
  } catch (const StoreError&) {
  }
  EXPECT_EQ(store.pragmas().synchronous, 1);
}

TEST(StoreDurability, TheWriterFsyncsOnlyForRunStartAndEnd) {
  testing::TempDir dir;
  std::atomic<int>& syncs = CountingVfs::syncs();
  StoreOptions o;
  o.vfs = CountingVfs::kName;
  o.batch_interval_ms = 10;
  StoreWriter writer(dir / "s.sqlite", o);
  writer.begin_run(make_start());
  ASSERT_TRUE(writer.flush());
  syncs = 0;
  for (int i = 0; i < 500; ++i) {
    writer.submit(make_sample(0, i));
    if (i % 100 == 99) {
      ASSERT_TRUE(writer.flush());
    }
  }
  EXPECT_GE(writer.stats().batches, 5u);
  EXPECT_EQ(syncs.load(), 0);
  writer.end_run(RunEnd{1, RunOutcome::kCompleted, "", "{}"});
  ASSERT_TRUE(writer.flush());
  EXPECT_GE(syncs.load(), 1);
}

}  // namespace
}  // namespace hitch::db

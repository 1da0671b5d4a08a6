// kill -9 while a StoreWriter commits batches (store_writer_child.cpp): the file is sound, every
// batch reported committed is there (and at most one batch more), the run is marked aborted.

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "db/store_test_support.hpp"
#include "hitch/db/store.hpp"
#include "support/background_process.hpp"

namespace hitch::db {
namespace {

struct Progress {
  std::int64_t run = 0;
  std::uint64_t committed = 0;  // the last count printed
  int reports = 0;
};

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Progress read_progress(const std::filesystem::path& out) {
  Progress p;
  std::istringstream in(read_text(out));
  std::string word;
  while (in >> word) {
    if (word == "run") in >> p.run;
    if (word == "committed") {
      in >> p.committed;
      ++p.reports;
    }
  }
  return p;
}

TEST(StoreCrash, KillNineLosesAtMostTheLastBatchAndTheRunIsMarkedAborted) {
  testing::TempDir dir;
  const auto file = dir / "runs.sqlite";
  for (int round = 0; round < 3; ++round) {  // kill at different points of the batch cycle
    const auto out = dir / ("out" + std::to_string(round) + ".txt");
    hitch::testing::BackgroundProcess child(HITCH_STORE_WRITER_CHILD, {file.string(), "100"},
                                            out.string(), (dir / "err.txt").string());
    ASSERT_GT(child.pid(), 0);
    ASSERT_TRUE(testing::wait_until([&] { return read_progress(out).reports >= 2 + round; }))
        << read_text(dir / "err.txt");
    std::this_thread::sleep_for(std::chrono::milliseconds(17 * round));
    child.signal(SIGKILL);
    EXPECT_EQ(child.wait(std::chrono::seconds(10)), -1) << "killed by the signal";
    const Progress p = read_progress(out);  // again: lines printed before the kill

    Store store = Store::open(file);
    EXPECT_EQ(store.integrity_check(), "ok");
    ASSERT_EQ(store.runs_aborted_at_open(), std::vector<std::int64_t>{p.run});
    const RunInfo run = *store.get_run(p.run);
    EXPECT_EQ(run.state, RunState::kAborted);
    EXPECT_EQ(run.end->outcome, RunOutcome::kAborted);
    const auto stored = static_cast<std::uint64_t>(store.samples(p.run, -1.0, 1e12).size());
    EXPECT_EQ(stored, static_cast<std::uint64_t>(run.sample_count));
    EXPECT_GE(stored, p.committed) << "every committed batch survives";
    EXPECT_LE(stored, p.committed + 1000) << "at most the batch in flight (batch_max 1000)";
    // The samples are the first ones, without a gap.
    const auto rows = store.samples(p.run, -1.0, 1e12);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      ASSERT_EQ(rows[i].index, static_cast<std::int64_t>(i));
    }
  }
}

}  // namespace
}  // namespace hitch::db

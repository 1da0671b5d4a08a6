// Schema version 2 (db/schema/0002_path_progress.sql): a version-1 file, made with the v1
// script and holding runs, samples and events written as version 1 wrote them, upgrades when
// opened and keeps every run and sample; its old samples read back with the new progress
// columns not known (NaN), and new samples keep them.

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "db/store_test_support.hpp"
#include "hitch/db/store.hpp"
#include "migrations.hpp"

namespace hitch::db {
namespace {

using testing::TempDir;

void exec(sqlite3* db, const std::string& sql) {
  char* error = nullptr;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = error != nullptr ? error : "?";
    sqlite3_free(error);
    FAIL() << message << " in " << sql;
  }
}

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The columns of version 1's samples table.
constexpr const char* kV1SampleColumns =
    "run_id, sample_index, t_s, wall_unix_ns, mode, state, faults, steering, tractor_error_m, "
    "trailer_error_m, lateness_s, payload";

TEST(StoreMigration, AVersionOneFileWithRunsUpgradesToVersionTwoAndKeepsThem) {
  TempDir dir;
  // The rows as version 1 wrote them: the payload's layout 1 is unchanged by version 2, so a
  // current store's rows copied into the v1 columns are exactly what a v1 hitch stored.
  const auto source = dir / "source.sqlite";
  std::int64_t run_id = 0;
  std::vector<SampleRow> written;
  {
    Store store = Store::open(source);
    run_id = store.begin_run(testing::make_start("centralized"));
    for (int i = 0; i < 50; ++i) written.push_back(testing::make_sample(run_id, i));
    store.append_samples(written);
    store.append_events(std::vector<EventRow>{{run_id, 5, 3, "state_changed", R"({"to":"x"})"}});
    store.end_run(run_id, RunEnd{1'700'000'000'900, RunOutcome::kSafeState, "safe state", "{}"});
  }
  const auto file = dir / "v1.sqlite";
  {
    const std::string v1 =
        read_file(std::filesystem::path(HITCH_SOURCE_DIR) / "db/schema/0001_initial.sql");
    ASSERT_FALSE(v1.empty());
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
    exec(db, "BEGIN; " + v1 + "; PRAGMA user_version = 1; COMMIT;");
    exec(db, "ATTACH '" + source.string() + "' AS source");
    exec(db, "INSERT INTO runs SELECT * FROM source.runs");
    exec(db, std::string("INSERT INTO samples (") + kV1SampleColumns + ") SELECT " +
                 kV1SampleColumns + " FROM source.samples");
    exec(db, "INSERT INTO events SELECT * FROM source.events");
    exec(db, "DETACH source");
    sqlite3_close(db);
  }

  Store store = Store::open(file);
  EXPECT_EQ(store.schema_version(), 2);
  EXPECT_EQ(code_schema_version(), 2);
  EXPECT_EQ(detail::migrations()[1].name, "0002_path_progress.sql");
  EXPECT_EQ(store.integrity_check(), "ok");
  const std::optional<RunInfo> run = store.get_run(run_id);
  ASSERT_TRUE(run);
  EXPECT_EQ(run->sample_count, 50);
  EXPECT_EQ(run->end->outcome, RunOutcome::kSafeState);
  EXPECT_EQ(run->start.controller, "centralized");
  const std::vector<SampleRow> old_rows = store.samples(run_id, 0.0, 1e9, 1, 1000);
  ASSERT_EQ(old_rows.size(), written.size());
  for (std::size_t i = 0; i < old_rows.size(); ++i) {
    SampleRow expected = written[i];
    expected.path_done_m = std::numeric_limits<double>::quiet_NaN();  // not known in v1
    expected.path_remaining_m = std::numeric_limits<double>::quiet_NaN();
    expected.time_to_go_s = std::numeric_limits<double>::quiet_NaN();
    testing::expect_same_sample(old_rows[i], expected);
  }
  EXPECT_EQ(store.events(run_id, 10).size(), 1u);

  // A new run on the upgraded file stores the progress columns.
  const std::int64_t next = store.begin_run(testing::make_start("distributed"));
  EXPECT_GT(next, run_id);
  std::vector<SampleRow> fresh;
  for (int i = 0; i < 10; ++i) fresh.push_back(testing::make_sample(next, i));
  store.append_samples(fresh);
  const std::vector<SampleRow> back = store.samples(next, 0.0, 1e9, 1, 1000);
  ASSERT_EQ(back.size(), fresh.size());
  for (std::size_t i = 0; i < back.size(); ++i) testing::expect_same_sample(back[i], fresh[i]);
  EXPECT_FALSE(std::isnan(back[1].path_done_m));
  EXPECT_TRUE(std::isnan(back[3].path_remaining_m)) << "a closed path: no end";
}

TEST(StoreMigration, OpeningTheUpgradedFileAgainMigratesNothing) {
  TempDir dir;
  const auto file = dir / "s.sqlite";
  { (void)Store::open(file); }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* s = nullptr;
  sqlite3_prepare_v2(db,
                     "SELECT count(*) FROM pragma_table_info('samples') WHERE name IN "
                     "('path_done_m', 'path_remaining_m', 'time_to_go_s')",
                     -1, &s, nullptr);
  ASSERT_EQ(sqlite3_step(s), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int64(s, 0), 3);
  sqlite3_finalize(s);
  sqlite3_close(db);
  Store again = Store::open(file);  // a second ALTER TABLE would fail: it is not run again
  EXPECT_EQ(again.schema_version(), 2);
}

}  // namespace
}  // namespace hitch::db

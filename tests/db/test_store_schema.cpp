// Opening, migrations, pragmas, refusals, and the SHA-256 of trajectory contents.

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "db/store_test_support.hpp"
#include "hitch/db/sha256.hpp"
#include "hitch/db/store.hpp"
#include "migrations.hpp"

namespace hitch::db {
namespace {

using testing::TempDir;

// A raw connection for setting files up behind the Store's back.
class Raw {
 public:
  explicit Raw(const std::filesystem::path& file) {
    if (sqlite3_open(file.c_str(), &db_) != SQLITE_OK) throw std::runtime_error("open");
  }
  ~Raw() { sqlite3_close(db_); }
  void exec(const std::string& sql) {
    char* error = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
      const std::string message = error != nullptr ? error : "?";
      sqlite3_free(error);
      throw std::runtime_error(message + " in " + sql);
    }
  }
  std::int64_t value(const std::string& sql) {
    sqlite3_stmt* s = nullptr;
    sqlite3_prepare_v2(db_, sql.c_str(), -1, &s, nullptr);
    const std::int64_t v = sqlite3_step(s) == SQLITE_ROW ? sqlite3_column_int64(s, 0) : -1;
    sqlite3_finalize(s);
    return v;
  }
  sqlite3* get() { return db_; }

 private:
  sqlite3* db_ = nullptr;
};

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

StoreErrorKind kind_of_open(const std::filesystem::path& file, bool read_only = false) {
  try {
    if (read_only) {
      (void)Store::open_read_only(file);
    } else {
      (void)Store::open(file);
    }
  } catch (const StoreError& e) {
    return e.kind();
  }
  ADD_FAILURE() << "opened " << file;
  return StoreErrorKind::kMisuse;
}

TEST(StoreSchema, OpenCreatesFoldersAndMigratesAnEmptyFile) {
  TempDir dir;
  const auto file = dir / "a/b/runs.sqlite";
  {
    Store store = Store::open(file);
    EXPECT_EQ(store.schema_version(), code_schema_version());
    EXPECT_EQ(code_schema_version(), 2);
    EXPECT_TRUE(store.runs_aborted_at_open().empty());
    EXPECT_EQ(store.integrity_check(), "ok");
    EXPECT_GT(store.file_size_bytes(), 0u);
    const StorePragmas p = store.pragmas();
    EXPECT_EQ(p.journal_mode, "wal");
    EXPECT_EQ(p.synchronous, 1) << "NORMAL between the durable commits";
    EXPECT_TRUE(p.foreign_keys);
    EXPECT_EQ(p.busy_timeout_ms, 5000);
  }
  Raw raw(file);
  EXPECT_EQ(raw.value("PRAGMA user_version"), 2);
  EXPECT_EQ(raw.value("PRAGMA application_id"), detail::kApplicationId);
  for (const char* index :
       {"runs_started", "runs_controller_started", "runs_trajectory_started", "samples_run_index",
        "samples_run_time", "events_run", "trajectories_hash"}) {
    EXPECT_EQ(raw.value(std::string("SELECT count(*) FROM sqlite_schema WHERE type = 'index' "
                                    "AND name = '") +
                        index + "'"),
              1)
        << index;
  }
}

TEST(StoreSchema, ReopeningIsIdempotentAndKeepsTheData) {
  TempDir dir;
  std::int64_t id = 0;
  {
    Store store = Store::open(dir / "s.sqlite");
    id = store.begin_run(testing::make_start());
    store.end_run(id, RunEnd{1, RunOutcome::kCompleted, "", "{}"});
  }
  Store store = Store::open(dir / "s.sqlite");
  EXPECT_EQ(store.schema_version(), 2);
  ASSERT_TRUE(store.get_run(id));
  EXPECT_EQ(store.get_run(id)->state, RunState::kEnded);
}

// A version-1 file made with the v1 script itself (as a released hitch wrote it), with a row,
// opens unchanged: the script in db/schema is the one compiled in, and it stays fixed.
TEST(StoreSchema, AVersionOneFileWrittenByTheV1ScriptOpensWithItsData) {
  TempDir dir;
  const auto file = dir / "v1.sqlite";
  const std::string v1 =
      read_file(std::filesystem::path(HITCH_SOURCE_DIR) / "db/schema/0001_initial.sql");
  ASSERT_FALSE(v1.empty());
  ASSERT_EQ(detail::migrations()[0].name, "0001_initial.sql");
  EXPECT_EQ(detail::migrations()[0].sql, v1) << "the embedded script is the file";
  {
    Raw raw(file);
    raw.exec("BEGIN; " + v1 + "; PRAGMA user_version = 1; COMMIT;");
    raw.exec(
        "INSERT INTO runs (id, controller, trajectory_id, scenario_or_transport, "
        "started_unix_ms, config_json, state, ended_unix_ms, outcome, reason, summary_json) "
        "VALUES (7, 'centralized', 'traj-1', 'vcan0', 1000, '{}', 'ended', 2000, 'completed', "
        "'', '{}')");
  }
  Store store = Store::open(file);
  EXPECT_EQ(store.schema_version(), code_schema_version());
  ASSERT_TRUE(store.get_run(7));
  EXPECT_EQ(store.get_run(7)->start.controller, "centralized");
  EXPECT_EQ(store.get_run(7)->end->outcome, RunOutcome::kCompleted);
  EXPECT_EQ(store.integrity_check(), "ok");
}

TEST(StoreSchema, ANewerDatabaseIsRefusedWithAClearErrorAndLeftUnchanged) {
  TempDir dir;
  const auto file = dir / "newer.sqlite";
  { (void)Store::open(file); }
  { Raw(file).exec("PRAGMA user_version = 99"); }
  try {
    (void)Store::open(file);
    FAIL() << "opened a newer database";
  } catch (const StoreError& e) {
    EXPECT_EQ(e.kind(), StoreErrorKind::kSchema);
    EXPECT_NE(std::string(e.what()).find("schema version 99, newer than this program's (2)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(kind_of_open(file, /*read_only=*/true), StoreErrorKind::kSchema);
  EXPECT_EQ(Raw(file).value("PRAGMA user_version"), 99);
}

TEST(StoreSchema, AForeignDatabaseAndANonDatabaseAreRefused) {
  TempDir dir;
  { Raw(dir / "other.sqlite").exec("CREATE TABLE t (x); INSERT INTO t VALUES (1)"); }
  EXPECT_EQ(kind_of_open(dir / "other.sqlite"), StoreErrorKind::kSchema);
  EXPECT_EQ(Raw(dir / "other.sqlite").value("SELECT count(*) FROM t"), 1) << "left unchanged";
  {
    std::ofstream out(dir / "text.sqlite");
    out << "this is not a database, just some text that is long enough for a header .......";
  }
  EXPECT_EQ(kind_of_open(dir / "text.sqlite"), StoreErrorKind::kCorrupt);
}

TEST(StoreSchema, ReadOnlyOpenNeedsAMigratedStoreAndRefusesWrites) {
  TempDir dir;
  EXPECT_EQ(kind_of_open(dir / "missing.sqlite", true), StoreErrorKind::kIo);
  { Raw(dir / "empty.sqlite").exec("PRAGMA user_version = 0"); }
  EXPECT_EQ(kind_of_open(dir / "empty.sqlite", true), StoreErrorKind::kSchema);
  { (void)Store::open(dir / "s.sqlite"); }
  Store ro = Store::open_read_only(dir / "s.sqlite");
  EXPECT_EQ(ro.integrity_check(), "ok");
  EXPECT_TRUE(ro.list_runs({}).runs.empty());
  try {
    ro.begin_run(testing::make_start());
    FAIL();
  } catch (const StoreError& e) {
    EXPECT_EQ(e.kind(), StoreErrorKind::kMisuse);
  }
}

// The migration runner itself, with made-up scripts: each step in its own transaction, a failed
// step rolled back alone, a partial database continues from where it stopped.
TEST(StoreSchema, MigrationsApplyInOrderEachInATransactionAndAFailedOneRollsBack) {
  TempDir dir;
  const auto file = dir / "m.sqlite";
  const std::vector<detail::Migration> good = {
      {"0001_a.sql", "CREATE TABLE a (x INTEGER);"},
      {"0002_b.sql", "CREATE TABLE b (y INTEGER); INSERT INTO a VALUES (2);"},
      {"0003_c.sql", "ALTER TABLE a ADD COLUMN z TEXT DEFAULT 'z';"},
  };
  Raw raw(file);
  EXPECT_EQ(detail::migrate(raw.get(), std::span(good).first(1)), 1);
  EXPECT_EQ(raw.value("PRAGMA user_version"), 1);
  EXPECT_EQ(detail::migrate(raw.get(), good), 3) << "from version 1";
  EXPECT_EQ(raw.value("SELECT count(*) FROM a WHERE z = 'z'"), 1);
  EXPECT_EQ(detail::migrate(raw.get(), good), 3) << "nothing left to do";

  std::vector<detail::Migration> bad = good;
  bad.push_back({"0004_bad.sql", "CREATE TABLE d (w); INSERT INTO nowhere VALUES (1);"});
  try {
    detail::migrate(raw.get(), bad);
    FAIL();
  } catch (const StoreError& e) {
    EXPECT_EQ(e.kind(), StoreErrorKind::kSchema);
    EXPECT_NE(std::string(e.what()).find("0004_bad.sql"), std::string::npos) << e.what();
  }
  EXPECT_EQ(raw.value("PRAGMA user_version"), 3);
  EXPECT_EQ(raw.value("SELECT count(*) FROM sqlite_schema WHERE name = 'd'"), 0) << "rolled back";
  EXPECT_THROW(detail::migrate(raw.get(), std::span(good).first(2)), StoreError) << "newer";
}

// The packed sample fields (db/src/sample_codec.hpp) are checked on read: a payload of another
// size or layout is reported, not decoded into garbage.
TEST(StoreSchema, ASamplePayloadOfAnotherLayoutIsReportedCorrupt) {
  TempDir dir;
  const auto file = dir / "p.sqlite";
  std::int64_t run = 0;
  {
    Store store = Store::open(file);
    run = store.begin_run(testing::make_start());
    store.append_samples(std::vector<SampleRow>{testing::make_sample(run, 0)});
    EXPECT_EQ(store.samples(run, 0.0, 1.0).size(), 1u);
  }
  { Raw(file).exec("UPDATE samples SET payload = x'0201'"); }
  Store store = Store::open(file);
  try {
    (void)store.samples(run, 0.0, 1.0);
    FAIL();
  } catch (const StoreError& e) {
    EXPECT_EQ(e.kind(), StoreErrorKind::kCorrupt);
    EXPECT_NE(std::string(e.what()).find("payload of 2 bytes, layout 2"), std::string::npos)
        << e.what();
  }
}

TEST(StoreSchema, InvalidOptionsAreRefused) {
  TempDir dir;
  StoreOptions o;
  o.busy_timeout_ms = -1;
  EXPECT_THROW((void)Store::open(dir / "x.sqlite", o), std::invalid_argument);
  o = {};
  o.max_page_count = -5;
  EXPECT_THROW((void)Store::open(dir / "x.sqlite", o), std::invalid_argument);
}

// FIPS 180-2, appendix B (and the empty message).
TEST(StoreSha256, MatchesTheFipsVectors) {
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256_hex(std::string(1'000'000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

}  // namespace
}  // namespace hitch::db

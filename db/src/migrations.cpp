#include "migrations.hpp"

#include <sqlite3.h>

#include <string>

#include "sqlite.hpp"

namespace hitch::db::detail {
namespace {

int user_version(sqlite3* db) {
  Statement s(db, "PRAGMA user_version");
  return s.step() ? static_cast<int>(s.int64(0)) : 0;
}

void exec(sqlite3* db, const std::string& sql, std::string_view what) {
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK) throw_sqlite(db, rc, what);
}

std::string newer_message(int found, std::size_t supported) {
  return "the database has schema version " + std::to_string(found) +
         ", newer than this program's (" + std::to_string(supported) +
         "): it was written by a newer hitch; upgrade hitch or open another file";
}

}  // namespace

int migrate(sqlite3* db, std::span<const Migration> scripts) {
  const int latest = static_cast<int>(scripts.size());
  if (const int v = user_version(db); v > latest) {
    throw StoreError(StoreErrorKind::kSchema, newer_message(v, scripts.size()));
  }
  for (;;) {
    exec(db, "BEGIN IMMEDIATE", "migration: begin");
    int v = 0;
    try {
      v = user_version(db);  // again, under the write lock: another process may have migrated
      if (v > latest) throw StoreError(StoreErrorKind::kSchema, newer_message(v, scripts.size()));
      if (v == latest) {
        exec(db, "COMMIT", "migration: commit");
        return v;
      }
      const Migration& m = scripts[static_cast<std::size_t>(v)];
      try {
        exec(db, std::string(m.sql), "");
        exec(db, "PRAGMA user_version = " + std::to_string(v + 1), "");
        exec(db, "COMMIT", "");
      } catch (const StoreError& e) {
        // A full disk stays kFull (and so on); a script SQLite refuses is a schema error.
        const StoreErrorKind kind =
            e.kind() == StoreErrorKind::kConstraint || e.kind() == StoreErrorKind::kMisuse
                ? StoreErrorKind::kSchema
                : e.kind();
        throw StoreError(kind,
                         "migration " + std::string(m.name) + " (to schema version " +
                             std::to_string(v + 1) + ") failed" + e.what(),
                         e.sqlite_code());
      }
    } catch (...) {
      if (sqlite3_get_autocommit(db) == 0) sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
  }
}

}  // namespace hitch::db::detail

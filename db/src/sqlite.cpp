#include "sqlite.hpp"

#include <utility>

namespace hitch::db::detail {

StoreErrorKind kind_of(int sqlite_code) noexcept {
  switch (sqlite_code & 0xff) {
    case SQLITE_FULL: return StoreErrorKind::kFull;
    case SQLITE_IOERR:
    case SQLITE_CANTOPEN:
    case SQLITE_READONLY:
    case SQLITE_PERM:
    case SQLITE_NOMEM:
    case SQLITE_NOLFS:
    case SQLITE_PROTOCOL:
    case SQLITE_AUTH: return StoreErrorKind::kIo;
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB: return StoreErrorKind::kCorrupt;
    case SQLITE_BUSY:
    case SQLITE_LOCKED: return StoreErrorKind::kBusy;
    case SQLITE_CONSTRAINT:
    case SQLITE_MISMATCH:
    case SQLITE_TOOBIG: return StoreErrorKind::kConstraint;
    // Our SQL is fixed: a generic error ("no such table/column") means the file's schema is
    // not the one this code expects.
    case SQLITE_ERROR:
    case SQLITE_SCHEMA: return StoreErrorKind::kSchema;
    default: return StoreErrorKind::kMisuse;
  }
}

StoreError sqlite_error(sqlite3* db, int rc, std::string_view what) {
  std::string message(what);
  message += ": ";
  message += db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  message += " (";
  message += sqlite3_errstr(rc);
  message += ", code " + std::to_string(rc) + ")";
  return StoreError(kind_of(rc), message, rc);
}

void throw_sqlite(sqlite3* db, int rc, std::string_view what) { throw sqlite_error(db, rc, what); }

Statement::Statement(sqlite3* db, std::string_view sql) : db_(db) {
  const int rc = sqlite3_prepare_v3(db, sql.data(), static_cast<int>(sql.size()),
                                    SQLITE_PREPARE_PERSISTENT, &stmt_, nullptr);
  if (rc != SQLITE_OK) {
    sqlite3_finalize(stmt_);
    stmt_ = nullptr;
    throw_sqlite(db, rc, "prepare `" + std::string(sql.substr(0, 60)) + "`");
  }
}

Statement::Statement(Statement&& other) noexcept
    : db_(std::exchange(other.db_, nullptr)), stmt_(std::exchange(other.stmt_, nullptr)) {}

Statement& Statement::operator=(Statement&& other) noexcept {
  if (this != &other) {
    sqlite3_finalize(stmt_);
    db_ = std::exchange(other.db_, nullptr);
    stmt_ = std::exchange(other.stmt_, nullptr);
  }
  return *this;
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  const char* sql = sqlite3_sql(stmt_);
  std::string what(1, '`');
  what.append(sql != nullptr ? sql : "", 0, 60);
  what += '`';
  StoreError error = sqlite_error(db_, rc, what);
  sqlite3_reset(stmt_);
  throw error;
}

Connection::Connection(const std::filesystem::path& file, int flags, const std::string& vfs) {
  const int rc = sqlite3_open_v2(file.c_str(), &db_, flags | SQLITE_OPEN_EXRESCODE,
                                 vfs.empty() ? nullptr : vfs.c_str());
  if (rc != SQLITE_OK) {
    StoreError error = sqlite_error(db_, rc, "open " + file.string());
    sqlite3_close_v2(db_);
    db_ = nullptr;
    throw error;
  }
}

Connection::Connection(Connection&& other) noexcept : db_(std::exchange(other.db_, nullptr)) {}

Connection& Connection::operator=(Connection&& other) noexcept {
  if (this != &other) {
    sqlite3_close_v2(db_);
    db_ = std::exchange(other.db_, nullptr);
  }
  return *this;
}

// close_v2: the statements of a Store::Impl are finalized before (members in reverse order);
// with SQLite's last connection the WAL is checkpointed and removed.
Connection::~Connection() { sqlite3_close_v2(db_); }

void Connection::exec(std::string_view sql, std::string_view what) {
  const std::string text(sql);
  const int rc = sqlite3_exec(db_, text.c_str(), nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK) throw_sqlite(db_, rc, what);
}

std::int64_t Connection::query_int(std::string_view sql) const {
  Statement s(db_, sql);
  return s.step() ? s.int64(0) : 0;
}

std::string Connection::query_text(std::string_view sql) const {
  Statement s(db_, sql);
  return s.step() ? s.text(0) : std::string();
}

void Connection::rollback_if_open() noexcept {
  if (db_ != nullptr && sqlite3_get_autocommit(db_) == 0) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
}

Transaction::Transaction(Connection& db, bool durable) : db_(db), durable_(durable) {
  if (durable_) db_.exec("PRAGMA synchronous = FULL", "synchronous = FULL");
  try {
    db_.exec("BEGIN IMMEDIATE", "begin transaction");
  } catch (...) {
    if (durable_) sqlite3_exec(db_.get(), "PRAGMA synchronous = NORMAL", nullptr, nullptr, nullptr);
    throw;
  }
}

Transaction::~Transaction() {
  if (!done_) db_.rollback_if_open();
  if (durable_) sqlite3_exec(db_.get(), "PRAGMA synchronous = NORMAL", nullptr, nullptr, nullptr);
}

void Transaction::commit() {
  db_.exec("COMMIT", "commit");
  done_ = true;
}

}  // namespace hitch::db::detail

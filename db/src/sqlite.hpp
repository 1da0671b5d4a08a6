#pragma once
// Thin RAII wrappers over the SQLite C API (private to hitch::db): a connection, prepared
// statements with a scope that resets them, and transactions. Every failure throws StoreError.

#include <sqlite3.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <utility>

#include "hitch/db/store_error.hpp"

namespace hitch::db::detail {

/// The StoreErrorKind of a SQLite (extended) result code.
[[nodiscard]] StoreErrorKind kind_of(int sqlite_code) noexcept;
/// The StoreError for `rc`, with `what` and SQLite's message of `db` (may be null).
[[nodiscard]] StoreError sqlite_error(sqlite3* db, int rc, std::string_view what);
/// Throws StoreError for `rc`, with `what` and SQLite's message of `db` (may be null).
[[noreturn]] void throw_sqlite(sqlite3* db, int rc, std::string_view what);

class Statement {
 public:
  Statement() = default;
  /// Prepares `sql` (one statement) as a persistent statement.
  Statement(sqlite3* db, std::string_view sql);
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement();

  /// True while a row is available, false when done; throws on error (the statement is reset).
  bool step();
  /// Steps a statement that returns no row (INSERT, UPDATE); throws on error.
  void run() { step(); }
  void reset() noexcept {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }

  // Parameters are numbered from 1, columns from 0.
  void bind(int i, std::int64_t v) { check_bind(sqlite3_bind_int64(stmt_, i, v)); }
  /// A NaN is bound as NULL (that is what SQLite stores for it anyway).
  void bind(int i, double v) { check_bind(sqlite3_bind_double(stmt_, i, v)); }
  void bind(int i, std::string_view v) {
    check_bind(sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  }
  void bind_null(int i) { check_bind(sqlite3_bind_null(stmt_, i)); }
  /// Binds without a copy: `data` must stay valid until the statement is stepped and reset.
  void bind_static_blob(int i, const void* data, std::size_t size) {
    check_bind(sqlite3_bind_blob(stmt_, i, data, static_cast<int>(size), SQLITE_STATIC));
  }

  [[nodiscard]] bool is_null(int c) const noexcept {
    return sqlite3_column_type(stmt_, c) == SQLITE_NULL;
  }
  [[nodiscard]] std::int64_t int64(int c) const noexcept { return sqlite3_column_int64(stmt_, c); }
  /// NULL reads as NaN.
  [[nodiscard]] double real(int c) const noexcept {
    return is_null(c) ? std::numeric_limits<double>::quiet_NaN() : sqlite3_column_double(stmt_, c);
  }
  /// The bytes of a BLOB column (valid until the next step or reset) and their count.
  [[nodiscard]] std::pair<const unsigned char*, std::size_t> blob(int c) const noexcept {
    const auto* p = static_cast<const unsigned char*>(sqlite3_column_blob(stmt_, c));
    return {p, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, c))};
  }
  [[nodiscard]] std::string text(int c) const {
    const auto* p = sqlite3_column_text(stmt_, c);
    return p == nullptr ? std::string()
                        : std::string(reinterpret_cast<const char*>(p),
                                      static_cast<std::size_t>(sqlite3_column_bytes(stmt_, c)));
  }

 private:
  void check_bind(int rc) {
    if (rc != SQLITE_OK) throw_sqlite(db_, rc, "bind");
  }
  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
};

/// Resets a statement (and its bindings) when leaving the scope, so that no statement keeps a
/// read transaction open between calls.
class StatementScope {
 public:
  explicit StatementScope(Statement& s) : s_(s) {}
  ~StatementScope() { s_.reset(); }
  StatementScope(const StatementScope&) = delete;
  StatementScope& operator=(const StatementScope&) = delete;
  Statement* operator->() noexcept { return &s_; }
  Statement& operator*() noexcept { return s_; }

 private:
  Statement& s_;
};

class Connection {
 public:
  Connection() = default;
  /// sqlite3_open_v2 with `flags` (SQLITE_OPEN_*) and `vfs` ("" = default).
  Connection(const std::filesystem::path& file, int flags, const std::string& vfs);
  Connection(Connection&& other) noexcept;
  Connection& operator=(Connection&& other) noexcept;
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  ~Connection();

  [[nodiscard]] sqlite3* get() const noexcept { return db_; }
  /// Runs one or more statements without results.
  void exec(std::string_view sql, std::string_view what);
  /// The first column of the first row of `sql` as an integer (0 without a row).
  [[nodiscard]] std::int64_t query_int(std::string_view sql) const;
  [[nodiscard]] std::string query_text(std::string_view sql) const;
  /// Rolls back an open transaction, if any (after a failed statement); never throws.
  void rollback_if_open() noexcept;

 private:
  sqlite3* db_ = nullptr;
};

/// BEGIN IMMEDIATE ... COMMIT, rolled back when not committed. A durable transaction commits
/// with synchronous=FULL (the WAL is fsynced at COMMIT) and sets NORMAL again afterwards.
class Transaction {
 public:
  explicit Transaction(Connection& db, bool durable = false);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  Connection& db_;
  bool durable_;
  bool done_ = false;
};

}  // namespace hitch::db::detail

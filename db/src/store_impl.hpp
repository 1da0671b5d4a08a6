#pragma once
// Store::Impl: the connection, its prepared statements (prepared on first use, kept for the
// connection's life) and what open() found.

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "hitch/db/store.hpp"
#include "sqlite.hpp"

namespace hitch::db {

namespace detail {
/// An advisory flock(2) on "<database>.lock", held by every read-write Store: the first one
/// (exclusive) recovers the runs left running, then all hold it shared. The kernel releases it
/// when the process dies, however it dies.
class OpenLock {
 public:
  OpenLock() = default;
  /// Takes the lock; sets `first` when no other read-write Store holds it. Throws kIo.
  OpenLock(const std::filesystem::path& database, bool& first);
  OpenLock(OpenLock&& other) noexcept;
  OpenLock& operator=(OpenLock&& other) noexcept;
  OpenLock(const OpenLock&) = delete;
  OpenLock& operator=(const OpenLock&) = delete;
  ~OpenLock();
  /// Exclusive -> shared (after the recovery).
  void share();

 private:
  int fd_ = -1;
};
}  // namespace detail

class Store::Impl {
 public:
  detail::OpenLock lock;  // released last
  detail::Connection db;  // destroyed after the statements
  std::filesystem::path file;
  bool read_only = false;
  std::vector<std::int64_t> aborted_at_open;

  /// The prepared statement for `sql` (a string literal or a cached text).
  detail::Statement& statement(const std::string& sql) {
    auto it = statements_.find(sql);
    if (it == statements_.end()) {
      it = statements_.emplace(sql, detail::Statement(db.get(), sql)).first;
    }
    return it->second;
  }
  /// Throws StoreError kMisuse on a read-only store.
  void require_writable(const char* what) const {
    if (read_only) {
      throw StoreError(StoreErrorKind::kMisuse,
                       std::string(what) + ": the store was opened read-only");
    }
  }

 private:
  std::map<std::string, detail::Statement, std::less<>> statements_;
};

}  // namespace hitch::db

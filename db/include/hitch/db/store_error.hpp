#pragma once
/// \file
/// The one exception type of hitch::db: a SQLite failure (or a refused state change) with a
/// kind the callers branch on and SQLite's own message.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace hitch::db {

enum class StoreErrorKind : std::uint8_t {
  kIo,          ///< Read/write failed, cannot open, read-only file system, out of memory.
  kFull,        ///< Disk full or the max_page_count quota reached (SQLITE_FULL).
  kCorrupt,     ///< Damaged file or not a database (SQLITE_CORRUPT, SQLITE_NOTADB).
  kBusy,        ///< Another connection held the lock beyond busy_timeout (BUSY, LOCKED).
  kMisuse,      ///< Wrong use of the API or SQLite (MISUSE, RANGE, ...).
  kConstraint,  ///< A constraint refused the change (duplicate sample index, unknown run, ...).
  kSchema,      ///< Wrong or newer schema, failed migration, not a hitch database.
  kNotFound,    ///< The run or trajectory named does not exist (or is not in the needed state).
};
/// "io", "full", "corrupt", "busy", "misuse", "constraint", "schema", "not_found".
[[nodiscard]] std::string_view to_string(StoreErrorKind kind) noexcept;

class StoreError : public std::runtime_error {
 public:
  /// `sqlite_code`: SQLite's extended result code, 0 when the error is not SQLite's.
  StoreError(StoreErrorKind kind, const std::string& message, int sqlite_code = 0)
      : std::runtime_error(message), kind_(kind), sqlite_code_(sqlite_code) {}
  [[nodiscard]] StoreErrorKind kind() const noexcept { return kind_; }
  [[nodiscard]] int sqlite_code() const noexcept { return sqlite_code_; }

 private:
  StoreErrorKind kind_;
  int sqlite_code_;
};

}  // namespace hitch::db

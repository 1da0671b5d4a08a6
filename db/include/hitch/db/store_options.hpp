#pragma once
/// \file
/// Options of Store and StoreWriter (docs/store.md). validate() runs in Store::open and in the
/// StoreWriter constructor and throws std::invalid_argument naming the field.

#include <cstddef>
#include <cstdint>
#include <string>

namespace hitch::db {

struct StoreOptions {
  /// How long a statement waits for another connection's lock before failing with kBusy, ms.
  int busy_timeout_ms = 5000;
  /// Page cache of the connection, KiB (PRAGMA cache_size = -N). A one-hour run's samples take
  /// ~12 MiB: a cache that holds them serves repeated queries of a run without re-reading.
  int cache_size_kib = 16384;

  // StoreWriter only.
  /// Rows (samples + events) waiting for the writer thread at most; beyond, submit() drops the
  /// row and counts it. 36000 = one hour of 10 Hz samples.
  std::size_t queue_capacity = 36000;
  int batch_interval_ms = 200;   ///< One transaction per this period ...
  std::size_t batch_max = 2000;  ///< ... or as soon as this many rows wait (>= 1).
  int retry_interval_ms = 5000;  ///< Degraded (disk full, I/O error): retry writing this often.

  /// Test hook and quota: PRAGMA max_page_count for the connection, 0 = SQLite's default (no
  /// practical limit). When the file would grow beyond this many pages, SQLite fails the write
  /// with SQLITE_FULL exactly as on a full disk (a limit below the current size is raised to it).
  std::int64_t max_page_count = 0;
  /// Test hook: name of a registered sqlite3_vfs to open the file with ("" = the default). The
  /// durability tests count fsyncs through a wrapping VFS.
  std::string vfs;

  /// Throws std::invalid_argument for a negative timeout or cache, a zero capacity, batch_max
  /// or period, a negative max_page_count.
  void validate() const;
};

}  // namespace hitch::db

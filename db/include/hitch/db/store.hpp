#pragma once
/// \file
/// The run store: one SQLite connection to one file (WAL journal). Store::open creates the
/// folder and the file, applies the schema migrations (db/schema/*.sql), and marks every run
/// still "running" as aborted (the previous process was killed: kill -9 recovery).
///
/// Thread model: a Store is one connection and must be used by one thread at a time (it may
/// move between threads). The StoreWriter owns its own read-write Store on its thread; readers
/// (the HTTP handlers) open their own with open_read_only(): WAL lets them read while the
/// writer commits, each query seeing the last committed transaction.
///
/// Durability (docs/store.md): sample and event batches commit with synchronous=NORMAL (a power
/// loss may lose the last batches, never corrupts the file); begin_run, end_run and the abort
/// recovery commit with synchronous=FULL, which also makes every earlier batch durable.
///
/// Every method may throw StoreError (kind + SQLite's message); arguments out of range throw
/// std::invalid_argument. Write methods on a read-only Store throw StoreError kMisuse.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hitch/db/rows.hpp"
#include "hitch/db/store_error.hpp"
#include "hitch/db/store_options.hpp"

namespace hitch::db {

/// The schema version this code writes (the number of migrations).
[[nodiscard]] int code_schema_version() noexcept;

/// The connection's settings, as SQLite reports them (for tests and diagnostics).
struct StorePragmas {
  std::string journal_mode;  ///< "wal".
  int synchronous = 0;       ///< 0 OFF, 1 NORMAL, 2 FULL, 3 EXTRA.
  bool foreign_keys = false;
  int busy_timeout_ms = 0;
  std::int64_t max_page_count = 0;
};

class Store {
 public:
  /// Opens (creating the parent folders and the file) and migrates `file`. Throws StoreError
  /// kSchema for a database newer than this code, a failed migration or a foreign file; kIo
  /// when it cannot be created or opened.
  static Store open(const std::filesystem::path& file, const StoreOptions& options = {});
  /// Opens an existing, migrated store for reading only (no migration, no recovery). Throws
  /// StoreError kSchema unless its schema version equals code_schema_version().
  static Store open_read_only(const std::filesystem::path& file, const StoreOptions& options = {});

  Store(Store&&) noexcept;
  Store& operator=(Store&&) noexcept;
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;
  ~Store();

  /// The runs found "running" at open and marked aborted (empty for read-only stores).
  [[nodiscard]] const std::vector<std::int64_t>& runs_aborted_at_open() const noexcept;
  [[nodiscard]] int schema_version() const;
  [[nodiscard]] const std::filesystem::path& file() const noexcept;

  // ---- Runs.
  /// Inserts a running run (durable commit) and returns its id. `id` 0: the next free id;
  /// otherwise that id (StoreWriter reserves ids before it can write them; kConstraint if used).
  std::int64_t begin_run(const RunStart& start, std::int64_t id = 0);
  /// Ends a running run (durable commit). kNotFound if `id` does not exist or is not running.
  void end_run(std::int64_t id, const RunEnd& end);
  /// Runs matching `filter`, newest first. invalid_argument unless 1 <= limit <= 1000 and
  /// offset >= 0.
  [[nodiscard]] RunPage list_runs(const RunFilter& filter) const;
  [[nodiscard]] std::optional<RunInfo> get_run(std::int64_t id) const;
  /// The largest run id in the file (0: none).
  [[nodiscard]] std::int64_t max_run_id() const;

  // ---- Samples and events (one transaction per call; the statements are prepared once).
  /// Appends samples (each to its run_id, which must exist: kConstraint otherwise, and for a
  /// repeated (run_id, index)) and updates the runs' sample counters, all in one transaction.
  void append_samples(std::span<const SampleRow> rows);
  void append_events(std::span<const EventRow> rows);
  /// Both in one transaction (the writer's batch).
  void append(std::span<const SampleRow> samples, std::span<const EventRow> events);
  /// Samples of a run with t_from_s <= t_s <= t_to_s and index % decimate_every == 0, in time
  /// order (then index), at most `limit`. invalid_argument unless decimate_every >= 1 and
  /// limit >= 1. A one-hour run (36,000 samples) reads in ~20-26 ms (docs/store.md).
  [[nodiscard]] std::vector<SampleRow> samples(std::int64_t run_id, double t_from_s, double t_to_s,
                                               std::int64_t decimate_every = 1,
                                               std::int64_t limit = 1'000'000) const;
  /// Events of a run (run_id 0: the events outside runs) in the order they were appended, at
  /// most `limit` (>= 1).
  [[nodiscard]] std::vector<EventRow> events(std::int64_t run_id,
                                             std::int64_t limit = 10'000) const;

  // ---- Trajectories.
  /// Stores `canonical_json` under `name`: the first upload of a name gets a new id
  /// ("traj-<n>") and version 1, a different content the next version; content identical to a
  /// stored version of that name returns that version unchanged. invalid_argument for an empty
  /// name, format or content.
  TrajectoryRecord put_trajectory(std::string_view name, std::string_view format,
                                  std::string_view canonical_json);
  /// Every version of every trajectory (id, then version), without canonical_json.
  [[nodiscard]] std::vector<TrajectoryRecord> list_trajectories() const;
  /// One version, the latest when `version` is empty.
  [[nodiscard]] std::optional<TrajectoryRecord> get_trajectory(
      std::string_view id, std::optional<int> version = std::nullopt) const;
  /// Makes a version (the latest when empty) the active trajectory. kNotFound if unknown.
  void set_active_trajectory(std::string_view id, std::optional<int> version = std::nullopt);
  /// No stored trajectory is active any more (the application follows its built-in path).
  void clear_active_trajectory();
  [[nodiscard]] std::optional<TrajectoryRecord> active_trajectory() const;

  // ---- Maintenance.
  /// "ok", or SQLite's list of problems (PRAGMA integrity_check), one per line.
  [[nodiscard]] std::string integrity_check() const;
  /// Bytes on disk: the database file plus its write-ahead log.
  [[nodiscard]] std::uintmax_t file_size_bytes() const;
  [[nodiscard]] StorePragmas pragmas() const;
  /// PRAGMA max_page_count for this connection (0: no limit); see StoreOptions::max_page_count.
  void set_max_page_count(std::int64_t pages);

  class Impl;  ///< Opaque: the connection and its prepared statements (db/src/store_impl.hpp).

 private:
  explicit Store(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace hitch::db

#pragma once
/// \file
/// The store's writer thread: it owns a read-write Store and commits what producers submit in
/// batches, one transaction per batch every batch_interval_ms (or when batch_max rows wait).
///
/// Producers (the application's telemetry dispatcher; any thread) never wait for the disk:
/// submit() takes a mutex for a push into a bounded queue and returns; a full queue drops the
/// row and counts it. On SQLITE_FULL or an I/O error (or a lock held too long) the writer turns
/// `degraded`: it drops the rows it cannot write (counted), keeps the runs' begin/end in
/// memory, retries every retry_interval_ms and leaves degraded at the first successful write
/// (writing the runs it kept first). The application raises a fault while stats().degraded.
///
/// Runs: begin_run() reserves the run id at once (the next after the file's largest: create
/// runs through one writer only while it is open); the rows submitted after it belong to that
/// run (the writer sets their run_id) until end_run(). Samples outside a run are ignored
/// (counted); events outside a run are stored with run_id 0.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "hitch/db/rows.hpp"
#include "hitch/db/store_options.hpp"

namespace hitch::db {

struct WriterStats {
  std::size_t queued = 0;             ///< Rows waiting now.
  std::uint64_t samples_written = 0;  ///< Committed.
  std::uint64_t events_written = 0;
  std::uint64_t samples_dropped = 0;  ///< Queue full, or not written (degraded, refused).
  std::uint64_t events_dropped = 0;
  std::uint64_t samples_ignored = 0;  ///< Submitted outside a run.
  std::uint64_t batches = 0;          ///< Committed transactions of samples and events.
  double last_batch_ms = 0.0;         ///< Duration of the last committed batch.
  bool degraded = false;
  std::uint64_t degraded_episodes = 0;  ///< Times the writer entered degraded.
  std::string last_error;               ///< The last StoreError's message ("" = none yet).
  std::int64_t current_run_id = 0;      ///< The run accepting samples (0: none).
  [[nodiscard]] std::uint64_t written() const noexcept { return samples_written + events_written; }
  [[nodiscard]] std::uint64_t dropped() const noexcept { return samples_dropped + events_dropped; }
};

class StoreWriter {
 public:
  /// Opens the store (Store::open: migrations and abort recovery happen here, on the calling
  /// thread, and throw StoreError) and starts the writer thread. invalid_argument for bad
  /// options.
  StoreWriter(const std::filesystem::path& file, const StoreOptions& options);
  /// close() with its default timeout.
  ~StoreWriter();
  StoreWriter(const StoreWriter&) = delete;
  StoreWriter& operator=(const StoreWriter&) = delete;

  /// Runs the previous process left running, marked aborted when this writer opened the file.
  [[nodiscard]] const std::vector<std::int64_t>& runs_aborted_at_open() const noexcept;

  /// Starts a run and returns its id (reserved now, written by the writer thread with a durable
  /// commit). A run still open is first ended as kStopped ("superseded by run <id>").
  std::int64_t begin_run(const RunStart& start);
  /// Ends the current run (durable commit). False when no run is open.
  bool end_run(const RunEnd& end);
  /// Queues a sample of the current run. False when dropped (queue full) or ignored (no run).
  bool submit(const SampleRow& row);
  /// Queues an event (of the current run, or outside runs). False when the queue is full.
  bool submit(EventRow row);

  /// Waits until every row submitted before the call has been committed. True when it was;
  /// false on timeout, or when some were dropped (degraded) or the writer is closed.
  bool flush(std::chrono::milliseconds timeout = std::chrono::seconds(10));
  /// flush(), ends a run still open as kStopped ("writer closed"), stops the thread and closes
  /// the file. Idempotent; submissions afterwards are dropped.
  void close(std::chrono::milliseconds timeout = std::chrono::seconds(10));

  [[nodiscard]] WriterStats stats() const;
  /// Changes StoreOptions::max_page_count from now on (applied by the writer thread before its
  /// next write; the test of full-disk recovery raises it).
  void set_max_page_count(std::int64_t pages);

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hitch::db

#pragma once
/// \file
/// Records runs in the SQLite store (hitch::db) from the runtime's telemetry: the mapping
/// between the runtime's values and the store's rows lives here, in the wiring layer, so that
/// neither component knows the other.
///
/// A run begins when guidance engages and ends when it stops steering: disengaged (outcome
/// stopped), safe state (outcome safe_state, the faults as the reason, with the figures of an
/// off-path fault), the end of an open path (outcome completed), the service stopping
/// (stopped). A mode switch while engaged ends the run and begins a new one with the new
/// structure, so that a run always has one controller (the history compares runs). Every
/// sample of a run is stored; every event is stored, with its run when there is one. At the end
/// the run's summary (Tables I and II of the run, the `hitch sim --json` shape, computed on the
/// estimated errors: the vehicle's truth is not known on the vehicle) is stored with it.
///
/// Runs on the telemetry hub's thread. The store writer batches and never blocks it; when the
/// disk is full the writer degrades (drops, counts, retries) and degraded() says so.

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>

#include "hitch/control/metrics/metrics.hpp"
#include "hitch/db/store_writer.hpp"
#include "telemetry_hub.hpp"
#include "truth_source.hpp"

namespace hitch::app {

/// What a run is recorded with besides the telemetry.
struct RunContext {
  std::string trajectory_id = "figure-8";  ///< The path's trajectory id (or built-in name).
  std::string scenario_or_transport;       ///< "inproc wet-grass seed 1", "udp://...", ...
  std::string config_json = "{}";          ///< The effective configuration.
  control::SteeringLimits limits;          ///< For the summary's bound-violation count.
  /// The simulated plant's true poses, stored with each sample when known (empty: never).
  TruthSource truth;
};

class RunRecorder final : public TelemetryObserver {
 public:
  RunRecorder(db::StoreWriter& writer, RunContext context);
  void on_event(const runtime::RuntimeEvent& event) override;
  void on_sample(const runtime::SampleTelemetry& sample) override;
  void on_tick(const runtime::RuntimeCounters& counters) override;

  /// The run being recorded, 0 for none. Thread-safe.
  [[nodiscard]] std::int64_t current_run() const noexcept { return run_id_.load(); }
  /// The trajectory the next runs follow (after an activation). Thread-safe.
  void set_trajectory_id(std::string id);

  /// The store cannot write (e.g. the disk is full); samples are being dropped. Thread-safe.
  [[nodiscard]] bool degraded() const noexcept { return degraded_.load(); }

  /// Maps one telemetry record onto a store row (public for tests).
  [[nodiscard]] static db::SampleRow to_row(const runtime::SampleTelemetry& t, std::int64_t run_id,
                                            std::int64_t index, double t_s,
                                            std::int64_t wall_unix_ns);
  /// The event as a store row: kind name and a JSON detail object.
  [[nodiscard]] static db::EventRow to_row(const runtime::RuntimeEvent& e, std::int64_t run_id,
                                           std::int64_t wall_unix_ns);

 private:
  void begin(runtime::Mode mode, std::int64_t time_ns);
  void end(db::RunOutcome outcome, const std::string& reason, std::int64_t time_ns);
  [[nodiscard]] std::int64_t wall_unix_ns(std::int64_t monotonic_ns) const noexcept;

  db::StoreWriter& writer_;
  RunContext context_;
  mutable std::mutex trajectory_mutex_;    ///< Guards context_.trajectory_id.
  std::int64_t monotonic_to_unix_ns_ = 0;  ///< Added to CLOCK_MONOTONIC to get Unix time.
  std::atomic<std::int64_t> run_id_{0};
  std::atomic<bool> degraded_{false};
  runtime::Mode run_mode_ = runtime::Mode::kOff;
  std::int64_t run_start_ns_ = 0;
  std::int64_t run_samples_ = 0;
  std::unique_ptr<control::MetricsAccumulator> metrics_;
};

}  // namespace hitch::app

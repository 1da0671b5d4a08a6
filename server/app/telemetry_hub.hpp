#pragma once
/// \file
/// The runtime's telemetry consumer: one thread that drains the runtime's bounded telemetry and
/// event queues and hands every record to the observers (the log and CSV, the run store, later
/// the live stream), and keeps the latest sample for status queries from other threads. It is
/// not real-time: when it (or an observer) lags, the control loop drops records and counts
/// them, it never waits (runtime.hpp).

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "hitch/runtime/runtime.hpp"

namespace hitch::app {

/// Receives the records on the hub's thread, in the loop's order (events of a sample before
/// the sample itself). Must not block for long: everything queues up behind it.
class TelemetryObserver {
 public:
  virtual ~TelemetryObserver() = default;
  virtual void on_event(const runtime::RuntimeEvent& event) = 0;
  virtual void on_sample(const runtime::SampleTelemetry& sample) = 0;
  /// Called about once a second on the hub's thread (for periodic work such as log lines).
  virtual void on_tick(const runtime::RuntimeCounters& /*counters*/) {}
};

class TelemetryHub {
 public:
  /// `runtime` must outlive the hub; observers are added before start().
  explicit TelemetryHub(runtime::Runtime& runtime);
  ~TelemetryHub();  ///< stop()
  TelemetryHub(const TelemetryHub&) = delete;
  TelemetryHub& operator=(const TelemetryHub&) = delete;

  void add_observer(TelemetryObserver* observer);
  void start();
  /// Stops the thread after draining what the runtime has queued (call after Runtime::stop()
  /// to see the last records).
  void stop();

  /// The newest sample seen, for status queries (copied under a mutex the loop never takes).
  [[nodiscard]] std::optional<runtime::SampleTelemetry> latest() const;
  [[nodiscard]] std::uint64_t samples_seen() const noexcept { return samples_.load(); }

 private:
  void run();
  bool drain();

  runtime::Runtime& runtime_;
  std::vector<TelemetryObserver*> observers_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> samples_{0};
  runtime::RuntimeEvent event_;  ///< Look-ahead: an event of a later sample.
  bool have_event_ = false;
  mutable std::mutex latest_mutex_;
  std::optional<runtime::SampleTelemetry> latest_;
};

}  // namespace hitch::app

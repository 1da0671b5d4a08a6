#pragma once
/// \file
/// The log and CSV observer of `hitch serve`: event lines, a status line every 10 s (state,
/// estimated errors, lateness and GNSS-to-command latency of the last 10 s), the statistics of
/// the whole run at exit, and with --telemetry-csv one CSV row per sample. Quantiles come from
/// fixed-size histograms (duration_histogram.hpp): memory does not grow with uptime.

#include <fstream>
#include <string>

#include "duration_histogram.hpp"
#include "telemetry_hub.hpp"

namespace hitch::app {

class TelemetryLog final : public TelemetryObserver {
 public:
  /// Opens `csv_path` (empty: no CSV); throws std::system_error naming the file.
  explicit TelemetryLog(const std::string& csv_path);
  void on_event(const runtime::RuntimeEvent& event) override;
  void on_sample(const runtime::SampleTelemetry& sample) override;
  void on_tick(const runtime::RuntimeCounters& counters) override;
  /// The whole run's statistics line; flushes the CSV (throws std::runtime_error on a write
  /// error).
  void finish(const runtime::RuntimeCounters& counters);

 private:
  std::ofstream csv_;
  DurationHistogram lateness_, latency_, window_lateness_, window_latency_;
  runtime::SampleTelemetry last_;
  int ticks_ = 0;
};

}  // namespace hitch::app

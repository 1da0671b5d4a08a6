#pragma once
/// \file
/// The content of `GET /metrics`: the service in the Prometheus text exposition format 0.0.4
/// (prometheus_text.hpp). ServiceMetrics observes the telemetry hub and accumulates, from every
/// sample and event the hub delivers, fixed-bucket latency histograms, counters and the latest
/// sample's gauges; render() adds the snapshot of the other components' counters (runtime,
/// store, HTTP server, live stream) that the caller passes in (docs/api.md, "Metrics").
///
/// Histograms share one set of bucket bounds (kHistogramBoundsS, in seconds), chosen for a 100 ms
/// control period: 0.1 ms to 1 ms resolves the loop's lateness and the estimator, 1 ms to 50 ms
/// the solvers and the loop's duration (the budget is the period), 0.1 s to 1 s the GNSS fix to
/// command latency (fixes at 10 Hz) and missed deadlines of one to ten periods. Everything above
/// 1 s is only in `le="+Inf"`. Fixed bounds keep the series comparable across restarts and
/// let Prometheus aggregate and compute quantiles (histogram_quantile) over any window.

#include <array>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>

#include "hitch/control/controllers/agent_report.hpp"
#include "hitch/db/store_writer.hpp"
#include "hitch/http/http_server.hpp"
#include "hitch/http/stream_hub.hpp"
#include "hitch/runtime/runtime.hpp"
#include "telemetry_hub.hpp"

namespace hitch::app {

/// The other components' state at the time of the request (collected by the caller).
struct MetricsInputs {
  std::string version;               ///< hitch_build_info{version="..."} 1.
  double uptime_s = 0.0;             ///< hitch_uptime_seconds.
  runtime::RuntimeCounters runtime;  ///< hitch_loop_*, hitch_telemetry_dropped_total, ...
  db::WriterStats store;             ///< hitch_store_*.
  http::ServerStats http;            ///< hitch_http_*.
  http::StreamHubStats stream;       ///< hitch_stream_* (per_client is not exported).
};

/// Upper bounds of the buckets of every histogram of ServiceMetrics, s (le="+Inf" is implicit).
inline constexpr std::array<double, 13> kHistogramBoundsS = {
    0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0};

namespace detail {
inline constexpr std::size_t kBuckets = kHistogramBoundsS.size() + 1;  ///< With the overflow.
inline constexpr std::size_t kModes = 4;                               ///< runtime::Mode.
inline constexpr std::size_t kStates = 4;       ///< runtime::SupervisorState.
inline constexpr std::size_t kEventKinds = 11;  ///< runtime::EventKind.
inline constexpr std::size_t kStatuses = 7;     ///< control::SolveStatus.
inline constexpr std::size_t kAgents = control::kAgentCount;
inline constexpr std::size_t kFaults = runtime::fault::kCount;
inline constexpr std::size_t kSensors = 4;  ///< tractor_gnss, trailer_gnss, tractor_steer, ...

/// Non-cumulative bucket counts (the last: above the top bound); render() accumulates them.
struct BucketHistogram {
  std::array<std::uint64_t, kBuckets> counts{};
  double sum_s = 0.0;
  /// Non-finite values are not observed; values at a bound count in its bucket (le: <=).
  void observe(double value_s) noexcept;
};

/// The gauges of the newest sample.
struct LatestSample {
  bool valid = false;  ///< A sample was seen.
  runtime::Mode mode = runtime::Mode::kOff;
  runtime::SupervisorState state = runtime::SupervisorState::kInitialising;
  std::uint32_t faults = 0;
  double tractor_error_m = 0.0;
  double trailer_error_m = 0.0;
  std::array<double, kSensors> sensor_age_s{};
  runtime::LinkCounters link;
};

/// Everything accumulated: fixed-size, trivially copyable (render copies it under the lock).
/// Arrays are indexed by the enum values.
struct MetricsState {
  BucketHistogram lateness, loop_duration, gnss_to_command;
  BucketHistogram estimator_preparation, estimator_feedback;
  std::array<BucketHistogram, kAgents> solver_preparation, solver_feedback;
  std::array<std::uint64_t, kAgents> agent_reports{};  ///< > 0: the agent's series exist.
  std::array<std::array<std::uint64_t, kStatuses>, kAgents> solver_failures{};
  std::array<std::uint64_t, kAgents> fallbacks{};
  std::array<std::array<std::uint64_t, kStates>, kModes> samples{};
  std::array<std::uint64_t, kEventKinds> events{};
  std::array<std::uint64_t, kFaults> faults_raised{};
  LatestSample latest;
};
}  // namespace detail

class ServiceMetrics final : public TelemetryObserver {
 public:
  /// Counts the event by kind, and the raised fault bits of a kFaultRaised event. On the hub's
  /// thread; takes the metrics mutex briefly (shared with render(), never with the loop) and
  /// never allocates.
  void on_event(const runtime::RuntimeEvent& event) override;
  /// Histograms (loop lateness and duration, GNSS fix to command when >= 0, each agent's
  /// preparation and feedback, the estimator's when it ran), counters (samples by mode and
  /// state, solver results that did not succeed by agent and status, fallbacks by agent) and
  /// the latest sample's gauges. Same locking; never allocates (fixed arrays by enum value).
  void on_sample(const runtime::SampleTelemetry& sample) override;

  /// The whole exposition: build, uptime and loop counters of `in`, the accumulated families,
  /// then the store, HTTP and stream families of `in`. Every family is written (HELP and TYPE),
  /// but some series only exist once there is something to say: an agent's histograms and
  /// fallbacks after its first report, an (agent, status) failure counter after its first
  /// failure, the latest-sample gauges (mode, state, faults, errors, ages, CAN frames) after the
  /// first sample. hitch_samples_total counts the samples this observer saw
  /// (telemetry dropped by the loop is not in it; hitch_loop_samples_total is the loop's count).
  /// Thread-safe: copies the accumulated state under the mutex and formats after releasing it.
  [[nodiscard]] std::string render(const MetricsInputs& in) const;

 private:
  mutable std::mutex mutex_;
  detail::MetricsState state_;
};

}  // namespace hitch::app

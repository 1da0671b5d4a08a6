#pragma once
/// \file
/// The live stream (docs/api.md, "Live stream"): a telemetry observer that turns samples and
/// events into JSON messages and broadcasts them to the WebSocket clients. It runs on the
/// telemetry hub's thread; StreamHub::broadcast never waits for a socket, so a slow browser
/// only loses its own messages (counted, and it is told) and never delays the hub, the other
/// clients or, through the runtime's bounded queue, the control loop.

#include <atomic>
#include <cstdint>
#include <string>

#include "hitch/http/stream_hub.hpp"
#include "telemetry_hub.hpp"
#include "truth_source.hpp"

namespace hitch::app {

class RunRecorder;

struct LiveStreamOptions {
  double rate_hz = 10.0;       ///< Telemetry messages per second (at most one per sample).
  double loop_period_s = 0.1;  ///< The control period (the decimation counts samples).
};

class LiveStream final : public TelemetryObserver {
 public:
  /// `hub` and `recorder` (may be null) must outlive this.
  LiveStream(http::StreamHub& hub, LiveStreamOptions options, TruthSource truth,
             const RunRecorder* recorder);

  void on_event(const runtime::RuntimeEvent& event) override;
  void on_sample(const runtime::SampleTelemetry& sample) override;

  /// The hub's on_connect / on_disconnect: messages are built only while someone listens.
  void client_connected() noexcept { clients_.fetch_add(1); }
  void client_disconnected() noexcept { clients_.fetch_sub(1); }

  /// The telemetry message of one sample (public for tests). `storage_degraded` adds the
  /// service's own fault "storage_degraded" to the runtime's faults.
  [[nodiscard]] static std::string telemetry_message(const runtime::SampleTelemetry& sample,
                                                     const std::optional<TruePoses>& truth,
                                                     std::int64_t run_id, std::int64_t wall_unix_ms,
                                                     bool storage_degraded = false);
  /// The event message.
  [[nodiscard]] static std::string event_message(const runtime::RuntimeEvent& event,
                                                 std::int64_t run_id, std::int64_t wall_unix_ns);

 private:
  http::StreamHub& hub_;
  TruthSource truth_;
  const RunRecorder* recorder_;
  std::uint64_t every_samples_ = 1;  ///< One message every this many samples.
  std::int64_t monotonic_to_unix_ns_ = 0;
  std::atomic<int> clients_{0};
};

}  // namespace hitch::app

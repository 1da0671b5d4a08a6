#pragma once
/// \file
/// The on-vehicle runtime: a ControlLoop on its own fixed-rate thread against a CAN transport,
/// an independent watchdog thread, a request mailbox for other threads (mode switches,
/// engage/disengage) and the bounded lock-free telemetry and event queues.
///
/// Threads:
///   control loop  waits for frames until the next deadline (feeding them to the loop as they
///                 arrive, so receive timestamps are exact), runs the sample, sends the frames,
///                 pushes telemetry/events (try_enqueue: a full queue drops and counts).
///   watchdog      wakes every watchdog_timeout/4; when no sample completed for
///                 watchdog_timeout_s it sends the safe-state frames itself and flags the loop,
///                 whose supervisor then latches the safe state (kWatchdog).
/// Requests from other threads go through a single-producer queue guarded on the producer side
/// (the loop never takes a lock) and are applied at the next sample boundary; the caller waits
/// for the loop's answer (accepted, or refused with a reason) with a timeout.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "hitch/control/controllers/clock.hpp"
#include "hitch/runtime/control_loop.hpp"
#include "hitch/vio/transport.hpp"

namespace hitch::runtime {

/// The loop's answer to a request.
struct RequestResult {
  bool accepted = false;
  Refusal refusal = Refusal::kStopped;
  std::uint32_t faults = 0;  ///< Active faults when refused with kFaultActive.
  /// When refused with kNotOnPath or kPathComplete: where the vehicle is (SampleResult).
  PathFigures figures;
  Mode mode = Mode::kOff;  ///< After the request.
  SupervisorState state = SupervisorState::kInitialising;
};

/// Cumulative counters, readable from any thread.
struct RuntimeCounters {
  std::uint64_t samples = 0;
  std::uint64_t overruns = 0;           ///< Deadlines missed by more than a period (skipped).
  std::uint64_t telemetry_dropped = 0;  ///< Telemetry records lost to a full queue.
  std::uint64_t events_dropped = 0;
  std::uint64_t watchdog_trips = 0;
  std::uint64_t send_failures = 0;   ///< Command frames the transport refused.
  std::uint64_t receive_errors = 0;  ///< Receive calls that failed (not timeouts).
  double max_lateness_s = 0.0;
};

class Runtime {
 public:
  /// Builds the loop (validates `options`, std::invalid_argument). `transport` must outlive the
  /// runtime; `clock` (null: steady clock) times the solvers; `runner` runs two agents.
  Runtime(const RuntimeOptions& options, vio::CanTransport& transport,
          control::TaskRunner* runner = nullptr, const LoopHooks& hooks = {});
  ~Runtime();  ///< stop().
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  void start();  ///< Starts the two threads (once).
  void stop();   ///< Stops and joins them; the last sample's frames were sent. Idempotent.
  [[nodiscard]] bool running() const noexcept { return running_.load(); }

  /// Requests, applied at the next sample boundary. They wait up to `timeout` for the answer.
  RequestResult request_mode(Mode mode, std::chrono::milliseconds timeout = kRequestTimeout);
  RequestResult engage(std::chrono::milliseconds timeout = kRequestTimeout);
  RequestResult disengage(std::chrono::milliseconds timeout = kRequestTimeout);

  /// Consumer side of the queues (one consumer thread each). False when empty.
  bool pop_telemetry(SampleTelemetry& out);
  bool pop_event(RuntimeEvent& out);

  [[nodiscard]] RuntimeCounters counters() const noexcept;
  [[nodiscard]] Mode mode() const noexcept { return mode_.load(); }
  [[nodiscard]] SupervisorState state() const noexcept { return state_.load(); }
  [[nodiscard]] const RuntimeOptions& options() const noexcept { return loop_->options(); }
  [[nodiscard]] std::string_view transport_name() const noexcept { return transport_.name(); }
  /// Follow `path` from the next sample on (e.g. an uploaded trajectory). Refused with
  /// Refusal::kEngaged while guidance is engaged: only between runs or with guidance off. The
  /// reference trackers are built here, on the caller's thread (the loop allocates nothing).
  /// Throws std::invalid_argument for a null path.
  RequestResult request_path(std::shared_ptr<const control::Path> path,
                             std::chrono::milliseconds timeout = kRequestTimeout);
  /// The path the loop follows (as of the last accepted request_path()). Thread-safe.
  [[nodiscard]] std::shared_ptr<const control::Path> active_path() const;

  /// How the threads are scheduled: "normal", "SCHED_FIFO 50 (watchdog 51)", or why the
  /// configured real-time priority was refused. Valid after start().
  [[nodiscard]] const std::string& scheduling() const noexcept { return scheduling_; }

  static constexpr std::chrono::milliseconds kRequestTimeout{1000};

 private:
  struct Queues;
  struct Pending {
    std::uint64_t id = 0;
    std::optional<Mode> mode;
    Request request = Request::kNone;
    std::shared_ptr<PathSwitch> path_switch;  ///< Kept alive by the loop until it answers.
  };
  RequestResult submit(const Pending& pending, std::chrono::milliseconds timeout);
  void loop_thread();
  void watchdog_thread();
  void publish(const SampleResult& result, const SampleTelemetry& telemetry);

  vio::CanTransport& transport_;
  std::unique_ptr<control::Clock> clock_;
  std::unique_ptr<ControlLoop> loop_;
  std::unique_ptr<Queues> queues_;
  std::thread loop_worker_;
  std::thread watchdog_worker_;
  std::string scheduling_ = "normal";
  std::atomic<bool> running_{false};
  std::atomic<bool> stop_{false};

  std::mutex request_mutex_;       ///< Producer side only: one request in flight.
  mutable std::mutex path_mutex_;  ///< Guards active_path_ (never taken by the loop).
  std::shared_ptr<const control::Path> active_path_;
  std::uint64_t next_request_id_ = 1;
  std::atomic<std::uint64_t> answered_id_{0};
  RequestResult answer_;  ///< Written by the loop before answered_id_ (release).

  std::atomic<std::int64_t> last_sample_done_ns_{0};
  std::atomic<bool> watchdog_flag_{false};
  std::atomic<Mode> mode_{Mode::kOff};
  std::atomic<SupervisorState> state_{SupervisorState::kInitialising};

  std::atomic<std::uint64_t> samples_{0}, overruns_{0}, telemetry_dropped_{0}, events_dropped_{0},
      watchdog_trips_{0}, send_failures_{0}, receive_errors_{0};
  std::atomic<double> max_lateness_s_{0.0};
};

/// CLOCK_MONOTONIC now, ns (the transports' timestamp clock).
[[nodiscard]] std::int64_t monotonic_now_ns() noexcept;

}  // namespace hitch::runtime

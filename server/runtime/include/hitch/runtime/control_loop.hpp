#pragma once
/// \file
/// One control sample as a plain function call (acados/Crocoddyl style: the loop's thread,
/// clock and transport live in runtime.hpp; everything here runs on given times and frames):
///
///   frames in (on_frame) -> latest measurements -> moving horizon estimate -> references ->
///   path monitor (acquisition, off path, end of path) -> active NMPC structure -> safety
///   supervisor -> command frames out, telemetry, events.
///
/// All three structures are built at construction, so a mode switch allocates nothing; the new
/// structure is warm-started from the old one's plan (Controller::warm_start). run_sample() does
/// not allocate, lock, log, throw or do I/O (tests/runtime/test_runtime_no_allocation.cpp).

#include <array>
#include <atomic>
#include <functional>
#include <memory>
#include <optional>

#include "hitch/control/controllers/clock.hpp"
#include "hitch/control/controllers/nmpc_controllers.hpp"
#include "hitch/control/estimator/moving_horizon_estimator.hpp"
#include "hitch/control/path/horizon_reference.hpp"
#include "hitch/runtime/options.hpp"
#include "hitch/runtime/path_monitor.hpp"
#include "hitch/runtime/supervisor.hpp"
#include "hitch/runtime/telemetry.hpp"
#include "hitch/runtime/vehicle_link.hpp"

namespace hitch::runtime {

/// Injection points for tests (ros2_control-style fakes): a solver factory that wraps the real
/// solvers, e.g. to force failures. Null members: the configured solvers.
struct LoopHooks {
  /// Receives the configured solver factory and returns the one to use (e.g. a wrapper that
  /// makes solves fail on demand). Empty: the configured solvers.
  std::function<control::SolverFactory(control::SolverFactory)> wrap_solvers;
};

/// A new path with its reference trackers, built off the loop's thread (it allocates) by
/// make_path_switch(); the loop swaps it in at a sample boundary and leaves the old path and
/// trackers in the object, so that they are freed by the requester, not by the loop.
struct PathSwitch {
  std::shared_ptr<const control::Path> path;
  std::unique_ptr<control::BodyReferenceTracker> tractor;
  std::unique_ptr<control::BodyReferenceTracker> trailer;
  bool applied = false;  ///< Set by the loop when it took the new path.
};

/// What the loop's thread knows about this sample besides the frames.
struct SampleContext {
  std::int64_t scheduled_ns = 0;  ///< When the sample was due (CLOCK_MONOTONIC).
  std::int64_t started_ns = 0;    ///< Now.
  vio::BusState bus_state = vio::BusState::kErrorActive;
  bool watchdog_tripped = false;       ///< The watchdog fired since the last sample.
  bool send_failed = false;            ///< Some command frame of the previous sample was not sent.
  std::optional<Mode> requested_mode;  ///< Switch to this mode at this sample.
  Request request = Request::kNone;    ///< Engage / disengage.
  /// Follow this path from this sample on; refused (Refusal::kEngaged) while engaged.
  PathSwitch* path_switch = nullptr;
};

inline constexpr int kMaxEventsPerSample = 8;

struct SampleResult {
  CommandFrames frames;              ///< Send these now, in order.
  Refusal refusal = Refusal::kNone;  ///< For the request of this sample.
  /// With refusal kNotOnPath: the body outside the acquisition window; kPathComplete: the
  /// tractor at the end of the path.
  PathFigures figures;
  std::array<RuntimeEvent, kMaxEventsPerSample> events{};
  int event_count = 0;
};

class ControlLoop {
 public:
  /// Validates `options` (std::invalid_argument) and builds everything. `clock` times the
  /// solvers (may be null); `runner` runs the two agents of a structure (may be null).
  ControlLoop(const RuntimeOptions& options, const control::Clock* clock,
              control::TaskRunner* runner = nullptr, const LoopHooks& hooks = {});
  ~ControlLoop();
  ControlLoop(const ControlLoop&) = delete;
  ControlLoop& operator=(const ControlLoop&) = delete;

  /// A received frame (timestamp_ns = arrival, CLOCK_MONOTONIC).
  void on_frame(const vio::CanFrame& frame) noexcept { link_.on_frame(frame); }

  /// Runs one sample at `context.started_ns`; fills `telemetry` and returns the frames to send
  /// and the events. The result stays valid until the next call.
  const SampleResult& run_sample(const SampleContext& context, SampleTelemetry& telemetry) noexcept;

  /// Builds a path switch for `path` with this loop's reference options (allocates; call it
  /// on any thread but the loop's). Throws std::invalid_argument for a null path.
  [[nodiscard]] std::unique_ptr<PathSwitch> make_path_switch(
      std::shared_ptr<const control::Path> path) const;

  /// The frames of the safe state at the last measured angles (for the watchdog thread:
  /// thread-safe, reads only atomics and constants).
  [[nodiscard]] CommandFrames safe_frames() const noexcept;

  [[nodiscard]] Mode mode() const noexcept { return mode_; }
  [[nodiscard]] SupervisorState state() const noexcept { return supervisor_.state(); }
  [[nodiscard]] const VehicleLink& link() const noexcept { return link_; }
  [[nodiscard]] const RuntimeOptions& options() const noexcept { return options_; }
  /// The path being followed (the loop's thread only: a path switch replaces it).
  [[nodiscard]] const std::shared_ptr<const control::Path>& path() const noexcept { return path_; }
  [[nodiscard]] std::uint64_t samples() const noexcept { return index_; }

 private:
  control::Controller* active() noexcept;
  void switch_mode(Mode to, SampleResult& r, const SampleContext& c) noexcept;
  void estimate(const SampleContext& c, SampleTelemetry& t) noexcept;
  void add_event(SampleResult& r, const SampleContext& c, EventKind kind) noexcept;
  void switch_path(PathSwitch& s, SampleResult& r, const SampleContext& c) noexcept;

  RuntimeOptions options_;
  std::shared_ptr<const control::Path> path_;
  std::unique_ptr<vio::FieldFrame> field_;
  VehicleLink link_;
  Supervisor supervisor_;
  control::MovingHorizonEstimator estimator_;
  const control::Clock* clock_;
  std::array<std::unique_ptr<control::Controller>, 3> controllers_;
  control::ControllerOutput output_;
  Eigen::Matrix<double, 2, Eigen::Dynamic> handover_;
  std::unique_ptr<control::BodyReferenceTracker> tractor_tracker_;
  std::unique_ptr<control::BodyReferenceTracker> trailer_tracker_;
  control::HorizonReference tractor_ref_;
  control::HorizonReference trailer_ref_;
  PathMonitor monitor_;

  Mode mode_ = Mode::kOff;
  std::uint64_t index_ = 0;
  bool estimator_started_ = false;
  int warmup_samples_ = 0;
  /// > 0: estimate() restarted the estimator on fixes this far away (m), for this sample's event.
  double restart_distance_m_ = 0.0;
  bool estimator_ok_ = true;
  std::int64_t last_tractor_fix_ns_ = 0;
  std::int64_t last_trailer_fix_ns_ = 0;
  int consecutive_fallbacks_ = 0;
  std::uint32_t previous_faults_ = 0;
  bool engage_pending_ = false;  ///< options.engage_at_start, until the first engagement.
  /// The last engagement ended at the end of the path; until the next engagement or path switch.
  bool path_completed_ = false;
  PathFigures trip_figures_;  ///< The off-path figures of the current safe state.
  // The last measured angles, for the watchdog's safe frames.
  std::atomic<double> held_tractor_rad_{0.0};
  std::atomic<double> held_trailer_rad_{0.0};
  std::atomic<std::uint8_t> mode_code_{0};
  SampleResult result_;
};

}  // namespace hitch::runtime

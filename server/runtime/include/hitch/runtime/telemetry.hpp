#pragma once
/// \file
/// What leaves the control loop: one SampleTelemetry per sample and RuntimeEvents (mode
/// switches, engagement, faults, supervisor actions), both trivially copyable values pushed
/// into bounded lock-free single-producer queues. The loop never waits for a consumer: when a
/// queue is full the record is dropped and counted (RuntimeCounters::telemetry_dropped).

#include <cstdint>
#include <string_view>
#include <type_traits>

#include "hitch/control/controllers/agent_report.hpp"
#include "hitch/control/estimator/moving_horizon_estimator.hpp"
#include "hitch/control/types.hpp"
#include "hitch/runtime/options.hpp"
#include "hitch/runtime/path_monitor.hpp"
#include "hitch/runtime/supervisor.hpp"
#include "hitch/runtime/vehicle_link.hpp"

namespace hitch::runtime {

/// Points of each predicted horizon kept in a telemetry record (the first ones when N + 1 is
/// larger: the record has a fixed size so that the queue never allocates).
inline constexpr int kTelemetryHorizonPoints = 61;

/// One control sample as it happened. Times are CLOCK_MONOTONIC nanoseconds (the clock of the
/// transports' receive timestamps); ages and durations in seconds.
struct SampleTelemetry {
  std::uint64_t index = 0;            ///< Sample number since start.
  std::int64_t scheduled_ns = 0;      ///< When the sample was due.
  std::int64_t started_ns = 0;        ///< When the loop woke for it.
  std::int64_t commands_sent_ns = 0;  ///< When the last command frame was handed to the bus.
  double lateness_s = 0.0;            ///< started - scheduled.
  double loop_duration_s = 0.0;       ///< started -> commands sent.
  /// Tractor GNSS fix arrival -> steering command frame sent (the end-to-end latency), s;
  /// negative when no fix has arrived yet.
  double gnss_to_command_s = -1.0;
  double tractor_gnss_age_s = 0.0;  ///< At the start of the sample; +inf when never seen.
  double trailer_gnss_age_s = 0.0;
  double tractor_steer_age_s = 0.0;
  double trailer_feedback_age_s = 0.0;
  bool new_tractor_fix = false;  ///< A fix newer than the previous sample's was used.
  bool new_trailer_fix = false;

  Mode mode = Mode::kOff;
  SupervisorState state = SupervisorState::kInitialising;
  std::uint32_t faults = 0;       ///< Fault bits active this sample (fault::).
  std::uint32_t trip_faults = 0;  ///< Faults that caused the current safe state.
  bool steering = false;          ///< The command frames asked the actuators to steer.
  int consecutive_fallbacks = 0;  ///< Samples in a row with a solver fallback.

  control::State estimate = control::State::Zero();
  control::SlipParameters slip;
  control::SolveStatus estimator_status = control::SolveStatus::kNotRun;
  double estimator_preparation_s = 0.0;
  double estimator_feedback_s = 0.0;
  control::Input measured_steer_rad = control::Input::Zero();
  control::SteeringCommand command;  ///< The angles sent (held angles when not steering).
  control::Pose2 tractor_reference;  ///< First reference point of each body.
  control::Pose2 trailer_reference;
  /// Distance of the ESTIMATED body points to the path, m (the vehicle's truth is unknown here).
  double tractor_error_m = 0.0;
  double trailer_error_m = 0.0;
  /// Estimated yaw minus the path tangent at each body's projection, rad, in (-pi, pi].
  double tractor_heading_error_rad = 0.0;
  double trailer_heading_error_rad = 0.0;
  bool tractor_on_curve = false;
  bool trailer_on_curve = false;
  /// Tractor arc length travelled along the path since the trackers last acquired it, m: since
  /// the engagement while engaged (they re-acquire every sample while not engaged).
  double progress_m = 0.0;
  /// The tractor's progress along the path: from the path's start (done), to its end
  /// (remaining, NaN on a closed path) and the time that takes at the estimated speed.
  PathProgress path_progress;
  /// The last engagement ended at the end of the path (guidance handed the steering back);
  /// until the next engagement or path switch.
  bool path_complete = false;
  /// The off-path fault's figures when it tripped the current safe state (body kNone: it did
  /// not).
  PathFigures off_path;

  LinkCounters link;  ///< The vehicle link's frame counters after this sample (cumulative).

  control::AgentReports agents;
  double preparation_wall_s = 0.0;
  double feedback_wall_s = 0.0;
  int predicted_points = 0;  ///< Valid columns of the two arrays below.
  float predicted_tractor_m[kTelemetryHorizonPoints][2] = {};
  float predicted_trailer_m[kTelemetryHorizonPoints][2] = {};
};
// Fixed-size members only (Eigen fixed-size matrices, arrays): copying never allocates.

enum class EventKind : std::uint8_t {
  kStarted,          ///< The loop runs.
  kModeChanged,      ///< from_mode -> to_mode at a sample boundary.
  kStateChanged,     ///< from_state -> to_state (engage, disengage, safe state, recovery).
  kFaultRaised,      ///< `faults` newly active.
  kFaultCleared,     ///< `faults` no longer active.
  kRequestRefused,   ///< A request was refused; `refusal` says why.
  kPathChanged,      ///< A new path is followed from this sample on.
  kWatchdogTripped,  ///< The watchdog sent the safe state because the loop stalled.
  kStopped,          ///< The loop ended.
  /// The tractor reached the end of an open path: guidance hands the steering back (the
  /// state change to standby follows in the same sample); `figures` are the tractor's.
  kPathComplete,
  /// Not steering, a new GNSS fix was more than loop.estimator_restart_distance_m from the
  /// estimate (the vehicle was moved, or the receiver jumped): the estimator started again on
  /// the fixes and warms up before guidance may engage; `distance_m` says how far.
  kEstimatorRestarted,
};
[[nodiscard]] std::string_view to_string(EventKind kind) noexcept;

struct RuntimeEvent {
  std::uint64_t sample_index = 0;
  std::int64_t time_ns = 0;
  EventKind kind = EventKind::kStarted;
  Mode from_mode = Mode::kOff;
  Mode to_mode = Mode::kOff;
  SupervisorState from_state = SupervisorState::kInitialising;
  SupervisorState to_state = SupervisorState::kInitialising;
  std::uint32_t faults = 0;
  Refusal refusal = Refusal::kNone;
  /// kRequestRefused with kNotOnPath / kPathComplete: where the vehicle is; kFaultRaised and
  /// kStateChanged with fault::kOffPath: the off-path figures; kPathComplete: the tractor's.
  PathFigures figures;
  /// kStateChanged: the engagement ended at the end of the path (kEngaged -> kStandby).
  bool path_complete = false;
  /// kEstimatorRestarted: the larger distance of the two new fixes from the estimate, m.
  double distance_m = 0.0;
};
static_assert(std::is_trivially_copyable_v<RuntimeEvent>);

}  // namespace hitch::runtime

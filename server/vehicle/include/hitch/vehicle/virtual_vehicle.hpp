#pragma once
/// \file
/// The virtual vehicle: the plant simulator (control::PlantSimulator) as a CAN node that speaks
/// only frame bytes, so that the control runtime drives it exactly as it would drive the real
/// tractor and trailer (docs/virtual-vehicle.md).
///
/// Pure and time-driven: no clock, no thread, no socket. The caller passes the time in seconds
/// since the start (monotonic, non-decreasing) and moves frames between the vehicle and a
/// transport (run_virtual_vehicle() in vehicle_loop.hpp does it in real time; tests call the
/// methods directly).
///
/// Received (all only from addresses.controller; anything else is counted and ignored):
/// - Guidance System Command (0xAD00) to addresses.tractor_steering: status kIntendedToSteer with
///   a curvature kappa sets the front-wheel target delta_t = atan(kappa L_t); any other status
///   holds the present actual angle.
/// - Trailer Steering Command (0xFF50, rolling counter + CRC through a vio::E2eChecker): kSteer
///   follows the angle; kHold, kDisengaged (and kNotAvailable) hold the present actual angle.
/// - Controller Heartbeat (0xFF53, E2E-checked): refreshes "controller alive"; standby with the
///   reason vio::kReasonPathComplete (guidance handed the steering back at the end of the path)
///   makes the driver stop, as below, until a heartbeat says engaged again.
/// The actuators move to their targets through the scenario's saturation, lag and rate limit.
///
/// Sent (see poll_frames()): both GNSS positions, Guidance Machine Info, Trailer Steering
/// Feedback and the Tractor Steering Angle sensor frame, at the configured rates.
///
/// Safety behaviour: under the operator lockout (set_operator_lockout, e.g. the cab's switch)
/// both steering axes hold and ignore commands; machine info reports the lockout. Once the
/// controller has been silent for command_timeout_s both axes hold and the vehicle decelerates
/// at stop_deceleration_mps2 to standstill; when valid frames return it accelerates back to the
/// scenario speed and applies the new commands. When guidance hands the steering back at the end
/// of the path, the driver stops the same way (steering held by the standby commands,
/// decelerating at stop_deceleration_mps2 to standstill) and drives on once guidance engages
/// again. Before the controller's first frame the operator drives straight on at the scenario
/// speed.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "hitch/control/metrics/metrics.hpp"
#include "hitch/control/path/path.hpp"
#include "hitch/control/sim/plant.hpp"
#include "hitch/vehicle/vehicle_counters.hpp"
#include "hitch/vehicle/virtual_vehicle_options.hpp"
#include "hitch/vio/can_frame.hpp"
#include "hitch/vio/e2e.hpp"
#include "hitch/vio/geodesy.hpp"
#include "hitch/vio/proprietary.hpp"

namespace hitch::vehicle {

/// What drives the tractor's front wheels.
enum class TractorSteerMode : std::uint8_t {
  kManual,  ///< No guidance command yet: the operator keeps the wheels straight.
  kGuided,  ///< Following kIntendedToSteer guidance commands.
  kHold,    ///< Holding the angle (not intended to steer, lockout, controller silent).
};

/// The steering targets in effect, rad (+ left). Targets are the commanded angles before the
/// actuator's saturation; while holding, the angle that is held.
struct VehicleSteering {
  TractorSteerMode tractor_mode = TractorSteerMode::kManual;
  double tractor_target_rad = 0.0;
  /// Mode in effect, as reported in the feedback: kDisengaged before the first command or when
  /// commanded so (the angle is held), kSteer, or kHold (commanded, lockout, controller silent).
  vio::TrailerSteerMode trailer_mode = vio::TrailerSteerMode::kDisengaged;
  double trailer_target_rad = 0.0;
};

/// One virtual vehicle. Not thread-safe: one thread at a time calls on_frame(), advance(),
/// poll_frames() and reads the accessors (e.g. the loop's thread, then after joining it anyone);
/// only set_operator_lockout()/operator_lockout() may be called from any thread.
class VirtualVehicle {
 public:
  /// Most frames one poll_frames() call returns (two GNSS, machine info, two feedback frames).
  static constexpr std::size_t kMaxFramesPerPoll = 5;

  /// Validates `options` (std::invalid_argument, see VirtualVehicleOptions::validate) and places
  /// the vehicle on the path at options.start_s_m at time 0. Allocates; nothing else does
  /// beyond the metrics' amortised growth.
  explicit VirtualVehicle(const VirtualVehicleOptions& options);
  VirtualVehicle(const VirtualVehicle&) = delete;
  VirtualVehicle& operator=(const VirtualVehicle&) = delete;

  /// Consumes one received frame at time `now_s` (s since start): first advance(now_s), so the
  /// ticks before its arrival run with the previous commands, then the frame is checked and
  /// applied from the next tick on. No allocation, no I/O.
  void on_frame(const vio::CanFrame& frame, double now_s) noexcept;

  /// Integrates the plant in whole tick_s steps up to now_s (the plant time then is the last
  /// tick at or before now_s; a now_s in the past or not finite does nothing). Per tick: the
  /// speed moves by at most stop_deceleration_mps2 * tick_s towards the scenario speed (the
  /// controller alive, or not heard yet) or 0 (silent, or stopped at the end of the path), then
  /// PlantSimulator::step with the targets in effect.
  void advance(double now_s) noexcept;

  /// Advances to now_s, then writes the frames due at now_s into `out` and returns how many:
  /// - every gnss_period_s: Position Rapid Update from tractor_gnss (P_t) and from trailer_gnss
  ///   (P_i), from one PlantSimulator::measure() (so the sensor noise stream depends only on the
  ///   GNSS rate), east/north to WGS84 about field_origin; at the same instant one tracking
  ///   sample of the true errors is taken while the tractor is guided;
  /// - every machine_info_period_s: Guidance Machine Info from tractor_steering to all
  ///   (estimated curvature tan(measured delta_t) / L_t, mechanical lockout, readiness ready,
  ///   input position correct, remote engage on; limit status "operator limited" under lockout);
  /// - every feedback_period_s: Trailer Steering Feedback from trailer_steering (measured
  ///   delta_i, mode in effect, at_limit, manual_override under lockout) and, if enabled,
  ///   Tractor Steering Angle (status ok) from steering_angle_sensor, with rolling counters.
  /// Measured angles = actual angle now + the bias and noise of the latest measure(). Schedules
  /// are k * period; a late call emits each group once and skips the missed instants. A group
  /// that does not fit into `out` stays due (pass kMaxFramesPerPoll). No frame whose encoding
  /// failed is ever returned. No allocation except the metrics' amortised growth, no I/O.
  std::size_t poll_frames(double now_s, std::span<vio::CanFrame> out) noexcept;

  /// The simulation's driver brings the vehicle to another path (e.g. one just activated in the
  /// guidance system): the tractor is placed at `start_s_m` (m, clamped onto the path) aligned
  /// with it, the trailer straight behind, both steering angles at 0; the true errors and
  /// progress are measured against `path` from here on (progress restarts at 0), and the driver
  /// drives straight on at the scenario speed until guidance steers again (a stop at the end
  /// of the previous path is cleared). Time, counters, the controller link and the metrics so
  /// far are kept. Allocates nothing but the shared path. Throws std::invalid_argument for a null
  /// path or a non-finite start_s_m (nothing changes then).
  void relocate(std::shared_ptr<const control::Path> path, double start_s_m);

  /// The operator's lockout switch. Callable from any thread and from a signal handler's flag
  /// consumer; takes effect at the next on_frame()/advance().
  void set_operator_lockout(bool active) noexcept {
    lockout_.store(active, std::memory_order_relaxed);
  }
  [[nodiscard]] bool operator_lockout() const noexcept {
    return lockout_.load(std::memory_order_relaxed);
  }

  /// Vehicle time: the plant's, i.e. the last integrated tick, s.
  [[nodiscard]] double time_s() const noexcept;
  /// The true plant state (pose, actual steering angles, slip).
  [[nodiscard]] const control::PlantState& plant_state() const noexcept { return plant_.state(); }
  /// Current longitudinal speed command, m/s (the plant moves at mu times it).
  [[nodiscard]] double speed_mps() const noexcept { return speed_mps_; }
  [[nodiscard]] const VehicleSteering& steering() const noexcept { return steering_; }
  /// True while a valid controller frame is at most command_timeout_s old at time_s().
  [[nodiscard]] bool controller_alive() const noexcept;
  /// True while the tractor follows kIntendedToSteer commands (tracking samples are taken).
  [[nodiscard]] bool guided() const noexcept;
  /// True from a heartbeat "standby, path complete" until one that says engaged: the driver
  /// stops at the end of the path (the speed goes to 0).
  [[nodiscard]] bool stopped_at_path_end() const noexcept { return stopped_at_end_; }
  [[nodiscard]] const VehicleCounters& counters() const noexcept { return counters_; }
  /// The E2E checker's own totals (per status) for the trailer command and heartbeat.
  [[nodiscard]] const vio::E2eCounts& e2e_counts() const noexcept { return e2e_.counts(); }
  /// True distance driven along the path by the tractor since the start, m (the foot of its
  /// rear-axle centre on the path; negative if it went backwards along it).
  [[nodiscard]] double progress_m() const noexcept { return progress_m_; }
  /// progress_m() / path length.
  [[nodiscard]] double laps() const noexcept;
  /// The foot on the path of the TRUE tractor rear-axle centre / trailer axle centre at
  /// time_s() (projected every tick within 2 m back and 6 m ahead of the previous foot): its
  /// distance_m is the body's TRUE Euclidean tracking error, m, its point the path point
  /// (curvature for the straight/curved split).
  [[nodiscard]] const control::PathProjection& tractor_truth() const noexcept {
    return tractor_truth_.last;
  }
  [[nodiscard]] const control::PathProjection& trailer_truth() const noexcept {
    return trailer_truth_.last;
  }
  [[nodiscard]] const control::Path& path() const noexcept { return *path_; }
  [[nodiscard]] const VirtualVehicleOptions& options() const noexcept { return options_; }

  /// The TRUE tracking errors of the guided samples in the `hitch sim --json` shape: controller
  /// and solver "unknown" (the vehicle does not know the controller's structure), the scenario
  /// name and seed, and the metrics (samples, errors; no timing, no estimator). Allocates.
  [[nodiscard]] control::RunSummary summary() const;

 private:
  /// Tolerance of time comparisons, s: keeps k * 0.1 "due" at now = k * 0.1 despite rounding.
  static constexpr double kTimeEpsilonS = 1e-9;
  /// Nearest-point tracking of one true body point along the path.
  struct TruthTrack {
    double s_hint_m = 0.0;
    control::PathProjection last;
  };

  /// A decoded steering command: counts it, refreshes "controller alive", and returns whether
  /// to apply it (false when malformed or under the operator lockout).
  bool accept_command(bool decoded_ok, double now_s, std::uint64_t& applied_counter) noexcept;
  void handle_guidance(const vio::CanFrame& frame, double now_s) noexcept;
  void handle_trailer(const vio::CanFrame& frame, double now_s) noexcept;
  void handle_heartbeat(const vio::CanFrame& frame, double now_s) noexcept;
  /// False (and counted) unless the E2E checker accepts the frame.
  bool e2e_accept(const vio::CanFrame& frame) noexcept;
  void mark_alive(double now_s) noexcept;
  void hold_tractor() noexcept;
  void hold_trailer(vio::TrailerSteerMode reported) noexcept;
  void apply_safety(double tick_end_s) noexcept;
  void project_truth() noexcept;
  /// Places the plant at `start_s_m` of path_ (aligned, trailer behind) and the truth tracks
  /// there.
  void place_at(double start_s_m) noexcept;
  [[nodiscard]] bool due(std::int64_t index, double period_s, double now_s) const noexcept;
  [[nodiscard]] static std::int64_t next_index(double period_s, double now_s) noexcept;
  std::size_t emit_gnss(std::span<vio::CanFrame> out) noexcept;
  std::size_t emit_machine_info(std::span<vio::CanFrame> out) noexcept;
  std::size_t emit_feedback(std::span<vio::CanFrame> out) noexcept;
  void take_tracking_sample() noexcept;
  [[nodiscard]] double measured_steer_rad(int axis) const noexcept;

  VirtualVehicleOptions options_;
  std::shared_ptr<const control::Path> path_;
  vio::FieldFrame field_;
  control::PlantSimulator plant_;
  vio::E2eChecker e2e_;
  control::MetricsAccumulator metrics_;
  vio::RollingCounter feedback_counter_;
  vio::RollingCounter angle_counter_;
  std::atomic<bool> lockout_{false};

  VehicleSteering steering_;
  VehicleCounters counters_;
  bool heard_controller_ = false;
  bool silent_ = false;          ///< Timed out (holding, stopping) since the last valid frame.
  bool stopped_at_end_ = false;  ///< Guidance handed back at the end of the path: stopping.
  double last_valid_s_ = 0.0;
  std::int64_t ticks_ = 0;
  double speed_mps_ = 0.0;
  TruthTrack tractor_truth_;
  TruthTrack trailer_truth_;
  double progress_m_ = 0.0;
  /// Measured minus actual steering angle (bias + noise) of the latest measure(), rad.
  std::array<double, 2> steer_error_rad_{0.0, 0.0};
  std::int64_t next_gnss_ = 0;  ///< Index k of the next instant k * period of each schedule.
  std::int64_t next_machine_info_ = 0;
  std::int64_t next_feedback_ = 0;
};

}  // namespace hitch::vehicle

#pragma once
/// \file
/// Typed options of the on-vehicle control runtime (loop, supervisor, vehicle link), validated
/// once at start-up. Every default here is documented in docs/configuration.md and in
/// deploy/hitch.example.toml; the configuration file maps onto these structs one to one.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>

#include "hitch/control/controllers/nmpc_controllers.hpp"
#include "hitch/control/estimator/mhe_options.hpp"
#include "hitch/control/path/path.hpp"
#include "hitch/vio/codec.hpp"
#include "hitch/vio/geodesy.hpp"

namespace hitch::runtime {

/// What the runtime steers with: one of the three NMPC structures, or nothing.
enum class Mode : std::uint8_t { kOff = 0, kCentralized, kDecentralized, kDistributed };

/// "off", "centralized", "decentralized", "distributed".
[[nodiscard]] std::string_view to_string(Mode mode) noexcept;
/// Inverse of to_string; nullopt for anything else.
[[nodiscard]] std::optional<Mode> parse_mode(std::string_view name) noexcept;
/// The structure of a controlling mode; nullopt for kOff.
[[nodiscard]] std::optional<control::ControllerStructure> structure_of(Mode mode) noexcept;
[[nodiscard]] Mode mode_of(control::ControllerStructure structure) noexcept;

/// Where the measured tractor front-wheel angle delta_t comes from.
enum class TractorAngleSource : std::uint8_t {
  /// The estimated curvature of ISO 11783-7 Guidance Machine Info: delta_t = atan(kappa L_t).
  kMachineInfo,
  /// hitch's proprietary TractorSteeringAngle frame (0xFF52) from an add-on angle sensor.
  kAngleSensor,
};
[[nodiscard]] std::string_view to_string(TractorAngleSource source) noexcept;
[[nodiscard]] std::optional<TractorAngleSource> parse_tractor_angle_source(
    std::string_view name) noexcept;

/// The fixed-rate loop.
struct LoopOptions {
  /// Control period, s. It is also the controllers' and the estimator's sample time Ts (the
  /// models are discretised at it), so it replaces controller.horizon.dt_s. In (0.01, 1].
  double period_s = 0.1;
  /// Shift the loop's phase (slowly, at most phase_step_s per sample) so that a sample starts
  /// gnss_phase_s after the tractor GNSS fix arrives. GNSS receivers publish at a fixed rate
  /// (10 Hz); without alignment the fix used is on average half a period (50 ms) old.
  bool align_to_gnss = true;
  /// Target delay of a sample after the tractor fix, s; in [0, period). Long enough for the
  /// trailer fix and the steering feedback of the same instant to arrive too.
  double gnss_phase_s = 0.002;
  double phase_step_s = 0.002;  ///< Largest phase correction per sample, s; in [0, period/10].
  /// Samples the estimator runs on live measurements before guidance may engage (its window
  /// fills and the yaw estimates converge). >= 1.
  int estimator_warmup_samples = 12;
  /// While not steering, a new GNSS fix farther than this from the estimate starts the
  /// estimator again on the fixes (a vehicle moved between runs, or brought to another field,
  /// is then found where it is instead of being explained by its old window); guidance may
  /// engage again after the warm-up. Not while engaged: there a jump is the supervisor's
  /// business. m; finite, in (0.5, 1000]. The default is 20 samples of driving at 1 m/s and
  /// 50 times the GNSS noise.
  double estimator_restart_distance_m = 2.0;
  /// Capacity of the bounded telemetry queue (samples) and of the event queue. A consumer that
  /// lags loses the newest records and the loss is counted. >= 16.
  std::size_t telemetry_capacity = 4096;
  std::size_t event_capacity = 1024;
  /// 0: normal scheduling. 1..98: the loop thread runs SCHED_FIFO at this priority and the
  /// watchdog one above it (so that it can pre-empt a runaway loop). Needs CAP_SYS_NICE or an
  /// RLIMIT_RTPRIO at least this high (systemd LimitRTPRIO=); when refused the runtime keeps
  /// normal scheduling and Runtime::scheduling() says why (the service logs it).
  int realtime_priority = 0;
  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// The safety supervisor's limits (docs/safety.md describes every reaction).
struct SupervisorOptions {
  double max_gnss_age_s = 0.3;      ///< Either GNSS fix older than this: fault. > 0.
  double max_feedback_age_s = 0.3;  ///< Trailer feedback or tractor angle older: fault. > 0.
  /// Samples in a row on which a solver may fail while its shifted plan is sent; one more and
  /// the supervisor goes to the safe state. >= 0.
  int max_fallback_samples = 3;
  /// The independent watchdog sends the safe state itself when the loop has not completed a
  /// sample for this long, s. > period.
  double watchdog_timeout_s = 0.2;
  /// Rejected protected frames (bad CRC, repeated or stale counter) tolerated within
  /// e2e_window_s; more is a fault. Lost frames (counter gaps) are not errors. >= 0.
  int max_e2e_errors = 5;
  double e2e_window_s = 1.0;  ///< > 0.
  /// Off the path (fault::kOffPath): while engaged, either body's estimated distance from the
  /// path beyond max_cross_track_m (m, in (0, 100]) or its heading error beyond
  /// max_heading_error_rad (rad, in (0, pi]), for at least off_path_confirm_s (s, in [0, 10]).
  /// 1 m: a third of a 3 m pass spacing, so that the implement never reaches the neighbouring
  /// pass (at 1 m/s it moves at most 0.6 m more in the confirmation time and the last period),
  /// and well above the wet-grass errors (a few cm, up to 0.44 m on 4 m bulb turns). 45 deg:
  /// more than twice the largest heading error of wet-grass tracking on those turns (20 deg,
  /// docs/safety.md), half the 90 deg of a body driving across the path. 0.5 s: a GNSS outlier
  /// moves the estimate for a sample or two; five samples in a row are no outlier.
  double max_cross_track_m = 1.0;
  double max_heading_error_rad = control::deg_to_rad(45.0);
  double off_path_confirm_s = 0.5;
  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// Everything the runtime needs. validate() checks every field and the combinations.
struct RuntimeOptions {
  /// Horizon, weights, limits, solver of the three structures (all are built at start-up, so
  /// that a mode switch allocates nothing). controller.structure is not used: see initial_mode.
  control::ControllerOptions controller;
  Mode initial_mode = Mode::kCentralized;
  /// The moving horizon estimator (sample_time_s is replaced by loop.period_s).
  control::MheOptions estimator;
  /// Nominal forward speed v of the models and the reference, m/s (the operator drives; the
  /// speed is not on the bus in this design). > 0.
  double speed_mps = 1.0;
  /// Space the horizon's reference points mu_hat v Ts apart, with the estimated longitudinal
  /// slip mu_hat, so that they are where the vehicle can be at each step (true, the default), or
  /// v Ts apart (false: then they run ahead by (1 - mu) v Ts per step and pull the vehicle
  /// inwards on curves).
  bool reference_spacing_from_slip = true;
  /// The path to follow in field east/north metres; null = the default figure-8
  /// (control::make_figure_eight()).
  std::shared_ptr<const control::Path> path;
  vio::GeodeticPoint field_origin = vio::kDefaultFieldOrigin;
  vio::BusAddresses addresses;
  TractorAngleSource tractor_angle_source = TractorAngleSource::kMachineInfo;
  /// Engage guidance as soon as the supervisor allows it (after the estimator warm-up),
  /// without an explicit request. The embedded simulation turns it on; on a vehicle an
  /// operator (or fleet tool) engages explicitly.
  bool engage_at_start = false;
  /// The acquisition window (docs/safety.md, "The path"): an engagement is refused unless both
  /// bodies' estimated distance from the path is at most acquisition_max_cross_track_m (m, in
  /// (0, supervisor.max_cross_track_m)) and their heading error at most
  /// acquisition_max_heading_rad (rad, in (0, supervisor.max_heading_error_rad)), at their
  /// heading-aware projections. 0.5 m and 20 deg: the NMPC pulls in an offset of that size
  /// within a few metres without saturating the steering, and an engagement inside the window
  /// is clear of the off-path limits by half of them (a GNSS outlier at the engagement cannot
  /// trip it).
  double acquisition_max_cross_track_m = 0.5;
  double acquisition_max_heading_rad = control::deg_to_rad(20.0);
  /// The end of an open path: once the tractor's projection is within this arc length of the
  /// end (m, in [0, 10]; past the end counts as 0), guidance hands the steering back
  /// (path_complete, standby). 0.1 m: what the tractor travels in one 0.1 s period at 1 m/s,
  /// so the hand-back is in the last sample before the end point.
  double path_end_tolerance_m = 0.1;
  LoopOptions loop;
  SupervisorOptions supervisor;
  /// Throws std::invalid_argument naming the field (e.g. "loop.period_s must be in (0.01, 1]").
  void validate() const;
};

}  // namespace hitch::runtime

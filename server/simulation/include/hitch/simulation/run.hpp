#pragma once
/// \file
/// One whole simulated run of the shipped loop (lockstep.hpp) with the paper's metrics: what
/// `hitch sim`, `hitch compare` and `hitch bench` report.
///
/// The run engages at start (SimulationOptions::engage_at_start) once the supervisor allows it
/// (the estimator starts from the first GNSS fixes, aligned with the line trailer -> tractor,
/// and warms up for loop.estimator_warmup_samples samples), then drives until one of:
/// - laps completed: on a closed path, the vehicle's TRUE progress reached laps * length;
/// - path complete: on an open path, guidance handed the steering back at its end (the loop's
///   path_complete event; the normal end of a field job);
/// - disengaged: the supervisor left kEngaged after having engaged for any other reason (a
///   fault and the safe state, ...): state, faults and events say why;
/// - path end: on an open path, the tractor's TRUE rear-axle centre ran more than
///   kRunawayPastEndM past the path's end point while guidance was still engaged (guidance failed
///   to hand back; beyond the end the error is the distance to that point, not a tracking error);
/// - sample cap: sample_cap(options) samples ran (also when guidance never engaged).
///
/// Table I comes from the vehicle's TRUE errors, Table II from the loop's agent reports, the
/// estimator statistics from its estimate against the truth, all over the engaged samples; on an
/// open path without the samples whose tractor is past the end point (their "error" is the
/// distance along the path to it, up to the hand-back tolerance).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "hitch/control/metrics/metrics.hpp"
#include "hitch/runtime/telemetry.hpp"
#include "hitch/simulation/lockstep.hpp"

namespace hitch::simulation {

/// Receives every sample of a run (warm-up included), e.g. to write CSV. Called on the
/// caller's thread, after the sample's commands reached the vehicle.
class SampleObserver {
 public:
  virtual ~SampleObserver() = default;
  /// `telemetry`: what the loop reported; `truth`: the vehicle at the sample's instant.
  virtual void on_sample(const runtime::SampleTelemetry& telemetry, const VehicleTruth& truth) = 0;
};

/// How a run ended (see the file comment).
enum class RunEnd : std::uint8_t {
  kLapsCompleted,
  kPathComplete,
  kDisengaged,
  kPathEnd,
  kSampleCap
};
/// "laps_completed", "path_complete", "disengaged", "path_end", "sample_cap".
[[nodiscard]] std::string_view to_string(RunEnd end) noexcept;

struct SimulationResult {
  /// Tables I and II and the estimator over the engaged samples; controller, solver, scenario
  /// and seed from the options. metrics.samples counts the engaged samples.
  control::RunSummary summary;
  RunEnd end = RunEnd::kSampleCap;
  std::int64_t samples = 0;             ///< Samples run, warm-up included.
  std::int64_t engaged_at_sample = -1;  ///< Index of the first engaged sample; -1: never.
  /// The supervisor at the last sample: its state, the faults active then and those that
  /// caused a safe state (runtime::fault bits).
  runtime::SupervisorState final_state = runtime::SupervisorState::kInitialising;
  std::uint32_t final_faults = 0;
  std::uint32_t trip_faults = 0;
  /// Every event of the run in order (mode, state, faults, refusals, path events); those of
  /// the last sample say why a kDisengaged run ended.
  std::vector<runtime::RuntimeEvent> events;
  double progress_m = 0.0;  ///< The vehicle's TRUE progress along the path since the start, m.
  double laps = 0.0;        ///< progress_m / path length.
  std::uint64_t frames_to_controller = 0;  ///< Frames delivered, after the filter.
  std::uint64_t frames_to_vehicle = 0;
  [[nodiscard]] bool engaged() const noexcept { return engaged_at_sample >= 0; }
};

/// How far the tractor may run past the end of an open path while still engaged before the run
/// is stopped as a failure to hand back (RunEnd::kPathEnd), m.
inline constexpr double kRunawayPastEndM = 1.0;

/// Runs one simulation. Validates `options` (std::invalid_argument naming the field; also when
/// runtime.initial_mode is off: nothing would steer). `clock` times the solvers (null: all
/// times 0, e.g. for bit-identical runs in tests); `runner` runs the two agents of a structure
/// (null: one after the other); `observer` (may be null) sees every sample; `hooks` as
/// runtime::ControlLoop's.
[[nodiscard]] SimulationResult run_simulation(const SimulationOptions& options,
                                              const control::Clock* clock,
                                              SampleObserver* observer = nullptr,
                                              control::TaskRunner* runner = nullptr,
                                              const runtime::LoopHooks& hooks = {});

/// One line on how the run ended, e.g. "laps completed (1.00 laps)", "sample cap of 4000
/// reached before guidance engaged", "guidance stopped after 812 engaged samples: engaged ->
/// safe_state (faults: tractor_gnss_stale; events: state_changed, fault_raised)".
[[nodiscard]] std::string describe_end(const SimulationResult& result);

}  // namespace hitch::simulation

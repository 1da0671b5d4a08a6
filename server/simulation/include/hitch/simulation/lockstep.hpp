#pragma once
/// \file
/// The shipped control loop (runtime::ControlLoop) and the virtual vehicle
/// (vehicle::VirtualVehicle) in lockstep on simulated time, exchanging real CAN frame bytes:
/// the loop `hitch serve` runs, as fast as the machine goes and deterministic for a seed.
///
/// Time is simulated, in seconds since the start, and events happen in this order:
/// - the vehicle ticks every vehicle.tick_s (10 ms); after each tick t it emits the frames due
///   (GNSS at 10 Hz on the period boundaries, machine info, steering feedback), stamped t, and
///   they reach the loop at once (ControlLoop::on_frame);
/// - sample k (k = 1, 2, ...) runs at k * loop.period_s + loop.gnss_phase_s, i.e. shortly after
///   the GNSS fixes of that period boundary, as the runtime's phase alignment places it on the
///   vehicle; its context's scheduled and started times are that instant (no lateness);
/// - its command frames reach the vehicle command_delay_s (1 ms) later, after the vehicle's
///   ticks up to then.
/// No thread, socket or clock of its own: the solver-timing clock and the agents' runner are
/// passed to the ControlLoop as the runtime does.

#include <cstdint>

#include "hitch/control/controllers/clock.hpp"
#include "hitch/control/controllers/task_runner.hpp"
#include "hitch/control/sim/plant.hpp"
#include "hitch/runtime/control_loop.hpp"
#include "hitch/simulation/options.hpp"
#include "hitch/vehicle/virtual_vehicle.hpp"

namespace hitch::simulation {

/// What only the simulation knows: the vehicle's TRUE state at a sample (its last tick at or
/// before the sample instant, i.e. the instant of the GNSS fixes the sample used).
struct VehicleTruth {
  double time_s = 0.0;                                ///< Vehicle time, s since the start.
  control::State state = control::State::Zero();      ///< True poses, field frame (m, rad).
  control::Input steer_rad = control::Input::Zero();  ///< Actual actuator angles, rad.
  control::SlipParameters slip;                       ///< True slip parameters.
  /// TRUE Euclidean errors: distance of the tractor rear-axle centre and of the trailer axle
  /// centre to the nearest point of the path, m (VirtualVehicle::tractor_truth()).
  double tractor_error_m = 0.0;
  double trailer_error_m = 0.0;
  /// The nearest path point is on a curve (|curvature| > control::kCurvedThresholdPerM).
  bool tractor_on_curve = false;
  bool trailer_on_curve = false;
  double progress_m = 0.0;  ///< True distance along the path since the start, m.
  bool guided = false;      ///< The tractor follows the loop's guidance commands.
};

/// The truth of `vehicle` now.
[[nodiscard]] VehicleTruth truth_of(const vehicle::VirtualVehicle& vehicle) noexcept;

/// One control loop and one virtual vehicle. Not thread-safe; not copyable.
class LockstepSimulation {
 public:
  /// Validates `options` (std::invalid_argument naming the field) and builds the loop (with
  /// `clock` timing the solvers, `runner` running the two agents of a structure, `hooks` for
  /// tests; each may be null/empty) and the vehicle at time 0. Allocates.
  explicit LockstepSimulation(const SimulationOptions& options,
                              const control::Clock* clock = nullptr,
                              control::TaskRunner* runner = nullptr,
                              const runtime::LoopHooks& hooks = {});
  LockstepSimulation(const LockstepSimulation&) = delete;
  LockstepSimulation& operator=(const LockstepSimulation&) = delete;

  /// Advances one loop period: the vehicle's ticks up to the next sample instant, the sample
  /// with `context` (its requests, bus state and path switch; its times are set here) into
  /// `telemetry`, then the command frames to the vehicle. Returns the loop's result (valid
  /// until the next call). No allocation beyond the filter's and the vehicle's own.
  const runtime::SampleResult& step(const runtime::SampleContext& context,
                                    runtime::SampleTelemetry& telemetry);

  [[nodiscard]] runtime::ControlLoop& loop() noexcept { return loop_; }
  [[nodiscard]] const runtime::ControlLoop& loop() const noexcept { return loop_; }
  [[nodiscard]] vehicle::VirtualVehicle& vehicle() noexcept { return vehicle_; }
  [[nodiscard]] const vehicle::VirtualVehicle& vehicle() const noexcept { return vehicle_; }
  /// The vehicle's truth at the last sample (at time 0 before the first).
  [[nodiscard]] const VehicleTruth& truth() const noexcept { return truth_; }
  /// The period boundary of the last sample, s (the sample ran gnss_phase_s later); 0 before.
  [[nodiscard]] double time_s() const noexcept { return time_s_; }
  /// Samples run so far.
  [[nodiscard]] std::int64_t samples() const noexcept { return samples_; }
  /// Frames delivered (after the filter) to the loop and to the vehicle so far.
  [[nodiscard]] std::uint64_t frames_to_controller() const noexcept { return to_controller_; }
  [[nodiscard]] std::uint64_t frames_to_vehicle() const noexcept { return to_vehicle_; }
  /// Replaces the frame filter (empty: none).
  void set_filter(FrameFilter filter) { options_.filter = std::move(filter); }
  [[nodiscard]] const SimulationOptions& options() const noexcept { return options_; }

 private:
  /// Ticks the vehicle through every tick instant at or before until_s, delivering its frames.
  void tick_until(double until_s);

  SimulationOptions options_;
  runtime::ControlLoop loop_;
  vehicle::VirtualVehicle vehicle_;
  VehicleTruth truth_;
  std::int64_t next_tick_ = 1;  ///< Index j of the next vehicle tick, at j * tick_s.
  std::int64_t samples_ = 0;
  double time_s_ = 0.0;
  std::uint64_t to_controller_ = 0;
  std::uint64_t to_vehicle_ = 0;
};

}  // namespace hitch::simulation

#pragma once
/// \file
/// Options of a lockstep simulation (lockstep.hpp, run.hpp): the on-vehicle runtime's options,
/// the virtual vehicle's, the path both follow, how far to drive and a frame filter for tests.

#include <cstdint>
#include <functional>
#include <memory>

#include "hitch/control/path/path.hpp"
#include "hitch/runtime/options.hpp"
#include "hitch/vehicle/virtual_vehicle_options.hpp"
#include "hitch/vio/can_frame.hpp"

namespace hitch::simulation {

/// Which way a frame travels.
enum class Direction : std::uint8_t {
  kToController,  ///< Sent by the vehicle (GNSS, machine info, steering feedback).
  kToVehicle,     ///< Sent by the control loop (guidance and trailer commands, heartbeat).
};

/// Sees every frame before it is delivered: return false to drop it; it may modify the frame
/// (corrupt a bit) or deliver extra copies itself (duplicates). `now_s` is the simulated time at
/// which the frame is sent, s since the start. Called on the caller's thread.
using FrameFilter = std::function<bool(Direction direction, vio::CanFrame& frame, double now_s)>;

/// Everything that defines one simulation. Times in s, distances in m.
struct SimulationOptions {
  /// The control runtime as on the vehicle: controllers, estimator, loop, supervisor, speed.
  /// loop.period_s is the control period; the loop samples gnss_phase_s after each period
  /// boundary (where the vehicle publishes its GNSS fixes), as the runtime's phase alignment
  /// makes it do on the vehicle. engage_at_start is replaced by the field below.
  runtime::RuntimeOptions runtime;
  /// The simulated tractor and trailer: scenario, seed, start_s_m, field origin, bus addresses
  /// (they must match runtime.addresses and runtime.field_origin for the frames to be accepted).
  vehicle::VirtualVehicleOptions vehicle;
  /// The path, given to both the loop and the vehicle (replacing runtime.path and vehicle.path).
  /// Null: each keeps its own (null there too: the default figure-8).
  std::shared_ptr<const control::Path> path;
  /// Guidance engages as soon as the supervisor allows it (after the estimator's warm-up), as
  /// runtime.engage_at_start does; false: only on an explicit request (LockstepSimulation::step).
  bool engage_at_start = true;
  /// run_simulation() on a closed path: stop once the vehicle's TRUE progress along the path
  /// since the start reaches laps * path length. In (0, 1000]. Not used on an open path, which
  /// is driven until guidance hands the steering back (or stops it).
  double laps = 1.0;
  /// run_simulation(): stop after this many samples at most (warm-up included). 0: automatic,
  /// 2.5 times the samples the distance takes at runtime.speed_mps (slip can halve the speed)
  /// plus 100 for the warm-up; the distance is laps * length on a closed path, length -
  /// vehicle.start_s_m on an open one. In [0, 10^8].
  std::int64_t max_samples = 0;
  /// The command frames of a sample reach the vehicle this long after the sample, s (a CAN bus
  /// and the actuators' ECUs). In [0, runtime.loop.period_s - runtime.loop.gnss_phase_s).
  double command_delay_s = 0.001;
  /// Drops, corrupts or duplicates frames in either direction; empty: every frame arrives.
  FrameFilter filter;

  /// Throws std::invalid_argument naming the field ("simulation.laps must be ...", or the
  /// runtime's and the vehicle's own messages).
  void validate() const;
};

/// Default options for a simulation of `scenario`: the vehicle's plant, the models' nominal
/// speed (runtime.speed_mps) set to the scenario's, and the kinematics the estimator assumes
/// matched to the plant: eq. (1) for a plant that follows it (the `ideal` scenario), the exact
/// chain otherwise, as on the real vehicle. Does not validate.
[[nodiscard]] SimulationOptions options_for(const control::ScenarioOptions& scenario);

/// The sample cap that run_simulation() uses for `options` (options.max_samples, or the
/// automatic one). Validates `options` first.
[[nodiscard]] std::int64_t sample_cap(const SimulationOptions& options);

}  // namespace hitch::simulation

#pragma once
// A deterministic co-simulation of the control loop and the virtual vehicle on simulated time:
// hitch::simulation::LockstepSimulation (lockstep.hpp) driven one period per step(). The
// vehicle ticks every 10 ms and its frames reach the loop stamped with the simulated time; the
// loop samples every period, gnss_phase_s after the GNSS instants (as the runtime's phase
// alignment does), and its frames reach the vehicle 1 ms later. Real frame bytes both ways,
// no threads, no clock: the runtime's logic in plain calls. A `filter` lets tests drop,
// corrupt or duplicate frames in either direction (for frames to the vehicle, now_s is the
// sample's instant).

#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "hitch/runtime/control_loop.hpp"
#include "hitch/simulation/lockstep.hpp"
#include "hitch/vehicle/virtual_vehicle.hpp"

namespace hitch::runtime::testing {

using Direction = simulation::Direction;

struct LockstepRig {
 private:
  simulation::LockstepSimulation sim_;

 public:
  /// Return false to drop the frame; may modify it.
  using Filter = simulation::FrameFilter;

  LockstepRig(const RuntimeOptions& runtime_options, const vehicle::VirtualVehicleOptions& v,
              const LoopHooks& hooks = {})
      : sim_(simulation_options(runtime_options, v), nullptr, nullptr, hooks),
        loop(sim_.loop()),
        vehicle(sim_.vehicle()) {
    sim_.set_filter([this](Direction d, vio::CanFrame& f, double now_s) {
      return !filter || filter(d, f, now_s);
    });
  }

  static std::int64_t ns(double t_s) { return static_cast<std::int64_t>(std::llround(t_s * 1e9)); }

  /// Advances simulated time by one loop period (the vehicle's ticks, then one sample).
  const SampleResult& step() {
    SampleContext c = context;
    context.requested_mode.reset();
    context.request = Request::kNone;
    const SampleResult& r = sim_.step(c, telemetry);
    time_s = sim_.time_s();
    frames_to_controller = sim_.frames_to_controller();
    for (int k = 0; k < r.event_count; ++k) events.push_back(r.events[static_cast<std::size_t>(k)]);
    history.push_back(telemetry);
    return r;
  }

  /// Steps until `done(telemetry)` or `max_steps`; returns true if done.
  bool run_until(const std::function<bool(const SampleTelemetry&)>& done, int max_steps) {
    for (int i = 0; i < max_steps; ++i) {
      step();
      if (done(telemetry)) return true;
    }
    return false;
  }

  ControlLoop& loop;
  vehicle::VirtualVehicle& vehicle;
  SampleContext context;  ///< Requests / bus state for the next step (requests consumed).
  Filter filter;
  double time_s = 0.0;  ///< The period boundary of the last step, s.
  SampleTelemetry telemetry;
  std::vector<SampleTelemetry> history;
  std::vector<RuntimeEvent> events;
  std::uint64_t frames_to_controller = 0;

 private:
  /// The loop and the vehicle each on their own path option, engaging as the loop's option says.
  static simulation::SimulationOptions simulation_options(const RuntimeOptions& r,
                                                          const vehicle::VirtualVehicleOptions& v) {
    simulation::SimulationOptions o;
    o.runtime = r;
    o.vehicle = v;
    o.engage_at_start = r.engage_at_start;
    return o;
  }
};

/// Runtime options of the rig tests: engage as soon as ready.
inline RuntimeOptions rig_options(Mode mode = Mode::kCentralized) {
  RuntimeOptions o;
  o.initial_mode = mode;
  o.engage_at_start = true;
  return o;
}

}  // namespace hitch::runtime::testing

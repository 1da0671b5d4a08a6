#pragma once
// A deterministic co-simulation of the control loop and the virtual vehicle on simulated time:
// the vehicle ticks every 10 ms and its frames reach the loop stamped with the simulated time;
// the loop samples every period, gnss_phase_s after the GNSS instants (as the runtime's phase
// alignment does), and its frames reach the vehicle 1 ms later. Real frame bytes both ways,
// no threads, no clock: the runtime's logic in plain calls. A `filter` lets tests drop,
// corrupt or duplicate frames in either direction.

#include <cmath>
#include <functional>
#include <vector>

#include "hitch/runtime/control_loop.hpp"
#include "hitch/vehicle/virtual_vehicle.hpp"

namespace hitch::runtime::testing {

enum class Direction { kToController, kToVehicle };

struct LockstepRig {
  /// Return false to drop the frame; may modify it.
  using Filter = std::function<bool(Direction, vio::CanFrame&, double now_s)>;

  LockstepRig(const RuntimeOptions& runtime_options, const vehicle::VirtualVehicleOptions& v,
              const LoopHooks& hooks = {})
      : loop(runtime_options, nullptr, nullptr, hooks), vehicle(v) {}

  static std::int64_t ns(double t_s) { return static_cast<std::int64_t>(std::llround(t_s * 1e9)); }

  /// Advances simulated time by one loop period (10 vehicle ticks, then one sample).
  const SampleResult& step() {
    const double period = loop.options().loop.period_s;
    const double phase = loop.options().loop.gnss_phase_s;
    const int ticks = static_cast<int>(std::lround(period / vehicle.options().tick_s));
    for (int i = 0; i < ticks; ++i) {
      time_s = std::round((time_s + vehicle.options().tick_s) * 1e6) / 1e6;
      vehicle.advance(time_s);
      std::array<vio::CanFrame, vehicle::VirtualVehicle::kMaxFramesPerPoll> out{};
      const std::size_t n = vehicle.poll_frames(time_s, out);
      for (std::size_t k = 0; k < n; ++k) {
        vio::CanFrame f = out[k];
        f.timestamp_ns = ns(time_s);
        if (filter && !filter(Direction::kToController, f, time_s)) continue;
        loop.on_frame(f);
        ++frames_to_controller;
      }
    }
    SampleContext c = context;
    c.scheduled_ns = ns(time_s + phase);
    c.started_ns = c.scheduled_ns;
    context.requested_mode.reset();
    context.request = Request::kNone;
    const SampleResult& r = loop.run_sample(c, telemetry);
    for (int k = 0; k < r.frames.count; ++k) {
      vio::CanFrame f = r.frames.frames[static_cast<std::size_t>(k)];
      if (filter && !filter(Direction::kToVehicle, f, time_s)) continue;
      vehicle.on_frame(f, time_s + phase + 0.001);
    }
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

  ControlLoop loop;
  vehicle::VirtualVehicle vehicle;
  SampleContext context;  ///< Requests / bus state for the next step (requests consumed).
  Filter filter;
  double time_s = 0.0;
  SampleTelemetry telemetry;
  std::vector<SampleTelemetry> history;
  std::vector<RuntimeEvent> events;
  std::uint64_t frames_to_controller = 0;
};

/// Runtime options of the rig tests: engage as soon as ready.
inline RuntimeOptions rig_options(Mode mode = Mode::kCentralized) {
  RuntimeOptions o;
  o.initial_mode = mode;
  o.engage_at_start = true;
  return o;
}

}  // namespace hitch::runtime::testing

#include "hitch/simulation/lockstep.hpp"

#include <array>
#include <cmath>
#include <utility>

#include "hitch/control/metrics/metrics.hpp"

namespace hitch::simulation {

namespace {

/// Validated, with the path given to both sides and engage_at_start applied to the loop.
SimulationOptions resolved(const SimulationOptions& options) {
  options.validate();
  SimulationOptions r = options;
  if (r.path) {
    r.runtime.path = r.path;
    r.vehicle.path = r.path;
  }
  r.runtime.engage_at_start = r.engage_at_start;
  return r;
}

/// A simulated instant rounded to the microsecond, so that k * 0.01 s and the vehicle's own
/// k * tick schedules agree exactly (no accumulated rounding).
double instant_s(std::int64_t k, double step_s) noexcept {
  return std::round(static_cast<double>(k) * step_s * 1e6) / 1e6;
}

/// The transports' receive timestamp of simulated time t_s.
std::int64_t ns(double t_s) noexcept { return static_cast<std::int64_t>(std::llround(t_s * 1e9)); }

/// Tolerance of time comparisons, s (instants are multiples of a microsecond).
constexpr double kTimeEpsilonS = 1e-9;

}  // namespace

VehicleTruth truth_of(const vehicle::VirtualVehicle& vehicle) noexcept {
  VehicleTruth t;
  t.time_s = vehicle.time_s();
  const control::PlantState& p = vehicle.plant_state();
  t.state = p.x;
  t.steer_rad = p.steer_rad;
  t.slip = p.slip;
  const control::PathProjection& tractor = vehicle.tractor_truth();
  const control::PathProjection& trailer = vehicle.trailer_truth();
  t.tractor_error_m = tractor.distance_m;
  t.trailer_error_m = trailer.distance_m;
  t.tractor_on_curve = std::abs(tractor.point.curvature_per_m) > control::kCurvedThresholdPerM;
  t.trailer_on_curve = std::abs(trailer.point.curvature_per_m) > control::kCurvedThresholdPerM;
  t.progress_m = vehicle.progress_m();
  t.guided = vehicle.guided();
  return t;
}

LockstepSimulation::LockstepSimulation(const SimulationOptions& options,
                                       const control::Clock* clock, control::TaskRunner* runner,
                                       const runtime::LoopHooks& hooks)
    : options_(resolved(options)),
      loop_(options_.runtime, clock, runner, hooks),
      vehicle_(options_.vehicle),
      truth_(truth_of(vehicle_)) {}

void LockstepSimulation::tick_until(double until_s) {
  const double tick_s = options_.vehicle.tick_s;
  std::array<vio::CanFrame, vehicle::VirtualVehicle::kMaxFramesPerPoll> out{};
  for (double t = instant_s(next_tick_, tick_s); t <= until_s + kTimeEpsilonS;
       t = instant_s(++next_tick_, tick_s)) {
    vehicle_.advance(t);
    const std::size_t n = vehicle_.poll_frames(t, out);
    for (std::size_t k = 0; k < n; ++k) {
      vio::CanFrame f = out[k];
      f.timestamp_ns = ns(t);
      if (options_.filter && !options_.filter(Direction::kToController, f, t)) continue;
      loop_.on_frame(f);
      ++to_controller_;
    }
  }
}

const runtime::SampleResult& LockstepSimulation::step(const runtime::SampleContext& context,
                                                      runtime::SampleTelemetry& telemetry) {
  const runtime::LoopOptions& lo = options_.runtime.loop;
  const double boundary_s = instant_s(++samples_, lo.period_s);
  const double sample_s = boundary_s + lo.gnss_phase_s;
  tick_until(sample_s);
  truth_ = truth_of(vehicle_);

  runtime::SampleContext c = context;
  c.scheduled_ns = ns(sample_s);
  c.started_ns = c.scheduled_ns;
  const runtime::SampleResult& r = loop_.run_sample(c, telemetry);
  time_s_ = boundary_s;

  // The frames cross the bus: the vehicle ticks on with the previous commands until they
  // arrive (its own frames meanwhile reach the loop before its next sample).
  const double arrival_s = sample_s + options_.command_delay_s;
  tick_until(arrival_s);
  for (int k = 0; k < r.frames.count; ++k) {
    vio::CanFrame f = r.frames.frames[static_cast<std::size_t>(k)];
    if (options_.filter && !options_.filter(Direction::kToVehicle, f, sample_s)) continue;
    vehicle_.on_frame(f, arrival_s);
    ++to_vehicle_;
  }
  return r;
}

}  // namespace hitch::simulation

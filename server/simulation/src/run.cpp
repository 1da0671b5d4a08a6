#include "hitch/simulation/run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace hitch::simulation {

namespace {

/// Wraps an angle difference to (-pi, pi].
double wrap_rad(double a) noexcept { return std::remainder(a, 2.0 * control::kPi); }

/// Table I on the TRUE errors, Table II from the loop's agent reports, the command sent.
control::MetricsSample metrics_sample(const runtime::SampleTelemetry& t,
                                      const VehicleTruth& truth) noexcept {
  control::MetricsSample m;
  m.tractor_error_m = truth.tractor_error_m;
  m.trailer_error_m = truth.trailer_error_m;
  m.tractor_on_curve = truth.tractor_on_curve;
  m.trailer_on_curve = truth.trailer_on_curve;
  m.command = t.command;
  m.agents = t.agents;
  m.preparation_wall_s = t.preparation_wall_s;
  m.feedback_wall_s = t.feedback_wall_s;
  return m;
}

/// The estimate against the truth at the instant of the fixes it used.
control::EstimatorSample estimator_sample(const runtime::SampleTelemetry& t,
                                          const VehicleTruth& truth) noexcept {
  using control::kPsiI, control::kPsiT, control::kXi, control::kXt, control::kYi, control::kYt;
  control::EstimatorSample s;
  s.preparation_s = t.estimator_preparation_s;
  s.feedback_s = t.estimator_feedback_s;
  s.status = t.estimator_status;
  s.predicted = !t.new_tractor_fix || !t.new_trailer_fix;
  s.estimate = t.slip;
  s.truth = truth.slip;
  const control::State& e = t.estimate;
  const control::State& x = truth.state;
  s.tractor_yaw_error_rad = wrap_rad(e(kPsiT) - x(kPsiT));
  s.trailer_yaw_error_rad = wrap_rad(e(kPsiI) - x(kPsiI));
  s.tractor_position_error_m = std::hypot(e(kXt) - x(kXt), e(kYt) - x(kYt));
  s.trailer_position_error_m = std::hypot(e(kXi) - x(kXi), e(kYi) - x(kYi));
  return s;
}

/// How far the tractor's TRUE rear-axle centre is beyond the end point of the open path, along
/// the end's tangent, m; 0 while its foot is not the end point (and on a closed path).
double past_end_m(const vehicle::VirtualVehicle& vehicle) noexcept {
  const control::Path& path = vehicle.path();
  const control::PathProjection& foot = vehicle.tractor_truth();
  if (path.closed() || foot.s_m < path.length_m() - 1e-9) return 0.0;
  const control::State& x = vehicle.plant_state().x;
  const control::PathPoint end = path.at(path.length_m());
  return std::max(0.0, (x(control::kXt) - end.x_m) * std::cos(end.tangent_rad) +
                           (x(control::kYt) - end.y_m) * std::sin(end.tangent_rad));
}

/// True when one of the sample's events is `kind`.
bool has_event(const runtime::SampleResult& r, runtime::EventKind kind) noexcept {
  for (int i = 0; i < r.event_count; ++i) {
    if (r.events[static_cast<std::size_t>(i)].kind == kind) return true;
  }
  return false;
}

std::string fixed(double value, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

}  // namespace

std::string_view to_string(RunEnd end) noexcept {
  switch (end) {
    case RunEnd::kLapsCompleted: return "laps_completed";
    case RunEnd::kPathComplete: return "path_complete";
    case RunEnd::kDisengaged: return "disengaged";
    case RunEnd::kPathEnd: return "path_end";
    case RunEnd::kSampleCap: return "sample_cap";
  }
  return "unknown";
}

SimulationResult run_simulation(const SimulationOptions& options, const control::Clock* clock,
                                SampleObserver* observer, control::TaskRunner* runner,
                                const runtime::LoopHooks& hooks) {
  const std::int64_t cap = sample_cap(options);  // validates
  const std::optional<control::ControllerStructure> structure =
      runtime::structure_of(options.runtime.initial_mode);
  if (!structure) {
    throw std::invalid_argument(
        "simulation: runtime.initial_mode must be centralized, decentralized or distributed "
        "(off steers nothing)");
  }
  LockstepSimulation sim(options, clock, runner, hooks);
  const control::Path& path = sim.vehicle().path();
  const double distance_m = options.laps * path.length_m();
  const auto reserve = static_cast<std::size_t>(std::min<std::int64_t>(cap, 1'000'000));
  control::MetricsAccumulator metrics(options.runtime.controller.limits, reserve);
  control::EstimatorMetricsAccumulator estimator(reserve);

  SimulationResult result;
  runtime::SampleTelemetry t;
  const runtime::SampleContext no_request;
  for (std::int64_t k = 0; k < cap; ++k) {
    const runtime::SampleResult& r = sim.step(no_request, t);
    result.events.insert(result.events.end(), r.events.begin(), r.events.begin() + r.event_count);
    const VehicleTruth& truth = sim.truth();
    if (observer != nullptr) observer->on_sample(t, truth);
    result.samples = k + 1;
    result.final_state = t.state;
    result.final_faults = t.faults;
    result.trip_faults = t.trip_faults;
    const double past_end = past_end_m(sim.vehicle());
    if (t.state == runtime::SupervisorState::kEngaged) {
      if (!result.engaged()) result.engaged_at_sample = k;
      if (past_end <= 0.0) metrics.add(metrics_sample(t, truth));
      estimator.add(estimator_sample(t, truth));
    } else if (result.engaged()) {
      result.end = has_event(r, runtime::EventKind::kPathComplete) ? RunEnd::kPathComplete
                                                                   : RunEnd::kDisengaged;
      break;
    }
    if (path.closed() && truth.progress_m >= distance_m - 1e-9) {
      result.end = RunEnd::kLapsCompleted;
      break;
    }
    if (past_end > kRunawayPastEndM) {
      result.end = RunEnd::kPathEnd;
      break;
    }
  }
  result.progress_m = sim.vehicle().progress_m();
  result.laps = sim.vehicle().laps();
  result.frames_to_controller = sim.frames_to_controller();
  result.frames_to_vehicle = sim.frames_to_vehicle();

  control::RunSummary& s = result.summary;
  s.controller = std::string(control::to_string(*structure));
  s.solver = std::string(control::to_string(options.runtime.controller.solver));
  s.scenario = options.vehicle.scenario.name;
  s.seed = options.vehicle.seed;
  s.metrics = metrics.summarize();
  s.estimator = estimator.summarize(
      options.runtime.estimator.solver == control::MheSolverKind::kIpopt ? "ipopt" : "rti");
  return result;
}

std::string describe_end(const SimulationResult& r) {
  const std::string engaged = std::to_string(r.summary.metrics.samples) + " engaged samples";
  switch (r.end) {
    case RunEnd::kLapsCompleted:
      return "laps completed: " + fixed(r.laps, 2) + " lap(s), " + fixed(r.progress_m, 1) + " m, " +
             engaged;
    case RunEnd::kPathComplete:
      return "path complete: guidance handed back at the end of the path, " +
             fixed(r.progress_m, 1) + " m, " + engaged;
    case RunEnd::kPathEnd:
      return "the tractor ran more than " + fixed(kRunawayPastEndM, 1) +
             " m past the end of the open path with guidance still engaged: " +
             fixed(r.progress_m, 1) + " m, " + engaged;
    case RunEnd::kSampleCap: {
      std::string out = "sample cap of " + std::to_string(r.samples) + " reached ";
      if (r.engaged()) return out + "after " + engaged + " (" + fixed(r.progress_m, 1) + " m)";
      out += "before guidance engaged (supervisor " +
             std::string(runtime::to_string(r.final_state)) +
             ", faults: " + runtime::fault::names(r.final_faults);
      for (auto e = r.events.rbegin(); e != r.events.rend(); ++e) {
        if (e->kind == runtime::EventKind::kRequestRefused) {
          out += "; last refusal: " + std::string(runtime::to_string(e->refusal));
          break;
        }
      }
      return out + ")";
    }
    case RunEnd::kDisengaged: {
      std::string out = "guidance stopped after " + engaged + ", " + fixed(r.progress_m, 1) +
                        " m: engaged -> " + std::string(runtime::to_string(r.final_state));
      if (r.trip_faults != 0) out += " (trip faults: " + runtime::fault::names(r.trip_faults) + ")";
      std::string kinds;
      for (const runtime::RuntimeEvent& e : r.events) {
        if (static_cast<std::int64_t>(e.sample_index) != r.samples - 1) continue;
        kinds += (kinds.empty() ? "" : ", ") + std::string(runtime::to_string(e.kind));
      }
      if (!kinds.empty()) out += "; events: " + kinds;
      return out;
    }
  }
  return "unknown";
}

}  // namespace hitch::simulation

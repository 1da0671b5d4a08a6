#include "hitch/control/sim/closed_loop.hpp"

#include <cmath>
#include <stdexcept>

#include "hitch/control/path/figure_eight.hpp"
#include "hitch/control/path/horizon_reference.hpp"
#include "hitch/control/sim/plant.hpp"

namespace hitch::control {

namespace {
/// The estimator runs at the control rate and assumes the plant's kinematics (eq. 1 only in
/// the `ideal` scenario; the exact chain, as on the real vehicle, everywhere else).
MheOptions estimator_options(const ClosedLoopOptions& o) {
  MheOptions m = o.estimator;
  m.sample_time_s = o.controller.horizon.dt_s;
  m.model = o.controller.model.kinematics;
  return m;
}
}  // namespace

void ClosedLoopOptions::validate() const {
  scenario.validate();
  controller.validate();
  if (!std::isfinite(laps) || laps <= 0.0 || laps > 1000.0) {
    throw std::invalid_argument("run.laps must be finite and in (0, 1000]");
  }
  if (!std::isfinite(start_s_m)) throw std::invalid_argument("run.start_s_m must be finite");
  estimator_options(*this).validate();
}

namespace {

/// Nearest-point distance of a true body point, tracked with its own window so that the metric
/// does not depend on the noisy measurement the controller used.
/// Wraps an angle difference to (-pi, pi].
double wrap_rad(double a) noexcept { return std::remainder(a, 2.0 * kPi); }

/// The estimator's errors against the plant, for the run's estimator statistics.
EstimatorSample estimator_sample(const MheEstimate& e, const PlantState& truth) noexcept {
  EstimatorSample s;
  s.preparation_s = e.preparation_s;
  s.feedback_s = e.feedback_s;
  s.status = e.status;
  s.estimate = e.slip;
  s.truth = truth.slip;
  s.tractor_yaw_error_rad = wrap_rad(e.state(kPsiT) - truth.x(kPsiT));
  s.trailer_yaw_error_rad = wrap_rad(e.state(kPsiI) - truth.x(kPsiI));
  s.tractor_position_error_m = std::hypot(e.state(kXt) - truth.x(kXt), e.state(kYt) - truth.x(kYt));
  s.trailer_position_error_m = std::hypot(e.state(kXi) - truth.x(kXi), e.state(kYi) - truth.x(kYi));
  return s;
}

struct TruthProjector {
  const Path& path;
  double s_hint_m;
  PathProjection project(double x_m, double y_m) {
    const PathProjection p = path.project_near(x_m, y_m, s_hint_m, 2.0, 6.0);
    s_hint_m = p.s_m;
    return p;
  }
};

}  // namespace

ClosedLoopResult run_closed_loop(const ClosedLoopOptions& options, const Clock* clock,
                                 SampleObserver* observer, TaskRunner* runner) {
  options.validate();
  const std::shared_ptr<const Path> path =
      options.path ? options.path : std::make_shared<const Path>(make_figure_eight());
  const HorizonOptions& h = options.controller.horizon;
  const double speed_mps = options.scenario.speed_mps;

  HorizonReferenceOptions ref_options;
  ref_options.horizon_steps = h.horizon_steps;
  ref_options.dt_s = h.dt_s;
  ref_options.speed_mps = speed_mps;
  BodyReferenceTracker tractor_tracker(path, ref_options);
  BodyReferenceTracker trailer_tracker(path, ref_options);
  HorizonReference tractor_ref(h.horizon_steps), trailer_ref(h.horizon_steps);

  // Start aligned with the path; the trailer sits straight behind the tractor (on the path when
  // the start is on a straight, as with the default figure-8 and start_s_m = 5 m).
  const PathPoint start = path->at(options.start_s_m);
  const VehicleGeometry& g = options.scenario.geometry;
  const double behind_m = g.hitch_offset_m + g.trailer_drawbar_m;
  tractor_tracker.reset_at(start.s_m);
  trailer_tracker.reset_at(start.s_m - behind_m);
  TruthProjector tractor_truth{*path, start.s_m};
  TruthProjector trailer_truth{*path, start.s_m - behind_m};

  PlantSimulator plant(options.scenario, options.seed);
  plant.reset(Pose2{start.x_m, start.y_m, start.tangent_rad}, start.tangent_rad);

  ModelParameters nominal;
  nominal.geometry = options.scenario.geometry;
  nominal.speed_mps = speed_mps;
  MovingHorizonEstimator estimator(nominal, estimator_options(options));
  State prior;
  prior << start.x_m, start.y_m, start.tangent_rad,
      start.x_m - behind_m * std::cos(start.tangent_rad),
      start.y_m - behind_m * std::sin(start.tangent_rad), start.tangent_rad;
  estimator.reset(prior, SlipParameters{});
  EstimatorMetricsAccumulator estimator_metrics;

  std::unique_ptr<Controller> controller = make_controller(options.controller, clock, runner);
  ControllerOutput output(h.horizon_steps);
  MetricsAccumulator metrics(options.controller.limits);

  const double distance_m = options.laps * path->length_m();
  // Generous cap: slip can slow the vehicle to half its speed.
  const int max_samples = static_cast<int>(std::ceil(2.5 * distance_m / (speed_mps * h.dt_s)));

  ClosedLoopResult result;
  SampleRecord rec;
  for (int k = 0; k < max_samples; ++k) {
    const PlantMeasurement meas = plant.measure();
    estimator.prepare(clock);
    const MheEstimate& est = estimator.feedback(
        MheMeasurement{meas.tractor_position_m, meas.trailer_position_m, meas.steer_rad}, clock);
    ControllerInput in;
    in.estimate = est.state;  // the measured yaws are not used (SPEC 5)
    in.measured_steer_rad = meas.steer_rad;
    in.slip = est.slip;
    const double spacing_m =
        options.reference_spacing_from_slip ? est.slip.mu * speed_mps * h.dt_s : speed_mps * h.dt_s;
    tractor_tracker.update(in.estimate(kXt), in.estimate(kYt), in.estimate(kPsiT), spacing_m,
                           tractor_ref);
    trailer_tracker.update(in.estimate(kXi), in.estimate(kYi), in.estimate(kPsiI), spacing_m,
                           trailer_ref);
    in.tractor_reference = &tractor_ref;
    in.trailer_reference = &trailer_ref;
    result.final_progress_m = tractor_ref.progress_m;
    if (tractor_ref.progress_m >= distance_m - 1e-9) {  // progress counts from the start
      result.completed = true;
      break;
    }

    estimator_metrics.add(estimator_sample(est, plant.state()));  // counted like the samples
    controller->step(in, output);

    // Metrics on the true state at the time of the measurement.
    const State& x = plant.state().x;
    const PathProjection pt = tractor_truth.project(x(kXt), x(kYt));
    const PathProjection pi = trailer_truth.project(x(kXi), x(kYi));
    MetricsSample ms;
    ms.tractor_error_m = pt.distance_m;
    ms.trailer_error_m = pi.distance_m;
    ms.tractor_on_curve = std::abs(pt.point.curvature_per_m) > kCurvedThresholdPerM;
    ms.trailer_on_curve = std::abs(pi.point.curvature_per_m) > kCurvedThresholdPerM;
    ms.command = output.command;
    ms.agents = output.agents;
    ms.preparation_wall_s = output.preparation_wall_s;
    ms.feedback_wall_s = output.feedback_wall_s;
    metrics.add(ms);

    if (observer != nullptr) {
      rec.index = k;
      rec.time_s = plant.state().time_s;
      rec.true_state = x;
      rec.estimate = in.estimate;
      rec.measured_steer_rad = in.measured_steer_rad;
      rec.true_slip = plant.state().slip;
      rec.estimated_slip = est.slip;
      rec.estimator_status = est.status;
      rec.estimator_preparation_s = est.preparation_s;
      rec.estimator_feedback_s = est.feedback_s;
      rec.tractor_reference = {tractor_ref.pose(0, 0), tractor_ref.pose(1, 0),
                               tractor_ref.pose(2, 0)};
      rec.trailer_reference = {trailer_ref.pose(0, 0), trailer_ref.pose(1, 0),
                               trailer_ref.pose(2, 0)};
      rec.tractor_error_m = ms.tractor_error_m;
      rec.trailer_error_m = ms.trailer_error_m;
      rec.tractor_on_curve = ms.tractor_on_curve;
      rec.trailer_on_curve = ms.trailer_on_curve;
      rec.command = output.command;
      rec.agents = output.agents;
      rec.preparation_wall_s = output.preparation_wall_s;
      rec.feedback_wall_s = output.feedback_wall_s;
    }
    plant.step(output.command, h.dt_s);
    if (observer != nullptr) {
      rec.true_steer_rad = plant.state().steer_rad;
      observer->on_sample(rec);
    }
  }
  result.summary.controller = std::string(to_string(options.controller.structure));
  result.summary.solver = std::string(to_string(options.controller.solver));
  result.summary.scenario = options.scenario.name;
  result.summary.seed = options.seed;
  result.summary.metrics = metrics.summarize();
  result.summary.estimator = estimator_metrics.summarize(
      options.estimator.solver == MheSolverKind::kIpopt ? "ipopt" : "rti");
  return result;
}

}  // namespace hitch::control

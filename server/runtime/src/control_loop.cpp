#include "hitch/runtime/control_loop.hpp"

#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "hitch/control/metrics/metrics.hpp"
#include "hitch/control/path/figure_eight.hpp"

namespace hitch::runtime {

namespace {

RuntimeOptions validated(RuntimeOptions o) {
  o.validate();
  o.controller.horizon.dt_s = o.loop.period_s;
  o.controller.model.speed_mps = o.speed_mps;
  o.estimator.sample_time_s = o.loop.period_s;
  o.estimator.model = o.controller.model.kinematics;  // one model for estimator and controllers
  return o;
}

control::HorizonReferenceOptions reference_options(const RuntimeOptions& o) {
  control::HorizonReferenceOptions r;
  r.horizon_steps = o.controller.horizon.horizon_steps;
  r.dt_s = o.loop.period_s;
  r.speed_mps = o.speed_mps;
  return r;
}

control::ModelParameters nominal_model(const RuntimeOptions& o) {
  control::ModelParameters m;
  m.speed_mps = o.speed_mps;
  return m;
}

/// Age of a value received at `received_ns` (0 = never: effectively infinite), s.
double age_s(std::int64_t now_ns, std::int64_t received_ns) noexcept {
  return received_ns == 0 ? 1e9 : static_cast<double>(now_ns - received_ns) * 1e-9;
}

vio::ControllerState heartbeat_state(SupervisorState s) noexcept {
  switch (s) {
    case SupervisorState::kInitialising: return vio::ControllerState::kInitialising;
    case SupervisorState::kStandby: return vio::ControllerState::kStandby;
    case SupervisorState::kEngaged: return vio::ControllerState::kEngaged;
    case SupervisorState::kSafeState: return vio::ControllerState::kSafeState;
  }
  return vio::ControllerState::kFault;
}

/// Heartbeat's safe-state reason: 1 + the index of the lowest trip fault bit, 0 for none.
std::uint8_t safe_state_reason(std::uint32_t trip_faults) noexcept {
  return trip_faults == 0 ? 0 : static_cast<std::uint8_t>(1 + std::countr_zero(trip_faults));
}

std::size_t index_of(Mode m) noexcept { return static_cast<std::size_t>(m) - 1; }

}  // namespace

ControlLoop::ControlLoop(const RuntimeOptions& options, const control::Clock* clock,
                         control::TaskRunner* runner, const LoopHooks& hooks)
    : options_(validated(options)),
      path_(options_.path ? options_.path
                          : std::make_shared<const control::Path>(control::make_figure_eight())),
      field_(std::make_unique<vio::FieldFrame>(options_.field_origin)),
      link_(options_, *field_),
      supervisor_(options_.supervisor),
      estimator_(nominal_model(options_), options_.estimator),
      clock_(clock),
      output_(options_.controller.horizon.horizon_steps),
      handover_(2, options_.controller.horizon.horizon_steps),
      tractor_tracker_(
          std::make_unique<control::BodyReferenceTracker>(path_, reference_options(options_))),
      trailer_tracker_(
          std::make_unique<control::BodyReferenceTracker>(path_, reference_options(options_))),
      tractor_ref_(options_.controller.horizon.horizon_steps),
      trailer_ref_(options_.controller.horizon.horizon_steps),
      monitor_(options_),
      mode_(options_.initial_mode),
      engage_pending_(options_.engage_at_start) {
  control::SolverFactory solvers = control::make_solver_factory(options_.controller);
  if (hooks.wrap_solvers) solvers = hooks.wrap_solvers(std::move(solvers));
  for (control::ControllerStructure s : control::kControllerStructures) {
    control::ControllerOptions c = options_.controller;
    c.structure = s;
    controllers_[index_of(mode_of(s))] = control::make_controller(c, solvers, clock, runner);
  }
  mode_code_.store(static_cast<std::uint8_t>(mode_), std::memory_order_relaxed);
}

ControlLoop::~ControlLoop() = default;

control::Controller* ControlLoop::active() noexcept {
  return mode_ == Mode::kOff ? nullptr : controllers_[index_of(mode_)].get();
}

void ControlLoop::add_event(SampleResult& r, const SampleContext& c, EventKind kind) noexcept {
  if (r.event_count >= kMaxEventsPerSample) return;
  RuntimeEvent& e = r.events[static_cast<std::size_t>(r.event_count++)];
  e = RuntimeEvent{};
  e.sample_index = index_;
  e.time_ns = c.started_ns;
  e.kind = kind;
  e.from_mode = mode_;
  e.to_mode = mode_;
  e.from_state = supervisor_.state();
  e.to_state = supervisor_.state();
}

void ControlLoop::switch_mode(Mode to, SampleResult& r, const SampleContext& c) noexcept {
  if (to == mode_) return;
  control::Controller* from = active();
  control::Controller* next = to == Mode::kOff ? nullptr : controllers_[index_of(to)].get();
  if (next != nullptr) {
    // Continue the steering in progress: the new structure starts from the old plan (shifted
    // and rolled out from the estimate in its first prepare), not from a cold start.
    if (from == nullptr || !from->planned_inputs(handover_) || !next->warm_start(handover_)) {
      next->reset();
    }
  }
  add_event(r, c, EventKind::kModeChanged);
  r.events[static_cast<std::size_t>(r.event_count - 1)].to_mode = to;
  mode_ = to;
  consecutive_fallbacks_ = 0;
  mode_code_.store(static_cast<std::uint8_t>(mode_), std::memory_order_relaxed);
}

std::unique_ptr<PathSwitch> ControlLoop::make_path_switch(
    std::shared_ptr<const control::Path> path) const {
  if (!path) throw std::invalid_argument("path switch: null path");
  auto s = std::make_unique<PathSwitch>();
  s->tractor = std::make_unique<control::BodyReferenceTracker>(path, reference_options(options_));
  s->trailer = std::make_unique<control::BodyReferenceTracker>(path, reference_options(options_));
  s->path = std::move(path);
  return s;
}

void ControlLoop::switch_path(PathSwitch& s, SampleResult& r, const SampleContext& c) noexcept {
  if (supervisor_.state() == SupervisorState::kEngaged) {
    r.refusal = Refusal::kEngaged;
    add_event(r, c, EventKind::kRequestRefused);
    r.events[static_cast<std::size_t>(r.event_count - 1)].refusal = Refusal::kEngaged;
    return;
  }
  // Swap, so that the old path and trackers go back to the requester (freed off this thread).
  std::swap(path_, s.path);
  std::swap(tractor_tracker_, s.tractor);
  std::swap(trailer_tracker_, s.trailer);
  tractor_tracker_->reset();  // the next update projects globally onto the new path
  trailer_tracker_->reset();
  for (auto& controller : controllers_) controller->reset();  // plans made for the old path
  monitor_.reset();
  path_completed_ = false;  // a path activated again may be driven again
  s.applied = true;
  add_event(r, c, EventKind::kPathChanged);
}

void ControlLoop::estimate(const SampleContext& c, SampleTelemetry& t) noexcept {
  const LinkMeasurements& m = link_.measurements();
  const bool have_tractor = m.tractor_gnss.received_ns != 0;
  const bool have_trailer = m.trailer_gnss.received_ns != 0;
  if (estimator_started_ && supervisor_.state() != SupervisorState::kEngaged &&
      m.tractor_gnss.received_ns > last_tractor_fix_ns_ &&
      m.trailer_gnss.received_ns > last_trailer_fix_ns_) {
    // Not steering, and the fixes are far from where the estimate says the bodies are: the
    // vehicle was moved. Start again on the fixes below, and warm up again before engaging.
    const control::State& x = estimator_.estimate().state;
    const double jump_m = std::max(std::hypot(m.tractor_gnss.east_m - x(control::kXt),
                                              m.tractor_gnss.north_m - x(control::kYt)),
                                   std::hypot(m.trailer_gnss.east_m - x(control::kXi),
                                              m.trailer_gnss.north_m - x(control::kYi)));
    if (!(jump_m <= options_.loop.estimator_restart_distance_m)) {
      estimator_started_ = false;
      warmup_samples_ = 0;
      restart_distance_m_ = jump_m;
    }
  }
  if (!estimator_started_) {
    if (!have_tractor || !have_trailer) return;
    // Yaw is not observable from one fix: start aligned with the line trailer -> tractor (a
    // tractor-trailer usually starts straight); the window corrects it within a few samples.
    const double yaw = std::atan2(m.tractor_gnss.north_m - m.trailer_gnss.north_m,
                                  m.tractor_gnss.east_m - m.trailer_gnss.east_m);
    control::State prior;
    prior << m.tractor_gnss.east_m, m.tractor_gnss.north_m, yaw, m.trailer_gnss.east_m,
        m.trailer_gnss.north_m, yaw;
    estimator_.reset(prior, control::SlipParameters{});
    tractor_tracker_->reset();
    trailer_tracker_->reset();
    estimator_started_ = true;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  t.new_tractor_fix = m.tractor_gnss.received_ns > last_tractor_fix_ns_;
  t.new_trailer_fix = m.trailer_gnss.received_ns > last_trailer_fix_ns_;
  control::MheMeasurement meas;
  // A fix is used once; a sample without a new fix gives the estimator no GNSS (NaN), and it
  // propagates its model (the supervisor's age limit bounds how long that may go on).
  meas.tractor_position_m = t.new_tractor_fix
                                ? Eigen::Vector2d(m.tractor_gnss.east_m, m.tractor_gnss.north_m)
                                : Eigen::Vector2d(nan, nan);
  meas.trailer_position_m = t.new_trailer_fix
                                ? Eigen::Vector2d(m.trailer_gnss.east_m, m.trailer_gnss.north_m)
                                : Eigen::Vector2d(nan, nan);
  meas.steer_rad << m.tractor_steer.angle_rad, m.trailer_steer.angle_rad;
  last_tractor_fix_ns_ = m.tractor_gnss.received_ns;
  last_trailer_fix_ns_ = m.trailer_gnss.received_ns;

  const control::MheEstimate& e = estimator_.update(meas, clock_);
  const bool gnss_missing = !t.new_tractor_fix || !t.new_trailer_fix;
  estimator_ok_ =
      e.state.allFinite() && (control::solve_succeeded(e.status) ||
                              (e.status == control::SolveStatus::kInvalidInput && gnss_missing));
  if (estimator_ok_ && !gnss_missing && warmup_samples_ < options_.loop.estimator_warmup_samples) {
    ++warmup_samples_;
  }
  (void)c;
}

const SampleResult& ControlLoop::run_sample(const SampleContext& c, SampleTelemetry& t) noexcept {
  SampleResult& r = result_;
  r.frames = CommandFrames{};
  r.refusal = Refusal::kNone;
  r.figures = PathFigures{};
  r.event_count = 0;
  t = SampleTelemetry{};
  t.index = index_;
  t.scheduled_ns = c.scheduled_ns;
  t.started_ns = c.started_ns;
  t.lateness_s = static_cast<double>(c.started_ns - c.scheduled_ns) * 1e-9;
  if (index_ == 0) add_event(r, c, EventKind::kStarted);

  const LinkMeasurements& m = link_.measurements();
  t.tractor_gnss_age_s = age_s(c.started_ns, m.tractor_gnss.received_ns);
  t.trailer_gnss_age_s = age_s(c.started_ns, m.trailer_gnss.received_ns);
  t.tractor_steer_age_s = age_s(c.started_ns, m.tractor_steer.received_ns);
  t.trailer_feedback_age_s = age_s(c.started_ns, m.trailer_feedback_ns);
  const control::Input measured(m.tractor_steer.angle_rad, m.trailer_steer.angle_rad);
  held_tractor_rad_.store(measured(0), std::memory_order_relaxed);
  held_trailer_rad_.store(measured(1), std::memory_order_relaxed);
  t.measured_steer_rad = measured;

  if (c.watchdog_tripped) add_event(r, c, EventKind::kWatchdogTripped);
  if (c.path_switch != nullptr) switch_path(*c.path_switch, r, c);
  if (c.requested_mode) switch_mode(*c.requested_mode, r, c);

  estimate(c, t);
  if (restart_distance_m_ > 0.0) {
    add_event(r, c, EventKind::kEstimatorRestarted);
    r.events[static_cast<std::size_t>(r.event_count - 1)].distance_m = restart_distance_m_;
    restart_distance_m_ = 0.0;
  }
  const control::MheEstimate& e = estimator_.estimate();
  control::Controller* controller = active();
  bool solved = false;
  const bool was_engaged = supervisor_.state() == SupervisorState::kEngaged;
  if (estimator_started_ && estimator_ok_) {
    const control::State& x = e.state;
    // Not steering: re-acquire the path every sample (global, heading-aware), so that a vehicle
    // moved between runs is found where it is. Engaged: the windowed search around the last
    // projection keeps each body on its own branch.
    if (!was_engaged) {
      tractor_tracker_->reset();
      trailer_tracker_->reset();
    }
    const double spacing_m = options_.reference_spacing_from_slip
                                 ? e.slip.mu * options_.speed_mps * options_.loop.period_s
                                 : options_.speed_mps * options_.loop.period_s;
    tractor_tracker_->update(x(control::kXt), x(control::kYt), x(control::kPsiT), spacing_m,
                             tractor_ref_);
    trailer_tracker_->update(x(control::kXi), x(control::kYi), x(control::kPsiI), spacing_m,
                             trailer_ref_);
    monitor_.update(*path_, x, tractor_ref_.projection, trailer_ref_.projection, e.slip.mu,
                    was_engaged, c.started_ns);
    if (controller != nullptr) {
      control::ControllerInput in;
      in.estimate = x;
      in.slip = e.slip;
      in.measured_steer_rad = measured;
      in.tractor_reference = &tractor_ref_;
      in.trailer_reference = &trailer_ref_;
      controller->step(in, output_);
      solved = true;
      consecutive_fallbacks_ = output_.all_converged ? 0 : consecutive_fallbacks_ + 1;
    }
  }
  if (!solved) consecutive_fallbacks_ = 0;
  if (!estimator_started_ || !estimator_ok_) monitor_.invalidate();
  const PathVerdict& pv = monitor_.verdict();

  SupervisorInput s;
  s.tractor_gnss_age_s = t.tractor_gnss_age_s;
  s.trailer_gnss_age_s = t.trailer_gnss_age_s;
  s.tractor_steer_age_s = t.tractor_steer_age_s;
  s.trailer_feedback_age_s = t.trailer_feedback_age_s;
  const auto window_ns = static_cast<std::int64_t>(options_.supervisor.e2e_window_s * 1e9);
  s.e2e_errors_in_window = link_.e2e_errors_since(c.started_ns - window_ns);
  s.bus_state = c.bus_state;
  s.operator_lockout = m.machine_info.mechanical_lockout == vio::MechanicalLockout::kActive;
  s.steering_ready =
      m.machine_info.steering_readiness != vio::SteeringReadiness::kNotReady &&
      m.machine_info.steering_readiness != vio::SteeringReadiness::kError &&
      m.machine_info.steering_input_position != vio::SteeringInputPosition::kIncorrect;
  s.trailer_actuator_fault = m.trailer_feedback.fault || m.trailer_feedback.manual_override;
  s.estimator_ok = !estimator_started_ || estimator_ok_;
  s.estimator_warmed_up = warmup_samples_ >= options_.loop.estimator_warmup_samples;
  s.consecutive_fallbacks = consecutive_fallbacks_;
  s.watchdog_tripped = c.watchdog_tripped;
  s.send_failed = c.send_failed;
  s.mode = mode_;
  s.on_path = pv.valid && pv.acquired;
  s.at_path_end = pv.valid && pv.at_end;
  s.off_path = pv.off_path;
  Request request = c.request;
  if (request == Request::kNone && engage_pending_ && mode_ != Mode::kOff &&
      supervisor_.state() == SupervisorState::kStandby) {
    request = Request::kEngage;  // engage_at_start: the first chance after the warm-up
  }
  const SupervisorState before = supervisor_.state();
  const SupervisorDecision d = supervisor_.update(s, request);
  if (d.state == SupervisorState::kEngaged) {
    engage_pending_ = false;
    path_completed_ = false;
  }
  if (c.request != Request::kNone) r.refusal = d.refusal;  // (a path refusal is set above)
  if (r.refusal == Refusal::kNotOnPath) r.figures = pv.acquisition;
  if (r.refusal == Refusal::kPathComplete) r.figures = pv.end_figures;
  if (d.state != SupervisorState::kSafeState) trip_figures_ = PathFigures{};
  if (d.changed() && d.state == SupervisorState::kSafeState &&
      (d.trip_faults & fault::kOffPath) != 0) {
    trip_figures_ = pv.off_path_figures;
  }

  // Events: the end of the path, state changes, faults raised and cleared, refused requests.
  if (d.completed) {
    path_completed_ = true;
    add_event(r, c, EventKind::kPathComplete);
    r.events[static_cast<std::size_t>(r.event_count - 1)].figures = pv.end_figures;
  }
  if (d.changed()) {
    add_event(r, c, EventKind::kStateChanged);
    RuntimeEvent& ev = r.events[static_cast<std::size_t>(r.event_count - 1)];
    ev.from_state = before;
    ev.to_state = d.state;
    ev.faults = d.trip_faults;
    ev.figures = d.completed ? pv.end_figures : trip_figures_;
    ev.path_complete = d.completed;
  }
  if (const std::uint32_t raised = d.faults & ~previous_faults_; raised != 0) {
    add_event(r, c, EventKind::kFaultRaised);
    RuntimeEvent& ev = r.events[static_cast<std::size_t>(r.event_count - 1)];
    ev.faults = raised;
    if ((raised & fault::kOffPath) != 0) ev.figures = pv.off_path_figures;
  }
  if (const std::uint32_t cleared = previous_faults_ & ~d.faults; cleared != 0) {
    add_event(r, c, EventKind::kFaultCleared);
    r.events[static_cast<std::size_t>(r.event_count - 1)].faults = cleared;
  }
  previous_faults_ = d.faults;
  if (r.refusal != Refusal::kNone) {
    add_event(r, c, EventKind::kRequestRefused);
    RuntimeEvent& ev = r.events[static_cast<std::size_t>(r.event_count - 1)];
    ev.refusal = r.refusal;
    ev.faults = d.faults;
    ev.figures = r.figures;
  }

  // Commands: the controller's when engaged, else the measured angles held.
  CommandRequest cmd;
  cmd.steer = d.steer;
  cmd.hold = d.state == SupervisorState::kSafeState;
  if (d.steer) {
    cmd.tractor_steer_rad = output_.command.tractor_rad;
    cmd.trailer_steer_rad = output_.command.trailer_rad;
  } else {
    cmd.tractor_steer_rad = measured(0);
    cmd.trailer_steer_rad = measured(1);
  }
  cmd.state = heartbeat_state(d.state);
  cmd.mode = static_cast<vio::ControlMode>(static_cast<std::uint8_t>(mode_));
  cmd.cycle = static_cast<std::uint16_t>(index_ & 0xFFFFu);
  const std::uint64_t e2e_total = link_.counters().e2e_rejected();
  cmd.e2e_errors = static_cast<std::uint8_t>(e2e_total > 255 ? 255 : e2e_total);
  // The reason guidance last stopped steering: the faults of a safe state, or the end of the path.
  cmd.safe_state_reason = d.state == SupervisorState::kSafeState ? safe_state_reason(d.trip_faults)
                          : d.state == SupervisorState::kStandby && path_completed_
                              ? vio::kReasonPathComplete
                              : std::uint8_t{0};
  r.frames = link_.encode(cmd);

  // Telemetry.
  t.mode = mode_;
  t.state = d.state;
  t.faults = d.faults;
  t.trip_faults = d.trip_faults;
  t.steering = d.steer;
  t.consecutive_fallbacks = consecutive_fallbacks_;
  t.estimate = e.state;
  t.slip = e.slip;
  t.estimator_status = e.status;
  t.estimator_preparation_s = e.preparation_s;
  t.estimator_feedback_s = e.feedback_s;
  t.link = link_.counters();
  t.command.tractor_rad = cmd.tractor_steer_rad;
  t.command.trailer_rad = cmd.trailer_steer_rad;
  t.path_complete = path_completed_;
  t.off_path = trip_figures_;
  if (estimator_started_ && estimator_ok_) {
    t.tractor_reference = {tractor_ref_.pose(0, 0), tractor_ref_.pose(1, 0),
                           tractor_ref_.pose(2, 0)};
    t.trailer_reference = {trailer_ref_.pose(0, 0), trailer_ref_.pose(1, 0),
                           trailer_ref_.pose(2, 0)};
    t.progress_m = tractor_ref_.progress_m;
    t.path_progress = pv.progress;
    t.tractor_heading_error_rad = pv.tractor.heading_error_rad;
    t.trailer_heading_error_rad = pv.trailer.heading_error_rad;
    const control::PathProjection& pt = tractor_ref_.projection;
    const control::PathProjection& pi = trailer_ref_.projection;
    t.tractor_error_m = pt.distance_m;
    t.trailer_error_m = pi.distance_m;
    t.tractor_on_curve = std::abs(pt.point.curvature_per_m) > control::kCurvedThresholdPerM;
    t.trailer_on_curve = std::abs(pi.point.curvature_per_m) > control::kCurvedThresholdPerM;
  }
  if (solved) {
    t.agents = output_.agents;
    t.preparation_wall_s = output_.preparation_wall_s;
    t.feedback_wall_s = output_.feedback_wall_s;
    const int n = static_cast<int>(output_.predicted_tractor_m.cols());
    t.predicted_points = n < kTelemetryHorizonPoints ? n : kTelemetryHorizonPoints;
    for (int k = 0; k < t.predicted_points; ++k) {
      t.predicted_tractor_m[k][0] = static_cast<float>(output_.predicted_tractor_m(0, k));
      t.predicted_tractor_m[k][1] = static_cast<float>(output_.predicted_tractor_m(1, k));
      t.predicted_trailer_m[k][0] = static_cast<float>(output_.predicted_trailer_m(0, k));
      t.predicted_trailer_m[k][1] = static_cast<float>(output_.predicted_trailer_m(1, k));
    }
  }
  ++index_;
  return r;
}

CommandFrames ControlLoop::safe_frames() const noexcept {
  CommandRequest cmd;
  cmd.steer = false;
  cmd.hold = true;
  cmd.tractor_steer_rad = held_tractor_rad_.load(std::memory_order_relaxed);
  cmd.trailer_steer_rad = held_trailer_rad_.load(std::memory_order_relaxed);
  cmd.state = vio::ControllerState::kSafeState;
  cmd.mode = static_cast<vio::ControlMode>(mode_code_.load(std::memory_order_relaxed));
  cmd.safe_state_reason = safe_state_reason(fault::kWatchdog);
  return link_.encode(cmd);
}

std::string_view to_string(EventKind kind) noexcept {
  switch (kind) {
    case EventKind::kStarted: return "started";
    case EventKind::kModeChanged: return "mode_changed";
    case EventKind::kStateChanged: return "state_changed";
    case EventKind::kFaultRaised: return "fault_raised";
    case EventKind::kFaultCleared: return "fault_cleared";
    case EventKind::kRequestRefused: return "request_refused";
    case EventKind::kPathChanged: return "path_changed";
    case EventKind::kWatchdogTripped: return "watchdog_tripped";
    case EventKind::kStopped: return "stopped";
    case EventKind::kPathComplete: return "path_complete";
    case EventKind::kEstimatorRestarted: return "estimator_restarted";
  }
  return "unknown";
}

}  // namespace hitch::runtime

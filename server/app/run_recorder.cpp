#include "run_recorder.hpp"

#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>

#include "path_figures.hpp"
#include "summary_json.hpp"
#include "telemetry_log.hpp"
#include "wall_clock.hpp"

namespace hitch::app {

RunRecorder::RunRecorder(db::StoreWriter& writer, RunContext context)
    : writer_(writer),
      context_(std::move(context)),
      monotonic_to_unix_ns_(monotonic_to_unix_offset_ns()) {}

void RunRecorder::set_trajectory_id(std::string id) {
  std::lock_guard<std::mutex> lock(trajectory_mutex_);
  context_.trajectory_id = std::move(id);
}

std::int64_t RunRecorder::wall_unix_ns(std::int64_t monotonic_ns) const noexcept {
  return monotonic_ns + monotonic_to_unix_ns_;
}

db::SampleRow RunRecorder::to_row(const runtime::SampleTelemetry& t, std::int64_t run_id,
                                  std::int64_t index, double t_s, std::int64_t wall_unix_ns) {
  db::SampleRow r;
  r.run_id = run_id;
  r.index = index;
  r.t_s = t_s;
  r.wall_unix_ns = wall_unix_ns;
  r.mode = static_cast<std::uint8_t>(t.mode);
  r.state = static_cast<std::uint8_t>(t.state);
  r.faults = t.faults;
  r.steering = t.steering;
  r.x_t_m = t.estimate(control::kXt);
  r.y_t_m = t.estimate(control::kYt);
  r.psi_t_rad = t.estimate(control::kPsiT);
  r.x_i_m = t.estimate(control::kXi);
  r.y_i_m = t.estimate(control::kYi);
  r.psi_i_rad = t.estimate(control::kPsiI);
  r.mu = t.slip.mu;
  r.kappa = t.slip.kappa;
  r.eta = t.slip.eta;
  r.ref_tractor_x_m = t.tractor_reference.x_m;
  r.ref_tractor_y_m = t.tractor_reference.y_m;
  r.ref_trailer_x_m = t.trailer_reference.x_m;
  r.ref_trailer_y_m = t.trailer_reference.y_m;
  r.tractor_error_m = t.tractor_error_m;
  r.trailer_error_m = t.trailer_error_m;
  r.tractor_on_curve = t.tractor_on_curve;
  r.trailer_on_curve = t.trailer_on_curve;
  r.cmd_tractor_rad = t.command.tractor_rad;
  r.cmd_trailer_rad = t.command.trailer_rad;
  r.meas_tractor_rad = t.measured_steer_rad(0);
  r.meas_trailer_rad = t.measured_steer_rad(1);
  r.lateness_s = t.lateness_s;
  r.gnss_to_command_s = t.gnss_to_command_s;
  r.progress_m = t.progress_m;
  r.path_done_m = t.path_progress.done_m;
  r.path_remaining_m = t.path_progress.remaining_m;
  r.time_to_go_s = t.path_progress.time_to_go_s;
  r.agent_count =
      static_cast<std::uint8_t>(t.agents.count < 0 ? 0 : (t.agents.count > 2 ? 2 : t.agents.count));
  for (int k = 0; k < r.agent_count; ++k) {
    const control::AgentReport& a = t.agents.items[static_cast<std::size_t>(k)];
    r.agents[k].agent_id = static_cast<std::uint8_t>(a.agent);
    r.agents[k].status = static_cast<std::uint8_t>(a.status);
    r.agents[k].fallback = a.used_fallback;
    r.agents[k].preparation_s = a.preparation_s;
    r.agents[k].feedback_s = a.feedback_s;
  }
  r.estimator_preparation_s = t.estimator_preparation_s;
  r.estimator_feedback_s = t.estimator_feedback_s;
  r.estimator_status = static_cast<std::uint8_t>(t.estimator_status);
  return r;
}

db::EventRow RunRecorder::to_row(const runtime::RuntimeEvent& e, std::int64_t run_id,
                                 std::int64_t wall_unix_ns) {
  db::EventRow r;
  r.run_id = run_id;
  r.wall_unix_ns = wall_unix_ns;
  r.sample_index = static_cast<std::int64_t>(e.sample_index);
  r.kind = std::string(runtime::to_string(e.kind));
  nlohmann::json d = nlohmann::json::object();
  switch (e.kind) {
    case runtime::EventKind::kModeChanged:
      d["from"] = runtime::to_string(e.from_mode);
      d["to"] = runtime::to_string(e.to_mode);
      break;
    case runtime::EventKind::kStateChanged:
      d["from"] = runtime::to_string(e.from_state);
      d["to"] = runtime::to_string(e.to_state);
      d["faults"] = runtime::fault::names(e.faults);
      if (e.path_complete) {
        d["reason"] = "path_complete";
        d["path"] = path_figures_json(e.figures);
      }
      if ((e.faults & runtime::fault::kOffPath) != 0) d["off_path"] = path_figures_json(e.figures);
      break;
    case runtime::EventKind::kFaultRaised:
      d["faults"] = runtime::fault::names(e.faults);
      if ((e.faults & runtime::fault::kOffPath) != 0) d["off_path"] = path_figures_json(e.figures);
      break;
    case runtime::EventKind::kFaultCleared: d["faults"] = runtime::fault::names(e.faults); break;
    case runtime::EventKind::kRequestRefused:
      d["refusal"] = runtime::to_string(e.refusal);
      d["faults"] = runtime::fault::names(e.faults);
      if (e.refusal == runtime::Refusal::kNotOnPath) {
        d["acquisition"] = path_figures_json(e.figures);
      } else if (e.refusal == runtime::Refusal::kPathComplete) {
        d["path"] = path_figures_json(e.figures);
      }
      break;
    case runtime::EventKind::kPathComplete: d["path"] = path_figures_json(e.figures); break;
    case runtime::EventKind::kEstimatorRestarted: d["distance_m"] = e.distance_m; break;
    default: d["mode"] = runtime::to_string(e.to_mode); break;
  }
  r.detail_json = d.dump();
  return r;
}

void RunRecorder::begin(runtime::Mode mode, std::int64_t time_ns) {
  db::RunStart s;
  s.controller = std::string(runtime::to_string(mode));
  {
    std::lock_guard<std::mutex> lock(trajectory_mutex_);
    s.trajectory_id = context_.trajectory_id;
  }
  s.scenario_or_transport = context_.scenario_or_transport;
  s.started_unix_ms = wall_unix_ns(time_ns) / 1'000'000;
  s.config_json = context_.config_json;
  const std::int64_t id = writer_.begin_run(s);
  run_id_.store(id);
  run_mode_ = mode;
  run_start_ns_ = time_ns;
  run_samples_ = 0;
  metrics_ = std::make_unique<control::MetricsAccumulator>(context_.limits, 36000);
  spdlog::info("run {} started ({})", id, s.controller);
}

void RunRecorder::end(db::RunOutcome outcome, const std::string& reason, std::int64_t time_ns) {
  const std::int64_t id = run_id_.load();
  if (id == 0) return;
  control::RunSummary summary;
  summary.controller = std::string(runtime::to_string(run_mode_));
  summary.solver = "rti";
  summary.scenario = context_.scenario_or_transport;
  summary.metrics = metrics_->summarize();
  db::RunEnd e;
  e.ended_unix_ms = wall_unix_ns(time_ns) / 1'000'000;
  e.outcome = outcome;
  e.reason = reason;
  e.summary_json = to_json(summary).dump();
  writer_.end_run(e);
  spdlog::info("run {} ended: {} ({} samples)", id, reason, run_samples_);
  run_id_.store(0);
  metrics_.reset();
}

void RunRecorder::on_event(const runtime::RuntimeEvent& e) {
  using runtime::EventKind;
  using runtime::SupervisorState;
  if (e.kind == EventKind::kModeChanged && run_id_.load() != 0) {
    end(db::RunOutcome::kStopped, "mode switched to " + std::string(runtime::to_string(e.to_mode)),
        e.time_ns);
    if (e.to_mode != runtime::Mode::kOff) begin(e.to_mode, e.time_ns);
  }
  (void)writer_.submit(to_row(e, run_id_.load(), wall_unix_ns(e.time_ns)));
  if (e.kind == EventKind::kStateChanged) {
    if (e.to_state == SupervisorState::kEngaged && run_id_.load() == 0) {
      begin(e.to_mode, e.time_ns);
    } else if (e.from_state == SupervisorState::kEngaged) {
      if (e.to_state == SupervisorState::kSafeState) {
        std::string reason = "safe state: " + runtime::fault::names(e.faults);
        if ((e.faults & runtime::fault::kOffPath) != 0) {
          reason += " (" + describe_off_path(e.figures) + ")";
        }
        end(db::RunOutcome::kSafeState, reason, e.time_ns);
      } else if (e.path_complete) {
        end(db::RunOutcome::kCompleted, "path complete: " + describe_path_end(e.figures),
            e.time_ns);
      } else {
        end(db::RunOutcome::kStopped, "disengaged", e.time_ns);
      }
    }
  } else if (e.kind == EventKind::kStopped) {
    end(db::RunOutcome::kStopped, "service stopped", e.time_ns);
  }
}

void RunRecorder::on_sample(const runtime::SampleTelemetry& t) {
  const std::int64_t id = run_id_.load();
  if (id == 0) return;
  const double t_s = static_cast<double>(t.started_ns - run_start_ns_) * 1e-9;
  db::SampleRow row = to_row(t, id, run_samples_++, t_s, wall_unix_ns(t.started_ns));
  if (context_.truth) {
    if (const std::optional<TruePoses> truth = context_.truth()) {
      row.has_truth = true;
      row.true_x_t_m = truth->x_t_m;
      row.true_y_t_m = truth->y_t_m;
      row.true_x_i_m = truth->x_i_m;
      row.true_y_i_m = truth->y_i_m;
    }
  }
  (void)writer_.submit(row);
  control::MetricsSample m;
  m.tractor_error_m = t.tractor_error_m;
  m.trailer_error_m = t.trailer_error_m;
  m.tractor_on_curve = t.tractor_on_curve;
  m.trailer_on_curve = t.trailer_on_curve;
  m.command = t.command;
  m.agents = t.agents;
  m.preparation_wall_s = t.preparation_wall_s;
  m.feedback_wall_s = t.feedback_wall_s;
  metrics_->add(m);
}

void RunRecorder::on_tick(const runtime::RuntimeCounters& /*counters*/) {
  const db::WriterStats s = writer_.stats();
  if (s.degraded != degraded_.load()) {
    if (s.degraded) {
      spdlog::error("run store degraded ({}): samples are being dropped, control continues",
                    s.last_error);
    } else {
      spdlog::info("run store recovered");
    }
    degraded_.store(s.degraded);
  }
}

}  // namespace hitch::app

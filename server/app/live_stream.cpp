#include "live_stream.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "json_values.hpp"
#include "path_figures.hpp"
#include "run_recorder.hpp"
#include "wall_clock.hpp"

namespace hitch::app {

namespace {

nlohmann::json horizon(const float (&points)[runtime::kTelemetryHorizonPoints][2], int count) {
  nlohmann::json a = nlohmann::json::array();
  for (int k = 0; k < std::clamp(count, 0, runtime::kTelemetryHorizonPoints); ++k) {
    // float precision (mm at 10 km) is what the record keeps; rounded to cm-free text here.
    a.push_back(
        {std::round(points[k][0] * 1000.0f) / 1000.0, std::round(points[k][1] * 1000.0f) / 1000.0});
  }
  return a;
}

}  // namespace

LiveStream::LiveStream(http::StreamHub& hub, LiveStreamOptions options, TruthSource truth,
                       const RunRecorder* recorder)
    : hub_(hub),
      truth_(std::move(truth)),
      recorder_(recorder),
      monotonic_to_unix_ns_(monotonic_to_unix_offset_ns()) {
  if (!(options.rate_hz > 0.0) || !(options.loop_period_s > 0.0)) {
    throw std::invalid_argument("LiveStream: rate_hz and loop_period_s must be > 0");
  }
  every_samples_ = static_cast<std::uint64_t>(
      std::max(1.0, std::round(1.0 / (options.rate_hz * options.loop_period_s))));
}

std::string LiveStream::telemetry_message(const runtime::SampleTelemetry& t,
                                          const std::optional<TruePoses>& truth,
                                          std::int64_t run_id, std::int64_t wall_unix_ms,
                                          bool storage_degraded) {
  using control::kPsiI;
  using control::kPsiT;
  using control::kXi;
  using control::kXt;
  using control::kYi;
  using control::kYt;
  nlohmann::json j;
  j["type"] = "telemetry";
  j["index"] = t.index;
  j["time_unix_ms"] = wall_unix_ms;
  j["run_id"] = run_id == 0 ? nlohmann::json(nullptr) : nlohmann::json(run_id);
  j["mode"] = runtime::to_string(t.mode);
  j["state"] = runtime::to_string(t.state);
  j["steering"] = t.steering;
  j["faults"] = fault_array(t.faults);
  if (storage_degraded) j["faults"].push_back("storage_degraded");
  j["trip_faults"] = fault_array(t.trip_faults);
  j["estimate"] = {{"tractor",
                    {{"x_m", finite_or_null(t.estimate(kXt))},
                     {"y_m", finite_or_null(t.estimate(kYt))},
                     {"psi_rad", finite_or_null(t.estimate(kPsiT))}}},
                   {"trailer",
                    {{"x_m", finite_or_null(t.estimate(kXi))},
                     {"y_m", finite_or_null(t.estimate(kYi))},
                     {"psi_rad", finite_or_null(t.estimate(kPsiI))}}}};
  if (truth) {
    j["truth"] = {
        {"tractor", {{"x_m", truth->x_t_m}, {"y_m", truth->y_t_m}, {"psi_rad", truth->psi_t_rad}}},
        {"trailer", {{"x_m", truth->x_i_m}, {"y_m", truth->y_i_m}, {"psi_rad", truth->psi_i_rad}}}};
  } else {
    j["truth"] = nullptr;
  }
  j["reference"] = {
      {"tractor", {{"x_m", t.tractor_reference.x_m}, {"y_m", t.tractor_reference.y_m}}},
      {"trailer", {{"x_m", t.trailer_reference.x_m}, {"y_m", t.trailer_reference.y_m}}}};
  j["error_m"] = {{"tractor", finite_or_null(t.tractor_error_m)},
                  {"trailer", finite_or_null(t.trailer_error_m)}};
  j["on_curve"] = {{"tractor", t.tractor_on_curve}, {"trailer", t.trailer_on_curve}};
  j["command_rad"] = {{"tractor", finite_or_null(t.command.tractor_rad)},
                      {"trailer", finite_or_null(t.command.trailer_rad)}};
  j["measured_rad"] = {{"tractor", finite_or_null(t.measured_steer_rad(0))},
                       {"trailer", finite_or_null(t.measured_steer_rad(1))}};
  j["slip"] = {{"mu", finite_or_null(t.slip.mu)},
               {"kappa", finite_or_null(t.slip.kappa)},
               {"eta", finite_or_null(t.slip.eta)}};
  nlohmann::json agents = nlohmann::json::array();
  for (int k = 0; k < std::min(t.agents.count, control::kMaxAgentsPerController); ++k) {
    const control::AgentReport& a = t.agents.items[static_cast<std::size_t>(k)];
    agents.push_back({{"agent", control::to_string(a.agent)},
                      {"status", control::to_string(a.status)},
                      {"iterations", a.iterations},
                      {"preparation", finite_or_null(a.preparation_s)},
                      {"feedback", finite_or_null(a.feedback_s)},
                      {"fallback", a.used_fallback}});
  }
  j["timing_s"] = {
      {"lateness", finite_or_null(t.lateness_s)},
      {"loop", finite_or_null(t.loop_duration_s)},
      {"gnss_to_command",
       t.gnss_to_command_s >= 0.0 ? finite_or_null(t.gnss_to_command_s) : nlohmann::json(nullptr)},
      {"preparation_wall", finite_or_null(t.preparation_wall_s)},
      {"feedback_wall", finite_or_null(t.feedback_wall_s)},
      {"estimator",
       {{"preparation", finite_or_null(t.estimator_preparation_s)},
        {"feedback", finite_or_null(t.estimator_feedback_s)},
        {"status", control::to_string(t.estimator_status)}}},
      {"agents", agents}};
  j["horizon_m"] = {{"tractor", horizon(t.predicted_tractor_m, t.predicted_points)},
                    {"trailer", horizon(t.predicted_trailer_m, t.predicted_points)}};
  j["progress_m"] = finite_or_null(t.progress_m);
  j["progress"] = progress_json(t.path_progress);
  j["path_complete"] = t.path_complete;
  j["off_path"] = path_figures_json(t.off_path);
  j["ages_s"] = {{"tractor_gnss", finite_or_null(t.tractor_gnss_age_s)},
                 {"trailer_gnss", finite_or_null(t.trailer_gnss_age_s)},
                 {"tractor_steer", finite_or_null(t.tractor_steer_age_s)},
                 {"trailer_feedback", finite_or_null(t.trailer_feedback_age_s)}};
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string LiveStream::event_message(const runtime::RuntimeEvent& e, std::int64_t run_id,
                                      std::int64_t wall_unix_ns) {
  const db::EventRow row = RunRecorder::to_row(e, run_id, wall_unix_ns);
  nlohmann::json detail = nlohmann::json::parse(row.detail_json, nullptr, false);
  nlohmann::json j = {{"type", "event"},
                      {"kind", row.kind},
                      {"sample_index", e.sample_index},
                      {"time_unix_ms", wall_unix_ns / 1'000'000},
                      {"run_id", run_id == 0 ? nlohmann::json(nullptr) : nlohmann::json(run_id)},
                      {"detail", detail.is_discarded() ? nlohmann::json(nullptr) : detail}};
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

void LiveStream::on_event(const runtime::RuntimeEvent& e) {
  if (clients_.load() <= 0) return;
  const std::int64_t run = recorder_ != nullptr ? recorder_->current_run() : 0;
  hub_.broadcast(event_message(e, run, e.time_ns + monotonic_to_unix_ns_));
}

void LiveStream::on_sample(const runtime::SampleTelemetry& t) {
  if (clients_.load() <= 0 || t.index % every_samples_ != 0) return;
  const std::int64_t run = recorder_ != nullptr ? recorder_->current_run() : 0;
  std::optional<TruePoses> truth;
  if (truth_) truth = truth_();
  const bool degraded = recorder_ != nullptr && recorder_->degraded();
  hub_.broadcast(telemetry_message(t, truth, run,
                                   (t.started_ns + monotonic_to_unix_ns_) / 1'000'000, degraded));
}

}  // namespace hitch::app

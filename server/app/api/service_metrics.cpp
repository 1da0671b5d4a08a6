#include "api/service_metrics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <string_view>
#include <type_traits>
#include <utility>

#include "api/prometheus_text.hpp"

namespace hitch::app {

namespace detail {
static_assert(static_cast<std::size_t>(runtime::Mode::kDistributed) + 1 == kModes);
static_assert(static_cast<std::size_t>(runtime::SupervisorState::kSafeState) + 1 == kStates);
static_assert(static_cast<std::size_t>(runtime::EventKind::kEstimatorRestarted) + 1 == kEventKinds);
static_assert(static_cast<std::size_t>(control::SolveStatus::kNotRun) + 1 == kStatuses);
static_assert(static_cast<std::size_t>(control::AgentId::kDistributedTrailer) + 1 == kAgents);
static_assert(std::is_trivially_copyable_v<MetricsState>);

void BucketHistogram::observe(double value_s) noexcept {
  if (!std::isfinite(value_s)) return;
  // First bound >= value: the le buckets are inclusive. Past the end: the overflow bucket.
  const auto it = std::lower_bound(kHistogramBoundsS.begin(), kHistogramBoundsS.end(), value_s);
  ++counts[static_cast<std::size_t>(it - kHistogramBoundsS.begin())];
  sum_s += value_s;
}
}  // namespace detail

namespace {
using detail::BucketHistogram;
using detail::MetricsState;

template <typename Enum>
std::size_t index_of(Enum value) noexcept {
  return static_cast<std::size_t>(value);
}

std::string_view mode_label(std::size_t i) {
  return runtime::to_string(static_cast<runtime::Mode>(i));
}
std::string_view state_label(std::size_t i) {
  return runtime::to_string(static_cast<runtime::SupervisorState>(i));
}
std::string_view agent_label(std::size_t i) {
  return control::to_string(static_cast<control::AgentId>(i));
}
std::string_view fault_label(std::size_t bit) {
  return runtime::fault::name(1u << static_cast<unsigned>(bit));
}

constexpr std::array<std::string_view, detail::kSensors> kSensorLabels = {
    "tractor_gnss", "trailer_gnss", "tractor_steer", "trailer_feedback"};

void write_histogram(PrometheusText& w, PromLabels labels, std::string_view name,
                     const BucketHistogram& h) {
  w.histogram(name, labels, kHistogramBoundsS, h.counts, h.sum_s);
}

void write_histogram_family(PrometheusText& w, std::string_view name, std::string_view help,
                            const BucketHistogram& h) {
  w.family(name, help, MetricType::kHistogram);
  write_histogram(w, {}, name, h);
}

void write_timing(PrometheusText& w, const MetricsState& s) {
  write_histogram_family(w, "hitch_loop_lateness_seconds",
                         "Control loop wake-up after the sample was due (started - scheduled).",
                         s.lateness);
  write_histogram_family(w, "hitch_loop_duration_seconds",
                         "Control loop wake-up to the last command frame handed to the bus.",
                         s.loop_duration);
  write_histogram_family(w, "hitch_gnss_to_command_seconds",
                         "Tractor GNSS fix arrival to the steering command frame sent.",
                         s.gnss_to_command);
  write_histogram_family(w, "hitch_estimator_preparation_seconds",
                         "Moving horizon estimator preparation phase, samples where it ran.",
                         s.estimator_preparation);
  write_histogram_family(w, "hitch_estimator_feedback_seconds",
                         "Moving horizon estimator feedback phase, samples where it ran.",
                         s.estimator_feedback);
}

/// Only the agents that reported at least once have series.
void write_agents(PrometheusText& w, const MetricsState& s) {
  const auto per_agent = [&](std::string_view name, std::string_view help,
                             const std::array<BucketHistogram, detail::kAgents>& h) {
    w.family(name, help, MetricType::kHistogram);
    for (std::size_t a = 0; a < detail::kAgents; ++a) {
      if (s.agent_reports[a] > 0) write_histogram(w, {{"agent", agent_label(a)}}, name, h[a]);
    }
  };
  per_agent("hitch_solver_preparation_seconds",
            "NMPC preparation phase per agent (real-time iteration: before the estimate).",
            s.solver_preparation);
  per_agent("hitch_solver_feedback_seconds",
            "NMPC feedback phase per agent (Ipopt: the whole solve).", s.solver_feedback);

  w.family("hitch_solver_failures_total",
           "Agent solves whose result must not be applied, by agent and status.",
           MetricType::kCounter);
  for (std::size_t a = 0; a < detail::kAgents; ++a) {
    for (std::size_t st = 0; st < detail::kStatuses; ++st) {
      const std::uint64_t n = s.solver_failures[a][st];
      if (n == 0) continue;
      w.sample("hitch_solver_failures_total",
               {{"agent", agent_label(a)},
                {"status", control::to_string(static_cast<control::SolveStatus>(st))}},
               n);
    }
  }
  w.family("hitch_solver_fallbacks_total",
           "Agent commands taken from the shifted previous plan, by agent.", MetricType::kCounter);
  for (std::size_t a = 0; a < detail::kAgents; ++a) {
    if (s.agent_reports[a] > 0) {
      w.sample("hitch_solver_fallbacks_total", {{"agent", agent_label(a)}}, s.fallbacks[a]);
    }
  }
}

void write_counts(PrometheusText& w, const MetricsState& s) {
  w.family("hitch_samples_total",
           "Control samples seen by the telemetry consumer, by mode and supervisor state.",
           MetricType::kCounter);
  for (std::size_t m = 0; m < detail::kModes; ++m) {
    for (std::size_t st = 0; st < detail::kStates; ++st) {
      w.sample("hitch_samples_total", {{"mode", mode_label(m)}, {"state", state_label(st)}},
               s.samples[m][st]);
    }
  }
  w.family("hitch_events_total", "Runtime events by kind.", MetricType::kCounter);
  for (std::size_t k = 0; k < detail::kEventKinds; ++k) {
    w.sample("hitch_events_total",
             {{"kind", runtime::to_string(static_cast<runtime::EventKind>(k))}}, s.events[k]);
  }
  w.family("hitch_faults_raised_total", "Faults newly raised, by fault.", MetricType::kCounter);
  for (std::size_t f = 0; f < detail::kFaults; ++f) {
    w.sample("hitch_faults_raised_total", {{"fault", fault_label(f)}}, s.faults_raised[f]);
  }
}

/// The families have no samples before the first sample.
void write_latest(PrometheusText& w, const detail::LatestSample& l) {
  const auto one_hot = [&](std::string_view name, std::string_view help, std::string_view label,
                           std::size_t count, std::size_t active, auto label_of) {
    w.family(name, help, MetricType::kGauge);
    for (std::size_t i = 0; l.valid && i < count; ++i) {
      w.sample(name, {{label, label_of(i)}}, std::uint64_t{i == active ? 1u : 0u});
    }
  };
  one_hot("hitch_mode", "Active control structure of the latest sample (1: active).", "mode",
          detail::kModes, index_of(l.mode), mode_label);
  one_hot("hitch_supervisor_state", "Safety supervisor state of the latest sample (1: current).",
          "state", detail::kStates, index_of(l.state), state_label);
  w.family("hitch_fault_active", "Fault active in the latest sample (1: active).",
           MetricType::kGauge);
  for (std::size_t f = 0; l.valid && f < detail::kFaults; ++f) {
    const bool on = (l.faults & (1u << static_cast<unsigned>(f))) != 0;
    w.sample("hitch_fault_active", {{"fault", fault_label(f)}}, std::uint64_t{on ? 1u : 0u});
  }
  w.family("hitch_tracking_error_meters",
           "Distance of the estimated body point to the path in the latest sample.",
           MetricType::kGauge);
  if (l.valid) {
    w.sample("hitch_tracking_error_meters", {{"body", "tractor"}}, l.tractor_error_m);
    w.sample("hitch_tracking_error_meters", {{"body", "trailer"}}, l.trailer_error_m);
  }
  w.family("hitch_sensor_age_seconds",
           "Age of the newest measurement at the latest sample (+Inf: never received).",
           MetricType::kGauge);
  for (std::size_t i = 0; l.valid && i < detail::kSensors; ++i) {
    w.sample("hitch_sensor_age_seconds", {{"sensor", kSensorLabels[i]}}, l.sensor_age_s[i]);
  }
  w.family("hitch_can_frames_total", "CAN frames of the vehicle link by outcome.",
           MetricType::kCounter);
  if (!l.valid) return;
  const runtime::LinkCounters& c = l.link;
  const std::array<std::pair<std::string_view, std::uint64_t>, 8> kinds = {{
      {"received", c.received},
      {"accepted", c.accepted},
      {"decode_error", c.decode_errors},
      {"e2e_checksum", c.e2e_checksum},
      {"e2e_repeated", c.e2e_repeated},
      {"e2e_stale", c.e2e_stale},
      {"e2e_lost", c.e2e_lost},
      {"ignored", c.ignored},
  }};
  for (const auto& [kind, n] : kinds) w.sample("hitch_can_frames_total", {{"kind", kind}}, n);
}

void counter(PrometheusText& w, std::string_view name, std::string_view help, std::uint64_t n) {
  w.family(name, help, MetricType::kCounter);
  w.sample(name, {}, n);
}
void gauge(PrometheusText& w, std::string_view name, std::string_view help, double v) {
  w.family(name, help, MetricType::kGauge);
  w.sample(name, {}, v);
}
std::uint64_t u64(std::size_t n) { return static_cast<std::uint64_t>(n); }

void write_process(PrometheusText& w, const MetricsInputs& in) {
  w.family("hitch_build_info", "The running hitch build (always 1).", MetricType::kGauge);
  w.sample("hitch_build_info", {{"version", in.version}}, std::uint64_t{1});
  gauge(w, "hitch_uptime_seconds", "Time since the service started.", in.uptime_s);
  const runtime::RuntimeCounters& r = in.runtime;
  counter(w, "hitch_loop_samples_total", "Samples run by the control loop.", r.samples);
  counter(w, "hitch_loop_overruns_total", "Deadlines missed by more than a period (skipped).",
          r.overruns);
  w.family("hitch_telemetry_dropped_total", "Records lost to a full runtime queue, by queue.",
           MetricType::kCounter);
  w.sample("hitch_telemetry_dropped_total", {{"queue", "telemetry"}}, r.telemetry_dropped);
  w.sample("hitch_telemetry_dropped_total", {{"queue", "events"}}, r.events_dropped);
  counter(w, "hitch_watchdog_trips_total", "Safe states sent by the watchdog (loop stalled).",
          r.watchdog_trips);
  counter(w, "hitch_can_send_failures_total", "Command frames the transport refused.",
          r.send_failures);
  counter(w, "hitch_can_receive_errors_total", "Failed receive calls (not timeouts).",
          r.receive_errors);
  gauge(w, "hitch_loop_max_lateness_seconds", "Largest loop lateness since start.",
        r.max_lateness_s);
}

void write_store(PrometheusText& w, const db::WriterStats& s) {
  w.family("hitch_store_queue_depth", "Rows waiting for the store writer.", MetricType::kGauge);
  w.sample("hitch_store_queue_depth", {}, u64(s.queued));
  w.family("hitch_store_rows_written_total", "Rows committed to the run store, by kind.",
           MetricType::kCounter);
  w.sample("hitch_store_rows_written_total", {{"kind", "sample"}}, s.samples_written);
  w.sample("hitch_store_rows_written_total", {{"kind", "event"}}, s.events_written);
  w.family("hitch_store_rows_dropped_total",
           "Rows not written (queue full, degraded, refused), by kind.", MetricType::kCounter);
  w.sample("hitch_store_rows_dropped_total", {{"kind", "sample"}}, s.samples_dropped);
  w.sample("hitch_store_rows_dropped_total", {{"kind", "event"}}, s.events_dropped);
  counter(w, "hitch_store_samples_ignored_total", "Samples submitted outside a run.",
          s.samples_ignored);
  counter(w, "hitch_store_batches_total", "Committed store transactions.", s.batches);
  gauge(w, "hitch_store_last_batch_seconds", "Duration of the last committed batch.",
        s.last_batch_ms / 1e3);
  w.family("hitch_store_degraded", "1 while the store writer is degraded (not writing).",
           MetricType::kGauge);
  w.sample("hitch_store_degraded", {}, std::uint64_t{s.degraded ? 1u : 0u});
  counter(w, "hitch_store_degraded_episodes_total", "Times the store writer became degraded.",
          s.degraded_episodes);
}

void write_http(PrometheusText& w, const http::ServerStats& s, const http::StreamHubStats& st) {
  w.family("hitch_http_connections_open", "Open HTTP connections (WebSocket clients included).",
           MetricType::kGauge);
  w.sample("hitch_http_connections_open", {}, s.connections_open);
  counter(w, "hitch_http_connections_accepted_total", "HTTP connections accepted.",
          s.connections_accepted);
  counter(w, "hitch_http_requests_total", "Complete HTTP requests routed.", s.requests);
  w.family("hitch_http_responses_total", "HTTP responses by status class.", MetricType::kCounter);
  w.sample("hitch_http_responses_total", {{"class", "2xx"}}, s.responses_2xx);
  w.sample("hitch_http_responses_total", {{"class", "3xx"}}, s.responses_3xx);
  w.sample("hitch_http_responses_total", {{"class", "4xx"}}, s.responses_4xx);
  w.sample("hitch_http_responses_total", {{"class", "5xx"}}, s.responses_5xx);
  w.family("hitch_http_rejections_total", "Requests refused by the HTTP server, by reason.",
           MetricType::kCounter);
  const http::RejectionStats& r = s.rejected;
  const std::array<std::pair<std::string_view, std::uint64_t>, 7> reasons = {{
      {"header_too_large", r.header_too_large},
      {"body_too_large", r.body_too_large},
      {"timeout", r.timeout},
      {"bad_request", r.bad_request},
      {"origin_refused", r.origin_refused},
      {"host_refused", r.host_refused},
      {"too_many_connections", r.too_many_connections},
  }};
  for (const auto& [reason, n] : reasons) {
    w.sample("hitch_http_rejections_total", {{"reason", reason}}, n);
  }
  counter(w, "hitch_http_websocket_upgrades_total", "WebSocket upgrades accepted.",
          s.websocket_upgrades);
  w.family("hitch_stream_clients", "Connected live stream clients.", MetricType::kGauge);
  w.sample("hitch_stream_clients", {}, u64(st.clients));
  counter(w, "hitch_stream_messages_sent_total", "Live stream messages written to clients.",
          st.sent);
  counter(w, "hitch_stream_messages_dropped_total",
          "Live stream messages lost to a full client queue.", st.dropped);
}
}  // namespace

void ServiceMetrics::on_event(const runtime::RuntimeEvent& event) {
  const std::lock_guard lock(mutex_);
  const std::size_t kind = index_of(event.kind);
  if (kind < detail::kEventKinds) ++state_.events[kind];
  if (event.kind != runtime::EventKind::kFaultRaised) return;
  for (std::size_t f = 0; f < detail::kFaults; ++f) {
    if ((event.faults & (1u << static_cast<unsigned>(f))) != 0) ++state_.faults_raised[f];
  }
}

void ServiceMetrics::on_sample(const runtime::SampleTelemetry& t) {
  const std::lock_guard lock(mutex_);
  MetricsState& s = state_;
  s.lateness.observe(t.lateness_s);
  s.loop_duration.observe(t.loop_duration_s);
  if (t.gnss_to_command_s >= 0.0) s.gnss_to_command.observe(t.gnss_to_command_s);
  if (t.estimator_status != control::SolveStatus::kNotRun) {
    s.estimator_preparation.observe(t.estimator_preparation_s);
    s.estimator_feedback.observe(t.estimator_feedback_s);
  }
  const int n = std::clamp(t.agents.count, 0, control::kMaxAgentsPerController);
  for (const control::AgentReport& r :
       std::span(t.agents.items).first(static_cast<std::size_t>(n))) {
    const std::size_t a = index_of(r.agent);
    if (a >= detail::kAgents) continue;
    ++s.agent_reports[a];
    s.solver_preparation[a].observe(r.preparation_s);
    s.solver_feedback[a].observe(r.feedback_s);
    const std::size_t status = index_of(r.status);
    if (!control::solve_succeeded(r.status) && status < detail::kStatuses) {
      ++s.solver_failures[a][status];
    }
    if (r.used_fallback) ++s.fallbacks[a];
  }
  const std::size_t mode = index_of(t.mode), state = index_of(t.state);
  if (mode < detail::kModes && state < detail::kStates) ++s.samples[mode][state];

  detail::LatestSample& l = s.latest;
  l.valid = true;
  l.mode = t.mode;
  l.state = t.state;
  l.faults = t.faults;
  l.tractor_error_m = t.tractor_error_m;
  l.trailer_error_m = t.trailer_error_m;
  l.sensor_age_s = {t.tractor_gnss_age_s, t.trailer_gnss_age_s, t.tractor_steer_age_s,
                    t.trailer_feedback_age_s};
  l.link = t.link;
}

std::string ServiceMetrics::render(const MetricsInputs& in) const {
  MetricsState s;
  {
    const std::lock_guard lock(mutex_);
    s = state_;
  }
  PrometheusText w;
  w.reserve(24 * 1024);
  write_process(w, in);
  write_timing(w, s);
  write_agents(w, s);
  write_counts(w, s);
  write_latest(w, s.latest);
  write_store(w, in.store);
  write_http(w, in.http, in.stream);
  return w.take();
}

}  // namespace hitch::app

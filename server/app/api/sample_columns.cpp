#include "api/sample_columns.hpp"

#include <charconv>
#include <cmath>

#include "hitch/control/controllers/agent_report.hpp"
#include "hitch/runtime/options.hpp"
#include "hitch/runtime/supervisor.hpp"

namespace hitch::app::api {

namespace {

// Decimal places written per kind of column (sample_columns.hpp).
constexpr int kTime = 4;      // t_s: 0.1 ms
constexpr int kPosition = 4;  // m: 0.1 mm (RTK GNSS is good to about 1 cm)
constexpr int kAngle = 6;     // rad, and the slip factors: 1 urad
constexpr int kDuration = 7;  // s: 0.1 us

/// Appends one row's cells, each through the writer's callbacks.
class CellWriter {
 public:
  CellWriter(std::string& out, bool json) : out_(out), json_(json) {}
  void begin_row() { first_ = true; }
  /// `v` rounded to `decimals` places (trailing zeros dropped), written from an integer: about
  /// ten times faster than the shortest round-trip form, and half the bytes. Values too large
  /// for that fall back to std::to_chars.
  void number(double v, int decimals) {
    separator();
    if (!std::isfinite(v)) {
      if (json_) out_ += "null";
      return;
    }
    static constexpr double kScale[] = {1, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9};
    const double scaled = v * kScale[decimals];
    if (!(std::fabs(scaled) < 9e15)) {
      char buffer[32];
      const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
      out_.append(buffer, r.ptr);
      return;
    }
    std::int64_t n = std::llround(scaled);
    if (n < 0) {
      out_ += '-';
      n = -n;
    }
    char digits[24];
    int count = 0;
    do {
      digits[count++] = static_cast<char>('0' + n % 10);
      n /= 10;
    } while (n > 0 || count <= decimals);
    int first_kept = 0;  // drop trailing zeros of the fraction
    while (first_kept < decimals && digits[first_kept] == '0') ++first_kept;
    for (int k = count - 1; k >= decimals; --k) out_ += digits[k];
    if (first_kept < decimals) {
      out_ += '.';
      for (int k = decimals - 1; k >= first_kept; --k) out_ += digits[k];
    }
  }
  void integer(std::int64_t v) {
    separator();
    char buffer[24];
    const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
    out_.append(buffer, r.ptr);
  }
  void boolean(bool v) {
    separator();
    out_ += json_ ? (v ? "true" : "false") : (v ? "1" : "0");
  }
  void text(std::string_view v) {  // only our own identifiers: no escaping needed
    separator();
    if (json_) out_ += '"';
    out_ += v;
    if (json_) out_ += '"';
  }
  void null() {
    separator();
    if (json_) out_ += "null";
  }

 private:
  void separator() {
    if (!first_) out_ += ',';
    first_ = false;
  }
  std::string& out_;
  bool json_;
  bool first_ = true;
};

std::string_view mode_name(std::uint8_t code) {
  return code <= 3 ? runtime::to_string(static_cast<runtime::Mode>(code)) : "unknown";
}
std::string_view state_name(std::uint8_t code) {
  return code <= 3 ? runtime::to_string(static_cast<runtime::SupervisorState>(code)) : "unknown";
}
std::string_view status_name(std::uint8_t code) {
  return code <= static_cast<std::uint8_t>(control::SolveStatus::kNotRun)
             ? control::to_string(static_cast<control::SolveStatus>(code))
             : "unknown";
}
std::string_view agent_name(std::uint8_t code) {
  return code <= static_cast<std::uint8_t>(control::AgentId::kDistributedTrailer)
             ? control::to_string(static_cast<control::AgentId>(code))
             : "unknown";
}

void write_row(CellWriter& w, const db::SampleRow& r) {
  w.begin_row();
  w.integer(r.index);
  w.number(r.t_s, kTime);
  w.integer(r.wall_unix_ns / 1'000'000);
  w.text(mode_name(r.mode));
  w.text(state_name(r.state));
  w.integer(r.faults);
  w.boolean(r.steering);
  for (const double v : {r.x_t_m, r.y_t_m}) w.number(v, kPosition);
  w.number(r.psi_t_rad, kAngle);
  for (const double v : {r.x_i_m, r.y_i_m}) w.number(v, kPosition);
  w.number(r.psi_i_rad, kAngle);
  for (const double v : {r.mu, r.kappa, r.eta}) w.number(v, kAngle);
  for (const double v : {r.ref_tractor_x_m, r.ref_tractor_y_m, r.ref_trailer_x_m, r.ref_trailer_y_m,
                         r.tractor_error_m, r.trailer_error_m}) {
    w.number(v, kPosition);
  }
  w.boolean(r.tractor_on_curve);
  w.boolean(r.trailer_on_curve);
  for (const double v :
       {r.cmd_tractor_rad, r.cmd_trailer_rad, r.meas_tractor_rad, r.meas_trailer_rad}) {
    w.number(v, kAngle);
  }
  w.number(r.lateness_s, kDuration);
  w.number(r.gnss_to_command_s, kDuration);
  w.number(r.progress_m, kPosition);
  for (int k = 0; k < 2; ++k) {
    if (k < r.agent_count) {
      const db::SampleRow::Agent& a = r.agents[k];
      w.text(agent_name(a.agent_id));
      w.text(status_name(a.status));
      w.boolean(a.fallback);
      w.number(a.preparation_s, kDuration);
      w.number(a.feedback_s, kDuration);
    } else {
      for (int c = 0; c < 5; ++c) w.null();
    }
  }
  w.number(r.estimator_preparation_s, kDuration);
  w.number(r.estimator_feedback_s, kDuration);
  w.text(status_name(r.estimator_status));
  if (r.has_truth) {
    for (const double v : {r.true_x_t_m, r.true_y_t_m, r.true_x_i_m, r.true_y_i_m}) {
      w.number(v, kPosition);
    }
  } else {
    for (int c = 0; c < 4; ++c) w.null();
  }
  w.number(r.path_done_m, kPosition);
  w.number(r.path_remaining_m, kPosition);
  w.number(r.time_to_go_s, kTime);
}

}  // namespace

const std::vector<std::string_view>& sample_columns() {
  static const std::vector<std::string_view> columns = {"index",
                                                        "t_s",
                                                        "wall_unix_ms",
                                                        "mode",
                                                        "state",
                                                        "faults",
                                                        "steering",
                                                        "x_t_m",
                                                        "y_t_m",
                                                        "psi_t_rad",
                                                        "x_i_m",
                                                        "y_i_m",
                                                        "psi_i_rad",
                                                        "mu",
                                                        "kappa",
                                                        "eta",
                                                        "ref_tractor_x_m",
                                                        "ref_tractor_y_m",
                                                        "ref_trailer_x_m",
                                                        "ref_trailer_y_m",
                                                        "tractor_error_m",
                                                        "trailer_error_m",
                                                        "tractor_on_curve",
                                                        "trailer_on_curve",
                                                        "cmd_tractor_rad",
                                                        "cmd_trailer_rad",
                                                        "meas_tractor_rad",
                                                        "meas_trailer_rad",
                                                        "lateness_s",
                                                        "gnss_to_command_s",
                                                        "progress_m",
                                                        "agent0",
                                                        "agent0_status",
                                                        "agent0_fallback",
                                                        "agent0_preparation_s",
                                                        "agent0_feedback_s",
                                                        "agent1",
                                                        "agent1_status",
                                                        "agent1_fallback",
                                                        "agent1_preparation_s",
                                                        "agent1_feedback_s",
                                                        "estimator_preparation_s",
                                                        "estimator_feedback_s",
                                                        "estimator_status",
                                                        "true_x_t_m",
                                                        "true_y_t_m",
                                                        "true_x_i_m",
                                                        "true_y_i_m",
                                                        "path_done_m",
                                                        "path_remaining_m",
                                                        "time_to_go_s"};
  return columns;
}

std::string samples_json(std::int64_t run_id, const std::vector<db::SampleRow>& rows) {
  std::string out;
  out.reserve(64 + rows.size() * 420);
  out += "{\"run_id\":" + std::to_string(run_id) + ",\"columns\":[";
  bool first = true;
  for (const std::string_view c : sample_columns()) {
    if (!first) out += ',';
    first = false;
    out += '"';
    out += c;
    out += '"';
  }
  out += "],\"rows\":[";
  CellWriter w(out, true);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (i > 0) out += ',';
    out += '[';
    write_row(w, rows[i]);
    out += ']';
  }
  out += "]}";
  return out;
}

std::string samples_csv(const std::vector<db::SampleRow>& rows) {
  std::string out;
  out.reserve(512 + rows.size() * 400);
  bool first = true;
  for (const std::string_view c : sample_columns()) {
    if (!first) out += ',';
    first = false;
    out += c;
  }
  out += '\n';
  CellWriter w(out, false);
  for (const db::SampleRow& r : rows) {
    write_row(w, r);
    out += '\n';
  }
  return out;
}

control::RunSummary summary_of_rows(const std::vector<db::SampleRow>& rows,
                                    const std::string& controller, const std::string& scenario,
                                    const control::SteeringLimits& limits) {
  control::MetricsAccumulator metrics(limits, rows.size() + 1);
  for (const db::SampleRow& r : rows) {
    control::MetricsSample m;
    m.tractor_error_m = r.tractor_error_m;
    m.trailer_error_m = r.trailer_error_m;
    m.tractor_on_curve = r.tractor_on_curve;
    m.trailer_on_curve = r.trailer_on_curve;
    m.command.tractor_rad = r.cmd_tractor_rad;
    m.command.trailer_rad = r.cmd_trailer_rad;
    m.agents.count = std::min<int>(r.agent_count, control::kMaxAgentsPerController);
    for (int k = 0; k < m.agents.count; ++k) {
      control::AgentReport& a = m.agents.items[static_cast<std::size_t>(k)];
      a.agent = static_cast<control::AgentId>(r.agents[k].agent_id);
      a.status = static_cast<control::SolveStatus>(r.agents[k].status);
      a.used_fallback = r.agents[k].fallback;
      a.preparation_s = r.agents[k].preparation_s;
      a.feedback_s = r.agents[k].feedback_s;
      a.overall_s = a.preparation_s + a.feedback_s;
      m.preparation_wall_s += a.preparation_s;
      m.feedback_wall_s += a.feedback_s;
    }
    metrics.add(m);
  }
  control::RunSummary summary;
  summary.controller = controller;
  summary.solver = "rti";
  summary.scenario = scenario;
  summary.metrics = metrics.summarize();
  return summary;
}

}  // namespace hitch::app::api

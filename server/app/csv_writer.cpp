#include "csv_writer.hpp"

#include <array>
#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <string>

namespace hitch::app {
namespace {

constexpr std::array<std::string_view, 59> kColumns{
    // sample
    "index", "time_s",
    // true state
    "x_t_m", "y_t_m", "psi_t_rad", "x_i_m", "y_i_m", "psi_i_rad",
    // estimate
    "est_x_t_m", "est_y_t_m", "est_psi_t_rad", "est_x_i_m", "est_y_i_m", "est_psi_i_rad",
    // true and measured steering angles
    "delta_t_rad", "delta_i_rad", "meas_delta_t_rad", "meas_delta_i_rad",
    // true and estimated slip parameters, estimator status and times
    "mu", "kappa", "eta", "est_mu", "est_kappa", "est_eta", "estimator_status",
    "estimator_preparation_ms", "estimator_feedback_ms",
    // first reference point of each body
    "ref_tractor_x_m", "ref_tractor_y_m", "ref_tractor_yaw_rad", "ref_trailer_x_m",
    "ref_trailer_y_m", "ref_trailer_yaw_rad",
    // command and errors
    "cmd_delta_t_rad", "cmd_delta_i_rad", "tractor_error_m", "tractor_on_curve", "trailer_error_m",
    "trailer_on_curve",
    // agent slots
    "agent0_name", "agent0_status", "agent0_iterations", "agent0_preparation_ms",
    "agent0_feedback_ms", "agent0_overall_ms", "agent0_fallback", "agent1_name", "agent1_status",
    "agent1_iterations", "agent1_preparation_ms", "agent1_feedback_ms", "agent1_overall_ms",
    "agent1_fallback",
    // the supervisor and the loop's own (estimated) errors
    "state", "faults", "trip_faults", "steering", "est_tractor_error_m", "est_trailer_error_m"};

constexpr double kMsPerS = 1000.0;

/// Appends ",<value>" (or just the value for the first column) with %.9g.
void put(std::string& line, double value) {
  char buf[32];
  const int n = std::snprintf(buf, sizeof buf, "%.9g", value);
  if (!line.empty()) line += ',';
  line.append(buf, static_cast<std::size_t>(n > 0 ? n : 0));
}

void put(std::string& line, std::int64_t value) {
  if (!line.empty()) line += ',';
  line += std::to_string(value);
}

void put(std::string& line, int value) { put(line, static_cast<std::int64_t>(value)); }

void put(std::string& line, std::string_view text) {
  if (!line.empty()) line += ',';
  line += text;
}

void put_agent(std::string& line, const control::AgentReports& agents, int slot) {
  if (slot >= agents.count) {
    line.append(7, ',');  // seven empty cells: name, status, iterations, three times, fallback
    return;
  }
  const control::AgentReport& a = agents.items[static_cast<std::size_t>(slot)];
  put(line, control::to_string(a.agent));
  put(line, control::to_string(a.status));
  put(line, a.iterations);
  put(line, a.preparation_s * kMsPerS);
  put(line, a.feedback_s * kMsPerS);
  put(line, a.overall_s * kMsPerS);
  put(line, a.used_fallback ? 1 : 0);
}

}  // namespace

std::span<const std::string_view> csv_columns() noexcept { return kColumns; }

CsvSampleWriter::CsvSampleWriter(std::ostream& out) : out_(out) {
  line_.reserve(512);
  for (const std::string_view c : kColumns) put(line_, c);
  line_ += '\n';
  out_ << line_;
}

void CsvSampleWriter::on_sample(const runtime::SampleTelemetry& t,
                                const simulation::VehicleTruth& truth) {
  line_.clear();
  put(line_, static_cast<std::int64_t>(t.index));
  put(line_, truth.time_s);
  for (int i = 0; i < control::kStateDim; ++i) put(line_, truth.state(i));
  for (int i = 0; i < control::kStateDim; ++i) put(line_, t.estimate(i));
  put(line_, truth.steer_rad(control::kDeltaT));
  put(line_, truth.steer_rad(control::kDeltaI));
  put(line_, t.measured_steer_rad(control::kDeltaT));
  put(line_, t.measured_steer_rad(control::kDeltaI));
  put(line_, truth.slip.mu);
  put(line_, truth.slip.kappa);
  put(line_, truth.slip.eta);
  put(line_, t.slip.mu);
  put(line_, t.slip.kappa);
  put(line_, t.slip.eta);
  put(line_, control::to_string(t.estimator_status));
  put(line_, t.estimator_preparation_s * kMsPerS);
  put(line_, t.estimator_feedback_s * kMsPerS);
  for (const control::Pose2* p : {&t.tractor_reference, &t.trailer_reference}) {
    put(line_, p->x_m);
    put(line_, p->y_m);
    put(line_, p->yaw_rad);
  }
  put(line_, t.command.tractor_rad);
  put(line_, t.command.trailer_rad);
  put(line_, truth.tractor_error_m);
  put(line_, truth.tractor_on_curve ? 1 : 0);
  put(line_, truth.trailer_error_m);
  put(line_, truth.trailer_on_curve ? 1 : 0);
  put_agent(line_, t.agents, 0);
  put_agent(line_, t.agents, 1);
  put(line_, runtime::to_string(t.state));
  put(line_, static_cast<std::int64_t>(t.faults));
  put(line_, static_cast<std::int64_t>(t.trip_faults));
  put(line_, t.steering ? 1 : 0);
  put(line_, t.tractor_error_m);
  put(line_, t.trailer_error_m);
  line_ += '\n';
  out_ << line_;
  ++rows_;
}

}  // namespace hitch::app

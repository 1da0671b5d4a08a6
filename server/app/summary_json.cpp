#include "summary_json.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>

namespace hitch::app {
namespace {

using control::AgentId;
using control::AgentTimingSummary;
using control::ErrorStats;
using control::RunSummary;
using control::TimingStats;
using nlohmann::json;

constexpr double kMsPerS = 1000.0;

// ---------------------------------------------------------------------------------------------
// Writing

json error_json(const ErrorStats& e) {
  return json{{"mean", e.mean_m}, {"max", e.max_m}, {"samples", e.samples}};
}

json timing_json(const TimingStats& t) {
  return json{
      {"median", t.median_s * kMsPerS}, {"p95", t.p95_s * kMsPerS}, {"max", t.max_s * kMsPerS}};
}

json agent_json(const AgentTimingSummary& a) {
  return json{{"agent", std::string(control::to_string(a.agent))},
              {"samples", a.samples},
              {"preparation", timing_json(a.preparation)},
              {"feedback", timing_json(a.feedback)},
              {"overall", timing_json(a.overall)}};
}

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

json slip_json(double final_estimate, double mean_estimate, double final_truth, double mean_truth) {
  return json{{"final", final_estimate},
              {"mean", mean_estimate},
              {"true_final", final_truth},
              {"true_mean", mean_truth}};
}

json abs_error_json(const control::AbsErrorStats& e, double scale) {
  return json{{"mean", e.mean * scale}, {"max", e.max * scale}};
}

json estimator_json(const control::EstimatorSummary& e) {
  return json{
      {"solver", e.solver},
      {"samples", e.samples},
      {"failures", e.failures},
      {"timing_ms",
       {{"preparation", timing_json(e.preparation)},
        {"feedback", timing_json(e.feedback)},
        {"overall", timing_json(e.overall)}}},
      {"slip",
       {{"mu",
         slip_json(e.final_estimate.mu, e.mean_estimate.mu, e.final_truth.mu, e.mean_truth.mu)},
        {"kappa", slip_json(e.final_estimate.kappa, e.mean_estimate.kappa, e.final_truth.kappa,
                            e.mean_truth.kappa)},
        {"eta", slip_json(e.final_estimate.eta, e.mean_estimate.eta, e.final_truth.eta,
                          e.mean_truth.eta)}}},
      {"yaw_error_deg",
       {{"tractor", abs_error_json(e.tractor_yaw_rad, kDegPerRad)},
        {"trailer", abs_error_json(e.trailer_yaw_rad, kDegPerRad)}}},
      {"position_error_m",
       {{"tractor", abs_error_json(e.tractor_position_m, 1.0)},
        {"trailer", abs_error_json(e.trailer_position_m, 1.0)}}},
  };
}

// ---------------------------------------------------------------------------------------------
// Reading: every accessor names the full path of the field it looks at.

[[noreturn]] void fail(const std::string& path, std::string_view what) {
  throw std::invalid_argument("run summary JSON: " + std::string(what) + " at '" +
                              (path.empty() ? std::string("(root)") : path) + "'");
}

std::string child_path(const std::string& parent, std::string_view key) {
  return parent.empty() ? std::string(key) : parent + "." + std::string(key);
}

const json& object_at(const json& value, const std::string& path) {
  if (!value.is_object()) fail(path, "expected an object");
  return value;
}

const json& member(const json& parent, const std::string& parent_path, std::string_view key) {
  object_at(parent, parent_path);
  const auto it = parent.find(key);
  if (it == parent.end()) fail(child_path(parent_path, key), "missing field");
  return *it;
}

double read_double(const json& parent, const std::string& parent_path, std::string_view key) {
  const json& v = member(parent, parent_path, key);
  if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();  // how non-finite is written
  if (!v.is_number()) fail(child_path(parent_path, key), "expected a number");
  return v.get<double>();
}

int to_int(const json& v, const std::string& path) {
  if (!v.is_number_integer()) fail(path, "expected an integer");
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
      fail(path, "integer out of range");
    }
    return static_cast<int>(u);
  }
  const auto i = v.get<std::int64_t>();
  if (i < std::numeric_limits<int>::min() || i > std::numeric_limits<int>::max()) {
    fail(path, "integer out of range");
  }
  return static_cast<int>(i);
}

int read_int(const json& parent, const std::string& parent_path, std::string_view key) {
  return to_int(member(parent, parent_path, key), child_path(parent_path, key));
}

int read_optional_int(const json& parent, const std::string& parent_path, std::string_view key) {
  object_at(parent, parent_path);
  const auto it = parent.find(key);
  return it == parent.end() ? 0 : to_int(*it, child_path(parent_path, key));
}

std::uint64_t read_u64(const json& parent, const std::string& parent_path, std::string_view key) {
  const json& v = member(parent, parent_path, key);
  if (v.is_number_unsigned()) return v.get<std::uint64_t>();
  if (v.is_number_integer() && v.get<std::int64_t>() >= 0) {
    return static_cast<std::uint64_t>(v.get<std::int64_t>());
  }
  fail(child_path(parent_path, key), "expected a non-negative integer");
}

std::string read_string(const json& parent, const std::string& parent_path, std::string_view key) {
  const json& v = member(parent, parent_path, key);
  if (!v.is_string()) fail(child_path(parent_path, key), "expected a string");
  return v.get<std::string>();
}

ErrorStats read_error(const json& parent, const std::string& parent_path, std::string_view key) {
  const std::string path = child_path(parent_path, key);
  const json& v = member(parent, parent_path, key);
  ErrorStats e;
  e.mean_m = read_double(v, path, "mean");
  e.max_m = read_double(v, path, "max");
  e.samples = read_optional_int(v, path, "samples");
  return e;
}

TimingStats read_timing(const json& parent, const std::string& parent_path, std::string_view key) {
  const std::string path = child_path(parent_path, key);
  const json& v = member(parent, parent_path, key);
  TimingStats t;
  t.median_s = read_double(v, path, "median") / kMsPerS;
  t.p95_s = read_double(v, path, "p95") / kMsPerS;
  t.max_s = read_double(v, path, "max") / kMsPerS;
  return t;
}

AgentId read_agent(const json& parent, const std::string& parent_path) {
  const std::string name = read_string(parent, parent_path, "agent");
  for (int k = 0; k < control::kAgentCount; ++k) {
    const auto id = static_cast<AgentId>(k);
    if (control::to_string(id) == name) return id;
  }
  fail(child_path(parent_path, "agent"), "unknown agent '" + name + "'");
}

control::AbsErrorStats read_abs_error(const json& parent, const std::string& parent_path,
                                      std::string_view key, double scale) {
  const std::string path = child_path(parent_path, key);
  const json& v = member(parent, parent_path, key);
  return {read_double(v, path, "mean") / scale, read_double(v, path, "max") / scale};
}

/// The "estimator" object (optional in a summary: absent means no estimator ran).
control::EstimatorSummary read_estimator(const json& e, const std::string& path) {
  control::EstimatorSummary out;
  out.solver = read_string(e, path, "solver");
  out.samples = read_int(e, path, "samples");
  out.failures = read_int(e, path, "failures");
  const std::string timing_path = child_path(path, "timing_ms");
  const json& timing = member(e, path, "timing_ms");
  out.preparation = read_timing(timing, timing_path, "preparation");
  out.feedback = read_timing(timing, timing_path, "feedback");
  out.overall = read_timing(timing, timing_path, "overall");
  const std::string slip_path = child_path(path, "slip");
  const json& slip = member(e, path, "slip");
  const auto read_slip = [&](std::string_view name, double& final_estimate, double& mean_estimate,
                             double& final_truth, double& mean_truth) {
    const std::string p = child_path(slip_path, name);
    const json& v = member(slip, slip_path, name);
    final_estimate = read_double(v, p, "final");
    mean_estimate = read_double(v, p, "mean");
    final_truth = read_double(v, p, "true_final");
    mean_truth = read_double(v, p, "true_mean");
  };
  read_slip("mu", out.final_estimate.mu, out.mean_estimate.mu, out.final_truth.mu,
            out.mean_truth.mu);
  read_slip("kappa", out.final_estimate.kappa, out.mean_estimate.kappa, out.final_truth.kappa,
            out.mean_truth.kappa);
  read_slip("eta", out.final_estimate.eta, out.mean_estimate.eta, out.final_truth.eta,
            out.mean_truth.eta);
  const std::string yaw_path = child_path(path, "yaw_error_deg");
  const json& yaw = member(e, path, "yaw_error_deg");
  out.tractor_yaw_rad = read_abs_error(yaw, yaw_path, "tractor", kDegPerRad);
  out.trailer_yaw_rad = read_abs_error(yaw, yaw_path, "trailer", kDegPerRad);
  const std::string pos_path = child_path(path, "position_error_m");
  const json& pos = member(e, path, "position_error_m");
  out.tractor_position_m = read_abs_error(pos, pos_path, "tractor", 1.0);
  out.trailer_position_m = read_abs_error(pos, pos_path, "trailer", 1.0);
  return out;
}

RunSummary read_summary(const json& j, const std::string& path) {
  object_at(j, path);
  RunSummary s;
  s.controller = read_string(j, path, "controller");
  s.solver = read_string(j, path, "solver");
  s.scenario = read_string(j, path, "scenario");
  s.seed = read_u64(j, path, "seed");
  control::RunMetrics& m = s.metrics;
  m.samples = read_int(j, path, "samples");

  const std::string errors_path = child_path(path, "errors_m");
  const json& errors = member(j, path, "errors_m");
  const std::string tractor_path = child_path(errors_path, "tractor");
  const json& tractor = member(errors, errors_path, "tractor");
  m.errors.tractor_straight = read_error(tractor, tractor_path, "straight");
  m.errors.tractor_curved = read_error(tractor, tractor_path, "curved");
  const std::string trailer_path = child_path(errors_path, "trailer");
  const json& trailer = member(errors, errors_path, "trailer");
  m.errors.trailer_straight = read_error(trailer, trailer_path, "straight");
  m.errors.trailer_curved = read_error(trailer, trailer_path, "curved");

  const std::string timing_path = child_path(path, "timing_ms");
  const json& timing = member(j, path, "timing_ms");
  if (!timing.is_array()) fail(timing_path, "expected an array");
  m.timing.reserve(timing.size());
  for (std::size_t i = 0; i < timing.size(); ++i) {
    const std::string entry_path = timing_path + "[" + std::to_string(i) + "]";
    const json& entry = object_at(timing[i], entry_path);
    AgentTimingSummary a;
    a.agent = read_agent(entry, entry_path);
    a.samples = read_optional_int(entry, entry_path, "samples");
    a.preparation = read_timing(entry, entry_path, "preparation");
    a.feedback = read_timing(entry, entry_path, "feedback");
    a.overall = read_timing(entry, entry_path, "overall");
    m.timing.push_back(a);
  }

  m.solver_failures = read_int(j, path, "solver_failures");
  m.fallback_commands = read_optional_int(j, path, "fallback_commands");
  m.bound_violations = read_int(j, path, "bound_violations");
  if (j.contains("sample_wall_ms")) {
    const std::string wall_path = child_path(path, "sample_wall_ms");
    const json& wall = object_at(j.at("sample_wall_ms"), wall_path);
    m.preparation_wall = read_timing(wall, wall_path, "preparation");
    m.feedback_wall = read_timing(wall, wall_path, "feedback");
    m.overall_wall = read_timing(wall, wall_path, "overall");
  }
  if (j.contains("estimator")) {
    s.estimator = read_estimator(object_at(j.at("estimator"), child_path(path, "estimator")),
                                 child_path(path, "estimator"));
  }
  return s;
}

}  // namespace

json to_json(const RunSummary& summary) {
  const control::RunMetrics& m = summary.metrics;
  json timing = json::array();
  for (const auto& agent : m.timing) timing.push_back(agent_json(agent));
  json out{
      {"controller", summary.controller},
      {"solver", summary.solver},
      {"scenario", summary.scenario},
      {"seed", summary.seed},
      {"samples", m.samples},
      {"errors_m",
       {{"tractor",
         {{"straight", error_json(m.errors.tractor_straight)},
          {"curved", error_json(m.errors.tractor_curved)}}},
        {"trailer",
         {{"straight", error_json(m.errors.trailer_straight)},
          {"curved", error_json(m.errors.trailer_curved)}}}}},
      {"timing_ms", std::move(timing)},
      {"solver_failures", m.solver_failures},
      {"fallback_commands", m.fallback_commands},
      {"bound_violations", m.bound_violations},
      {"sample_wall_ms",
       {{"preparation", timing_json(m.preparation_wall)},
        {"feedback", timing_json(m.feedback_wall)},
        {"overall", timing_json(m.overall_wall)}}},
  };
  if (!summary.estimator.solver.empty()) out["estimator"] = estimator_json(summary.estimator);
  return out;
}

RunSummary summary_from_json(const json& json_value) { return read_summary(json_value, ""); }

json compare_to_json(const std::vector<RunSummary>& runs) {
  json array = json::array();
  for (const auto& run : runs) array.push_back(to_json(run));
  return json{{"runs", std::move(array)}};
}

std::vector<RunSummary> compare_from_json(const json& json_value) {
  const json& runs = member(json_value, "", "runs");
  if (!runs.is_array()) fail("runs", "expected an array");
  std::vector<RunSummary> out;
  out.reserve(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    out.push_back(read_summary(runs[i], "runs[" + std::to_string(i) + "]"));
  }
  return out;
}

}  // namespace hitch::app

#include "hitch/control/metrics/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hitch::control {
namespace {

constexpr std::array<PaperTableIRow, 3> kPaperTableI{{
    {"centralized", 0.065, 0.50, 0.036, 0.41},
    {"distributed", 0.071, 0.55, 0.049, 0.49},
    {"decentralized", 0.079, 0.60, 0.054, 0.56},
}};

constexpr std::array<PaperTableIIRow, 5> kPaperTableII{{
    {AgentId::kCentralized, 6.6632, 0.1345, 6.7977},
    {AgentId::kDistributedTractor, 5.9236, 0.0326, 5.9562},
    {AgentId::kDistributedTrailer, 3.8407, 0.0818, 3.9225},
    {AgentId::kDecentralizedTractor, 1.1816, 0.0313, 1.2129},
    {AgentId::kDecentralizedTrailer, 1.2540, 0.0541, 1.3081},
}};

bool within(double value_rad, double max_rad) noexcept {
  return std::isfinite(value_rad) && std::abs(value_rad) <= max_rad + kBoundToleranceRad;
}

}  // namespace

void MetricsAccumulator::ErrorAccumulator::add(double error_m) noexcept {
  sum_m += error_m;
  // Sticky NaN: once a non-finite error was seen, max stays NaN (std::max would drop it).
  if (std::isnan(error_m) || std::isnan(max_m)) {
    max_m = std::numeric_limits<double>::quiet_NaN();
  } else if (samples == 0 || error_m > max_m) {
    max_m = error_m;
  }
  ++samples;
}

ErrorStats MetricsAccumulator::ErrorAccumulator::stats() const noexcept {
  ErrorStats out;
  out.samples = samples;
  if (samples > 0) {
    out.mean_m = sum_m / static_cast<double>(samples);
    out.max_m = max_m;
  }
  return out;
}

MetricsAccumulator::MetricsAccumulator(const SteeringLimits& limits, std::size_t expected_samples)
    : limits_(limits) {
  wall_.preparation_s.reserve(expected_samples);
  wall_.feedback_s.reserve(expected_samples);
  wall_.overall_s.reserve(expected_samples);
  for (auto& series : series_) {
    series.preparation_s.reserve(expected_samples);
    series.feedback_s.reserve(expected_samples);
    series.overall_s.reserve(expected_samples);
  }
}

void MetricsAccumulator::add(const MetricsSample& sample) {
  ++samples_;
  (sample.tractor_on_curve ? tractor_curved_ : tractor_straight_).add(sample.tractor_error_m);
  (sample.trailer_on_curve ? trailer_curved_ : trailer_straight_).add(sample.trailer_error_m);
  if (!command_within_limits(sample.command, limits_)) ++bound_violations_;
  wall_.preparation_s.push_back(sample.preparation_wall_s);
  wall_.feedback_s.push_back(sample.feedback_wall_s);
  wall_.overall_s.push_back(sample.preparation_wall_s + sample.feedback_wall_s);

  const int count = std::clamp(sample.agents.count, 0, kMaxAgentsPerController);
  for (int k = 0; k < count; ++k) {
    const AgentReport& report = sample.agents.items[static_cast<std::size_t>(k)];
    if (!solve_succeeded(report.status)) ++solver_failures_;
    if (report.used_fallback) ++fallback_commands_;

    const auto index = static_cast<std::size_t>(report.agent);
    if (index >= series_.size()) continue;
    TimingSeries& series = series_[index];
    // An agent's series is empty exactly until its first report since construction or clear().
    if (series.overall_s.empty()) order_[static_cast<std::size_t>(agents_seen_++)] = report.agent;
    series.preparation_s.push_back(report.preparation_s);
    series.feedback_s.push_back(report.feedback_s);
    series.overall_s.push_back(report.overall_s);
  }
}

RunMetrics MetricsAccumulator::summarize() const {
  RunMetrics out;
  out.samples = samples_;
  out.errors.tractor_straight = tractor_straight_.stats();
  out.errors.tractor_curved = tractor_curved_.stats();
  out.errors.trailer_straight = trailer_straight_.stats();
  out.errors.trailer_curved = trailer_curved_.stats();
  out.solver_failures = solver_failures_;
  out.fallback_commands = fallback_commands_;
  out.bound_violations = bound_violations_;
  out.preparation_wall = timing_stats(wall_.preparation_s);
  out.feedback_wall = timing_stats(wall_.feedback_s);
  out.overall_wall = timing_stats(wall_.overall_s);

  out.timing.reserve(static_cast<std::size_t>(agents_seen_));
  for (std::size_t j = 0; j < static_cast<std::size_t>(agents_seen_); ++j) {
    const AgentId agent = order_[j];
    const TimingSeries& series = series_[static_cast<std::size_t>(agent)];
    AgentTimingSummary summary;
    summary.agent = agent;
    summary.samples = static_cast<int>(series.overall_s.size());
    summary.preparation = timing_stats(series.preparation_s);
    summary.feedback = timing_stats(series.feedback_s);
    summary.overall = timing_stats(series.overall_s);
    out.timing.push_back(summary);
  }
  return out;
}

void MetricsAccumulator::clear() {
  samples_ = 0;
  tractor_straight_ = {};
  tractor_curved_ = {};
  trailer_straight_ = {};
  trailer_curved_ = {};
  wall_.preparation_s.clear();
  wall_.feedback_s.clear();
  wall_.overall_s.clear();
  for (auto& series : series_) {
    series.preparation_s.clear();
    series.feedback_s.clear();
    series.overall_s.clear();
  }
  agents_seen_ = 0;
  solver_failures_ = 0;
  fallback_commands_ = 0;
  bound_violations_ = 0;
}

double percentile_of_sorted(std::span<const double> sorted_values, double fraction) noexcept {
  if (sorted_values.empty()) return 0.0;
  const double p = std::isnan(fraction) ? 0.5 : std::clamp(fraction, 0.0, 1.0);
  const double h = static_cast<double>(sorted_values.size() - 1) * p;
  const double lower = std::floor(h);
  const auto i = static_cast<std::size_t>(lower);
  if (i + 1 >= sorted_values.size()) return sorted_values.back();
  const double weight = h - lower;
  return sorted_values[i] + weight * (sorted_values[i + 1] - sorted_values[i]);
}

TimingStats timing_stats(std::span<const double> values_s) {
  TimingStats out;
  if (values_s.empty()) return out;
  std::vector<double> sorted(values_s.begin(), values_s.end());
  // NaN sorts last (a strict weak order, unlike operator<), so a NaN time shows up as max.
  std::sort(sorted.begin(), sorted.end(),
            [](double a, double b) { return a < b || (!std::isnan(a) && std::isnan(b)); });
  out.median_s = percentile_of_sorted(sorted, 0.5);
  out.p95_s = percentile_of_sorted(sorted, 0.95);
  out.max_s = sorted.back();
  return out;
}

bool command_within_limits(const SteeringCommand& command, const SteeringLimits& limits) noexcept {
  return within(command.tractor_rad, limits.tractor_max_rad) &&
         within(command.trailer_rad, limits.trailer_max_rad);
}

std::span<const PaperTableIRow> paper_table_i() noexcept { return kPaperTableI; }

std::span<const PaperTableIIRow> paper_table_ii() noexcept { return kPaperTableII; }

const PaperTableIRow* find_paper_table_i(std::string_view controller) noexcept {
  for (const auto& row : kPaperTableI) {
    if (row.controller == controller) return &row;
  }
  return nullptr;
}

const PaperTableIIRow* find_paper_table_ii(AgentId agent) noexcept {
  for (const auto& row : kPaperTableII) {
    if (row.agent == agent) return &row;
  }
  return nullptr;
}

}  // namespace hitch::control

#pragma once
/// \file
/// Closed-loop performance metrics (the paper's Tables I and II): Euclidean tracking errors of
/// tractor and trailer split into straight and curved parts, per-agent execution-time statistics,
/// solver failures, fallback commands and input-bound violations. Pure computation: no I/O, no
/// clock. The paper's field figures are included for side-by-side printing.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hitch/control/controllers/agent_report.hpp"
#include "hitch/control/solvers/solve_status.hpp"
#include "hitch/control/types.hpp"

namespace hitch::control {

/// Curvature magnitude above which a reference point counts as "curved", 1/m. The figure-8's
/// straights have curvature 0 and its curves 0.1 1/m (paper, section IV).
inline constexpr double kCurvedThresholdPerM = 1e-3;

/// Tolerance on the steering limits before a command counts as a bound violation, rad.
inline constexpr double kBoundToleranceRad = 1e-9;

/// Order statistics of one timing series, seconds. Percentiles use linear interpolation between
/// order statistics (numpy's default, Hyndman-Fan type 7): for n sorted values x_0..x_{n-1} and a
/// fraction p, h = (n - 1) p and P(p) = x_floor(h) + (h - floor(h)) (x_floor(h)+1 - x_floor(h)).
/// So the median of an even count is the mean of the two middle values. All zero when empty.
struct TimingStats {
  double median_s = 0.0;  ///< 50th percentile, s.
  double p95_s = 0.0;     ///< 95th percentile, s.
  double max_s = 0.0;     ///< Largest value, s.
};

/// Mean and maximum of a Euclidean error over the samples of one category, metres. Both zero when
/// samples == 0. A non-finite error sample makes mean and max NaN.
struct ErrorStats {
  double mean_m = 0.0;  ///< Arithmetic mean, m.
  double max_m = 0.0;   ///< Largest error, m.
  int samples = 0;      ///< Number of samples in this category.
};

/// Errors of both bodies, split by whether the body's reference point was on a curve (Table I).
struct TrackingErrors {
  ErrorStats tractor_straight;  ///< Tractor rear-axle centre, reference |curvature| <= threshold.
  ErrorStats tractor_curved;    ///< Tractor rear-axle centre, reference |curvature| > threshold.
  ErrorStats trailer_straight;  ///< Trailer axle centre, reference |curvature| <= threshold.
  ErrorStats trailer_curved;    ///< Trailer axle centre, reference |curvature| > threshold.
};

/// Execution-time statistics of one agent over a run (Table II), seconds.
struct AgentTimingSummary {
  AgentId agent = AgentId::kCentralized;  ///< Which agent.
  int samples = 0;                        ///< Number of reports of this agent.
  TimingStats preparation;                ///< Preparation phase, s.
  TimingStats feedback;                   ///< Feedback phase (with Ipopt: the whole solve), s.
  TimingStats overall;                    ///< Overall time per sample, s.
};

/// Everything summarize() reports about one closed-loop run.
struct RunMetrics {
  int samples = 0;        ///< Number of closed-loop samples added.
  TrackingErrors errors;  ///< Euclidean errors, m.
  /// One entry per agent that reported at least once, in order of first appearance.
  std::vector<AgentTimingSummary> timing;
  /// Agent-samples whose status is not solve_succeeded() (kNotRun counts as a failure).
  int solver_failures = 0;
  /// Agent-samples whose command came from the shifted previous plan (AgentReport::used_fallback).
  int fallback_commands = 0;
  /// Samples whose command exceeds SteeringLimits by more than kBoundToleranceRad in magnitude
  /// on either actuator, or has a non-finite component (counted once per sample).
  int bound_violations = 0;
  /// Wall time of the whole sample's phases over its agents (with two agents on two threads
  /// less than the sum of their times), s.
  TimingStats preparation_wall, feedback_wall, overall_wall;
};

/// One closed-loop sample. Errors are Euclidean: the distance of each body's TRUE point (tractor
/// rear-axle centre, trailer axle centre) to the nearest path point, m. `*_on_curve` says whether
/// that body's reference point is on a curved part (|curvature| > kCurvedThresholdPerM). The
/// command is the one sent to the actuators (rad); `agents` are that sample's agent reports.
struct MetricsSample {
  double tractor_error_m = 0.0;     ///< Tractor Euclidean error, m (>= 0).
  bool tractor_on_curve = false;    ///< Tractor reference point is on a curve.
  double trailer_error_m = 0.0;     ///< Trailer Euclidean error, m (>= 0).
  bool trailer_on_curve = false;    ///< Trailer reference point is on a curve.
  SteeringCommand command;          ///< Command sent, rad.
  AgentReports agents;              ///< Per-agent status and timing of this sample.
  double preparation_wall_s = 0.0;  ///< Wall time of the preparation phase (all agents), s.
  double feedback_wall_s = 0.0;     ///< Wall time of the feedback phase (all agents), s.
};

/// Accumulates MetricsSample values over a run and summarises them. Error statistics are kept as
/// running sums; timing series are stored (percentiles need every value).
class MetricsAccumulator {
 public:
  /// `limits`: the steering limits used to count bound violations, rad. `expected_samples`: the
  /// timing storage of every agent is reserved for this many samples, so add() does not allocate
  /// until an agent exceeds it.
  explicit MetricsAccumulator(const SteeringLimits& limits = {},
                              std::size_t expected_samples = 2048);

  /// Adds one sample. Does not allocate while each agent has at most `expected_samples` reports
  /// (amortised constant time beyond), does not throw except std::bad_alloc past the reserve,
  /// no I/O. Reports with an AgentId outside the enum are ignored for timing.
  void add(const MetricsSample& sample);

  /// Statistics of every sample added since construction or clear(). Allocates (sorts copies).
  [[nodiscard]] RunMetrics summarize() const;

  /// Forgets all samples; keeps the limits and the reserved storage.
  void clear();

  /// Number of samples added since construction or clear().
  [[nodiscard]] int samples() const noexcept { return samples_; }

 private:
  struct ErrorAccumulator {
    double sum_m = 0.0;
    double max_m = 0.0;
    int samples = 0;
    void add(double error_m) noexcept;
    [[nodiscard]] ErrorStats stats() const noexcept;
  };
  struct TimingSeries {
    std::vector<double> preparation_s;
    std::vector<double> feedback_s;
    std::vector<double> overall_s;
  };

  SteeringLimits limits_;
  int samples_ = 0;
  ErrorAccumulator tractor_straight_, tractor_curved_, trailer_straight_, trailer_curved_;
  std::array<TimingSeries, kAgentCount> series_;  ///< Indexed by AgentId.
  TimingSeries wall_;                             ///< Whole-sample wall times.
  std::array<AgentId, kAgentCount> order_{};      ///< Agents in order of first appearance.
  int agents_seen_ = 0;
  int solver_failures_ = 0;
  int fallback_commands_ = 0;
  int bound_violations_ = 0;
};

/// Percentile of values sorted ascending, by linear interpolation between order statistics (see
/// TimingStats). `fraction` in [0, 1] (clamped). Returns 0 for an empty span. Pure, no allocation.
[[nodiscard]] double percentile_of_sorted(std::span<const double> sorted_values,
                                          double fraction) noexcept;

/// Median, 95th percentile and maximum of `values_s` (any order), s. Allocates one sorted copy.
[[nodiscard]] TimingStats timing_stats(std::span<const double> values_s);

/// True where `command` is finite and within `limits` (plus kBoundToleranceRad) on both axes.
[[nodiscard]] bool command_within_limits(const SteeringCommand& command,
                                         const SteeringLimits& limits) noexcept;

// ---- The estimator (its accumulator is in estimator_metrics.cpp) ----

/// One sample of the estimator. Errors are estimate minus truth (yaw errors wrapped to
/// (-pi, pi]).
struct EstimatorSample {
  double preparation_s = 0.0;
  double feedback_s = 0.0;
  SolveStatus status = SolveStatus::kNotRun;
  /// No new GNSS fix of both bodies this sample: the estimator only propagated its model and
  /// reports kInvalidInput, which is then not a failure (the control runtime accepts it).
  bool predicted = false;
  SlipParameters estimate;
  SlipParameters truth;
  double tractor_yaw_error_rad = 0.0;
  double trailer_yaw_error_rad = 0.0;
  double tractor_position_error_m = 0.0;
  double trailer_position_error_m = 0.0;
};

/// Mean of |error| and max |error| of one estimated quantity.
struct AbsErrorStats {
  double mean = 0.0;
  double max = 0.0;
};

struct EstimatorSummary {
  std::string solver;  ///< "rti" or "ipopt"; empty when the run had no estimator.
  int samples = 0;
  /// Samples whose status is not solve_succeeded(), except kInvalidInput on a predicted one.
  int failures = 0;
  TimingStats preparation, feedback, overall;
  SlipParameters final_estimate, mean_estimate;  ///< Last sample's and run mean.
  SlipParameters final_truth, mean_truth;        ///< The plant's, same statistics.
  AbsErrorStats tractor_yaw_rad, trailer_yaw_rad;
  AbsErrorStats tractor_position_m, trailer_position_m;
};

/// Collects EstimatorSamples. add() does not allocate within `expected_samples`.
class EstimatorMetricsAccumulator {
 public:
  explicit EstimatorMetricsAccumulator(std::size_t expected_samples = 2048);
  void add(const EstimatorSample& sample);
  /// Allocates (sorts copies of the timing series).
  [[nodiscard]] EstimatorSummary summarize(const std::string& solver) const;

 private:
  struct Abs {
    double sum = 0.0;
    double max = 0.0;
    void add(double error) noexcept;
    [[nodiscard]] AbsErrorStats stats(int samples) const noexcept;
  };
  std::vector<double> preparation_s_, feedback_s_, overall_s_;
  int samples_ = 0;
  int failures_ = 0;
  SlipParameters sum_estimate_{0.0, 0.0, 0.0}, sum_truth_{0.0, 0.0, 0.0};
  SlipParameters last_estimate_, last_truth_;
  Abs tractor_yaw_, trailer_yaw_, tractor_position_, trailer_position_;
};

/// Identification and metrics of one run, as written to JSON and served over HTTP.
struct RunSummary {
  std::string controller;      ///< "centralized", "decentralized" or "distributed".
  std::string solver;          ///< Solver backend, e.g. "ipopt".
  std::string scenario;        ///< Scenario name, e.g. "wet-grass".
  std::uint64_t seed = 0;      ///< Random seed of the scenario.
  RunMetrics metrics;          ///< The run's statistics.
  EstimatorSummary estimator;  ///< The state and slip estimator's statistics.
};

/// One row of the paper's Table I (field test, bumpy wet grass): mean Euclidean errors, m.
struct PaperTableIRow {
  std::string_view controller;  ///< "centralized", "distributed" or "decentralized".
  double tractor_straight_m;    ///< Tractor, straight lines, m.
  double tractor_curved_m;      ///< Tractor, curved lines, m.
  double trailer_straight_m;    ///< Trailer, straight lines, m.
  double trailer_curved_m;      ///< Trailer, curved lines, m.
};

/// One row of the paper's Table II (field test): execution times as reported, ms.
struct PaperTableIIRow {
  AgentId agent;          ///< Which agent.
  double preparation_ms;  ///< Preparation phase, ms.
  double feedback_ms;     ///< Feedback phase, ms.
  double overall_ms;      ///< Overall, ms.
};

/// The paper's Table I rows in the paper's order: centralized, distributed, decentralized.
[[nodiscard]] std::span<const PaperTableIRow> paper_table_i() noexcept;

/// The paper's Table II rows in the paper's order: centralized, distributed-tractor (cDiNMPC),
/// distributed-trailer (iDiNMPC), decentralized-tractor, decentralized-trailer.
[[nodiscard]] std::span<const PaperTableIIRow> paper_table_ii() noexcept;

/// The Table I row of `controller` (same names as RunSummary::controller), or nullptr.
[[nodiscard]] const PaperTableIRow* find_paper_table_i(std::string_view controller) noexcept;

/// The Table II row of `agent`, or nullptr (never, for a valid AgentId).
[[nodiscard]] const PaperTableIIRow* find_paper_table_ii(AgentId agent) noexcept;

}  // namespace hitch::control

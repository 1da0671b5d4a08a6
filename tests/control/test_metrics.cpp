// Tests for hitch::control metrics: error split, percentiles, failure and bound counting, timing
// per agent.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "hitch/control/metrics/metrics.hpp"

namespace hitch::control {
namespace {

AgentReport report(AgentId agent, double preparation_s, double feedback_s,
                   SolveStatus status = SolveStatus::kConverged, bool used_fallback = false) {
  AgentReport r;
  r.agent = agent;
  r.status = status;
  r.preparation_s = preparation_s;
  r.feedback_s = feedback_s;
  r.overall_s = preparation_s + feedback_s;
  r.used_fallback = used_fallback;
  return r;
}

MetricsSample sample(double tractor_m, bool tractor_curve, double trailer_m, bool trailer_curve) {
  MetricsSample s;
  s.tractor_error_m = tractor_m;
  s.tractor_on_curve = tractor_curve;
  s.trailer_error_m = trailer_m;
  s.trailer_on_curve = trailer_curve;
  return s;
}

MetricsSample with_agents(std::initializer_list<AgentReport> reports) {
  MetricsSample s;
  for (const auto& r : reports) s.agents.items[static_cast<std::size_t>(s.agents.count++)] = r;
  return s;
}

TEST(Percentile, EmptyIsZero) {
  EXPECT_EQ(percentile_of_sorted({}, 0.5), 0.0);
  const TimingStats t = timing_stats({});
  EXPECT_EQ(t.median_s, 0.0);
  EXPECT_EQ(t.p95_s, 0.0);
  EXPECT_EQ(t.max_s, 0.0);
}

TEST(Percentile, OneSampleIsThatSample) {
  const std::vector<double> v{0.25};
  const TimingStats t = timing_stats(v);
  EXPECT_DOUBLE_EQ(t.median_s, 0.25);
  EXPECT_DOUBLE_EQ(t.p95_s, 0.25);
  EXPECT_DOUBLE_EQ(t.max_s, 0.25);
}

TEST(Percentile, EvenCountMedianIsMeanOfMiddlePair) {
  const std::vector<double> v{4.0, 1.0, 3.0, 2.0};  // unsorted on purpose
  const TimingStats t = timing_stats(v);
  EXPECT_DOUBLE_EQ(t.median_s, 2.5);
  // h = 3 * 0.95 = 2.85: 3 + 0.85 * (4 - 3).
  EXPECT_DOUBLE_EQ(t.p95_s, 3.85);
  EXPECT_DOUBLE_EQ(t.max_s, 4.0);
}

TEST(Percentile, OddCountAndKnownSet) {
  // 0, 1, ..., 20: h = 20 p, so every 5 % is an exact order statistic.
  std::vector<double> v;
  for (int i = 20; i >= 0; --i) v.push_back(static_cast<double>(i));
  const TimingStats t = timing_stats(v);
  EXPECT_DOUBLE_EQ(t.median_s, 10.0);
  EXPECT_DOUBLE_EQ(t.p95_s, 19.0);
  EXPECT_DOUBLE_EQ(t.max_s, 20.0);

  const std::vector<double> sorted{10.0, 20.0, 30.0};
  EXPECT_DOUBLE_EQ(percentile_of_sorted(sorted, 0.0), 10.0);
  EXPECT_DOUBLE_EQ(percentile_of_sorted(sorted, 0.25), 15.0);
  EXPECT_DOUBLE_EQ(percentile_of_sorted(sorted, 0.95), 29.0);
  EXPECT_DOUBLE_EQ(percentile_of_sorted(sorted, 1.0), 30.0);
  EXPECT_DOUBLE_EQ(percentile_of_sorted(sorted, 2.0), 30.0);  // clamped
}

TEST(MetricsAccumulator, EmptySummaryIsZero) {
  const MetricsAccumulator acc;
  const RunMetrics m = acc.summarize();
  EXPECT_EQ(m.samples, 0);
  EXPECT_EQ(m.errors.tractor_straight.samples, 0);
  EXPECT_EQ(m.errors.tractor_straight.mean_m, 0.0);
  EXPECT_EQ(m.errors.trailer_curved.max_m, 0.0);
  EXPECT_TRUE(m.timing.empty());
  EXPECT_EQ(m.solver_failures, 0);
  EXPECT_EQ(m.bound_violations, 0);
}

TEST(MetricsAccumulator, ErrorsSplitByStraightAndCurvedPerBody) {
  MetricsAccumulator acc;
  acc.add(sample(0.1, false, 0.5, true));
  acc.add(sample(0.3, false, 0.7, true));
  acc.add(sample(2.0, true, 0.2, false));
  acc.add(sample(1.0, true, 0.4, false));
  acc.add(sample(0.2, false, 0.6, false));
  const RunMetrics m = acc.summarize();
  EXPECT_EQ(m.samples, 5);

  EXPECT_EQ(m.errors.tractor_straight.samples, 3);
  EXPECT_DOUBLE_EQ(m.errors.tractor_straight.mean_m, 0.2);
  EXPECT_DOUBLE_EQ(m.errors.tractor_straight.max_m, 0.3);
  EXPECT_EQ(m.errors.tractor_curved.samples, 2);
  EXPECT_DOUBLE_EQ(m.errors.tractor_curved.mean_m, 1.5);
  EXPECT_DOUBLE_EQ(m.errors.tractor_curved.max_m, 2.0);

  // The trailer's split follows its own flag, not the tractor's.
  EXPECT_EQ(m.errors.trailer_straight.samples, 3);
  EXPECT_DOUBLE_EQ(m.errors.trailer_straight.mean_m, 0.4);
  EXPECT_DOUBLE_EQ(m.errors.trailer_straight.max_m, 0.6);
  EXPECT_EQ(m.errors.trailer_curved.samples, 2);
  EXPECT_DOUBLE_EQ(m.errors.trailer_curved.mean_m, 0.6);
  EXPECT_DOUBLE_EQ(m.errors.trailer_curved.max_m, 0.7);
}

TEST(MetricsAccumulator, NonFiniteErrorPropagates) {
  MetricsAccumulator acc;
  acc.add(sample(0.1, false, 0.1, false));
  acc.add(sample(std::numeric_limits<double>::quiet_NaN(), false, 0.1, false));
  acc.add(sample(5.0, false, 0.1, false));
  const RunMetrics m = acc.summarize();
  EXPECT_TRUE(std::isnan(m.errors.tractor_straight.mean_m));
  EXPECT_TRUE(std::isnan(m.errors.tractor_straight.max_m));
  EXPECT_DOUBLE_EQ(m.errors.trailer_straight.max_m, 0.1);
}

TEST(MetricsAccumulator, CountsSolverFailuresAndFallbacksPerAgentSample) {
  MetricsAccumulator acc;
  acc.add(with_agents({report(AgentId::kDistributedTractor, 0, 0, SolveStatus::kConverged),
                       report(AgentId::kDistributedTrailer, 0, 0, SolveStatus::kAcceptable)}));
  acc.add(
      with_agents({report(AgentId::kDistributedTractor, 0, 0, SolveStatus::kMaxIterations, true),
                   report(AgentId::kDistributedTrailer, 0, 0, SolveStatus::kInfeasible, true)}));
  acc.add(with_agents({report(AgentId::kDistributedTractor, 0, 0, SolveStatus::kNumericalFailure),
                       report(AgentId::kDistributedTrailer, 0, 0, SolveStatus::kInvalidInput)}));
  acc.add(with_agents({report(AgentId::kDistributedTractor, 0, 0, SolveStatus::kNotRun),
                       report(AgentId::kDistributedTrailer, 0, 0, SolveStatus::kConverged)}));
  const RunMetrics m = acc.summarize();
  EXPECT_EQ(m.samples, 4);
  EXPECT_EQ(m.solver_failures, 5);
  EXPECT_EQ(m.fallback_commands, 2);
}

TEST(MetricsAccumulator, IgnoresReportsBeyondCount) {
  MetricsAccumulator acc;
  MetricsSample s = with_agents({report(AgentId::kCentralized, 0, 0, SolveStatus::kConverged)});
  s.agents.items[1] = report(AgentId::kDecentralizedTrailer, 0, 0, SolveStatus::kInfeasible);
  acc.add(s);
  const RunMetrics m = acc.summarize();
  EXPECT_EQ(m.solver_failures, 0);
  ASSERT_EQ(m.timing.size(), 1u);
  EXPECT_EQ(m.timing[0].agent, AgentId::kCentralized);
}

TEST(MetricsAccumulator, BoundViolations) {
  const SteeringLimits limits{0.5, 0.25};
  MetricsAccumulator acc(limits);
  auto add_command = [&acc](double tractor_rad, double trailer_rad) {
    MetricsSample s;
    s.command = {tractor_rad, trailer_rad};
    acc.add(s);
  };
  add_command(0.5, -0.25);           // exactly at the limits: fine
  add_command(-0.5 - 0.5e-9, 0.25);  // within the 1e-9 tolerance: fine
  add_command(0.5 + 1e-8, 0.0);      // tractor over
  add_command(0.0, -0.3);            // trailer over
  add_command(1.0, 1.0);             // both over: counted once
  add_command(std::nan(""), 0.0);    // NaN
  add_command(0.0, std::numeric_limits<double>::infinity());
  EXPECT_EQ(acc.summarize().bound_violations, 5);

  EXPECT_TRUE(command_within_limits({0.1, 0.1}, limits));
  EXPECT_FALSE(command_within_limits({0.1, std::nan("")}, limits));
}

TEST(MetricsAccumulator, DefaultLimitsArePaperLimits) {
  MetricsAccumulator acc;
  MetricsSample s;
  s.command = {deg_to_rad(34.9), deg_to_rad(-24.9)};
  acc.add(s);
  s.command = {deg_to_rad(35.1), 0.0};
  acc.add(s);
  EXPECT_EQ(acc.summarize().bound_violations, 1);
}

TEST(MetricsAccumulator, TimingPerAgentInOrderOfFirstAppearance) {
  MetricsAccumulator acc(SteeringLimits{}, 4);  // small reserve: growing past it still works
  // Trailer agent appears first, tractor agent joins in the second sample.
  acc.add(with_agents({report(AgentId::kDecentralizedTrailer, 0.001, 0.010)}));
  for (int k = 1; k <= 9; ++k) {
    acc.add(with_agents({report(AgentId::kDecentralizedTrailer, 0.001 * (k + 1), 0.010),
                         report(AgentId::kDecentralizedTractor, 0.002, 0.001 * k)}));
  }
  const RunMetrics m = acc.summarize();
  ASSERT_EQ(m.timing.size(), 2u);
  EXPECT_EQ(m.timing[0].agent, AgentId::kDecentralizedTrailer);
  EXPECT_EQ(m.timing[1].agent, AgentId::kDecentralizedTractor);

  const AgentTimingSummary& trailer = m.timing[0];
  EXPECT_EQ(trailer.samples, 10);
  // Preparation 1..10 ms: median 5.5 ms, p95 at h = 8.55 -> 9.55 ms, max 10 ms.
  EXPECT_NEAR(trailer.preparation.median_s, 0.0055, 1e-15);
  EXPECT_NEAR(trailer.preparation.p95_s, 0.00955, 1e-15);
  EXPECT_NEAR(trailer.preparation.max_s, 0.010, 1e-15);
  EXPECT_NEAR(trailer.feedback.median_s, 0.010, 1e-15);
  EXPECT_NEAR(trailer.overall.median_s, 0.0155, 1e-15);
  EXPECT_NEAR(trailer.overall.max_s, 0.020, 1e-15);

  const AgentTimingSummary& tractor = m.timing[1];
  EXPECT_EQ(tractor.samples, 9);
  // Feedback 1..9 ms: median 5 ms, p95 at h = 7.6 -> 8.6 ms.
  EXPECT_NEAR(tractor.feedback.median_s, 0.005, 1e-15);
  EXPECT_NEAR(tractor.feedback.p95_s, 0.0086, 1e-15);
  EXPECT_NEAR(tractor.feedback.max_s, 0.009, 1e-15);
  EXPECT_NEAR(tractor.preparation.max_s, 0.002, 1e-15);
}

TEST(MetricsAccumulator, ClearForgetsEverythingAndResetsOrder) {
  MetricsAccumulator acc(SteeringLimits{0.1, 0.1});
  MetricsSample s = with_agents({report(AgentId::kCentralized, 1, 1, SolveStatus::kInfeasible)});
  s.command = {1.0, 0.0};
  s.tractor_error_m = 3.0;
  acc.add(s);
  acc.clear();
  EXPECT_EQ(acc.samples(), 0);
  acc.add(with_agents({report(AgentId::kDistributedTrailer, 0.5, 0.5)}));
  const RunMetrics m = acc.summarize();
  EXPECT_EQ(m.samples, 1);
  EXPECT_EQ(m.solver_failures, 0);
  EXPECT_EQ(m.bound_violations, 0);
  EXPECT_DOUBLE_EQ(m.errors.tractor_straight.max_m, 0.0);
  ASSERT_EQ(m.timing.size(), 1u);
  EXPECT_EQ(m.timing[0].agent, AgentId::kDistributedTrailer);
  EXPECT_EQ(m.timing[0].samples, 1);
}

TEST(PaperTables, FieldFiguresOfThePaper) {
  const auto table_i = paper_table_i();
  ASSERT_EQ(table_i.size(), 3u);
  EXPECT_EQ(table_i[0].controller, "centralized");
  EXPECT_EQ(table_i[1].controller, "distributed");
  EXPECT_EQ(table_i[2].controller, "decentralized");
  EXPECT_DOUBLE_EQ(table_i[0].tractor_straight_m, 0.065);
  EXPECT_DOUBLE_EQ(table_i[2].trailer_curved_m, 0.56);
  const PaperTableIRow* di = find_paper_table_i("distributed");
  ASSERT_NE(di, nullptr);
  EXPECT_DOUBLE_EQ(di->trailer_straight_m, 0.049);
  EXPECT_EQ(find_paper_table_i("nonsense"), nullptr);

  const auto table_ii = paper_table_ii();
  ASSERT_EQ(table_ii.size(), 5u);
  for (int k = 0; k < kAgentCount; ++k) {
    const PaperTableIIRow* row = find_paper_table_ii(static_cast<AgentId>(k));
    ASSERT_NE(row, nullptr);
    // The paper's overall column is the sum of its other two, to its 4 decimals.
    EXPECT_NEAR(row->preparation_ms + row->feedback_ms, row->overall_ms, 1e-9);
  }
  EXPECT_DOUBLE_EQ(find_paper_table_ii(AgentId::kCentralized)->overall_ms, 6.7977);
  EXPECT_DOUBLE_EQ(find_paper_table_ii(AgentId::kDistributedTrailer)->preparation_ms, 3.8407);
}

}  // namespace
}  // namespace hitch::control

namespace hitch::control {
namespace {

TEST(MetricsAccumulator, SampleWallTimesAreSummarised) {
  MetricsAccumulator acc;
  for (int k = 1; k <= 5; ++k) {
    MetricsSample s;
    s.preparation_wall_s = 0.001 * k;
    s.feedback_wall_s = 0.0001 * k;
    acc.add(s);
  }
  const RunMetrics m = acc.summarize();
  EXPECT_DOUBLE_EQ(m.preparation_wall.median_s, 0.003);
  EXPECT_DOUBLE_EQ(m.feedback_wall.max_s, 0.0005);
  EXPECT_DOUBLE_EQ(m.overall_wall.median_s, 0.0033);
}

TEST(EstimatorMetrics, MeansFinalsAbsoluteErrorsAndFailures) {
  EstimatorMetricsAccumulator acc;
  EstimatorSample a;
  a.status = SolveStatus::kConverged;
  a.estimate = {0.9, 0.8, 0.7};
  a.truth = {1.0, 1.0, 1.0};
  a.tractor_yaw_error_rad = -0.02;
  a.trailer_yaw_error_rad = 0.01;
  a.preparation_s = 0.002;
  a.feedback_s = 0.001;
  EstimatorSample b = a;
  b.status = SolveStatus::kMaxIterations;
  b.estimate = {1.1, 1.0, 0.9};
  b.truth = {0.8, 0.8, 0.8};
  b.tractor_yaw_error_rad = 0.04;
  acc.add(a);
  acc.add(b);
  const EstimatorSummary s = acc.summarize("rti");
  EXPECT_EQ(s.solver, "rti");
  EXPECT_EQ(s.samples, 2);
  EXPECT_EQ(s.failures, 1);
  EXPECT_DOUBLE_EQ(s.mean_estimate.mu, 1.0);
  EXPECT_DOUBLE_EQ(s.final_estimate.eta, 0.9);
  EXPECT_DOUBLE_EQ(s.mean_truth.kappa, 0.9);
  EXPECT_DOUBLE_EQ(s.final_truth.mu, 0.8);
  EXPECT_DOUBLE_EQ(s.tractor_yaw_rad.mean, 0.03);  // mean of |-0.02| and |0.04|
  EXPECT_DOUBLE_EQ(s.tractor_yaw_rad.max, 0.04);
  EXPECT_DOUBLE_EQ(s.overall.median_s, 0.003);
}

TEST(EstimatorMetrics, APredictionWithoutAFixIsNoFailureButAnInvalidInputWithOneIs) {
  EstimatorMetricsAccumulator acc;
  EstimatorSample s;
  s.status = SolveStatus::kInvalidInput;
  s.predicted = true;  // no new GNSS fix: the estimator propagated its model
  acc.add(s);
  s.predicted = false;  // a fix was there and still the input was invalid
  acc.add(s);
  s.status = SolveStatus::kNumericalFailure;
  s.predicted = true;  // a prediction that failed otherwise
  acc.add(s);
  const EstimatorSummary summary = acc.summarize("rti");
  EXPECT_EQ(summary.samples, 3);
  EXPECT_EQ(summary.failures, 2);
}

}  // namespace
}  // namespace hitch::control

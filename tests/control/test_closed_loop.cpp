// Closed-loop laps of the three structures on the figure-8 against the simulated plant.
//
// Error bounds come from the runs measured on 2026-12-13 (seed 1, N = 30, Ts = 0.1 s, RTI, on
// the moving horizon estimator; docs/benchmarks.md), with margin. Measured means (tractor
// straight/curved, trailer straight/curved), m:
//   ideal:     all three 0.007/0.007 and 0.002/0.002 (decentralized trailer curved 0.010),
//              maxima <= 0.067 (at the curvature jumps between straights and circles)
//   wet-grass: centralized 0.026/0.051, 0.057/0.127; distributed 0.027/0.056, 0.074/0.146;
//              decentralized 0.026/0.052, 0.067/0.148; maxima <= 0.36
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "hitch/control/sim/closed_loop.hpp"
#include "support/invalid_argument.hpp"

namespace hitch::control {
namespace {

struct LapCase {
  ControllerStructure structure;
  const char* scenario;
  double tractor_mean_m;  ///< bound on the straight and curved means
  double trailer_mean_m;
  double max_m;  ///< bound on every maximum
};

/// Readable parameter in ctest's test names.
void PrintTo(const LapCase& c, std::ostream* os) {
  *os << to_string(c.structure) << " on " << c.scenario;
}

class Lap : public ::testing::TestWithParam<LapCase> {};

TEST_P(Lap, CompletesWithBoundedErrorsAndNoBoundViolation) {
  // The run's estimator worked too: no failures, yaw errors within a few degrees.
  const LapCase& c = GetParam();
  ClosedLoopOptions o;
  o.scenario = scenario_by_name(c.scenario);
  o.controller.model = prediction_model_for(o.scenario);
  o.controller.structure = c.structure;
  const ClosedLoopResult r = run_closed_loop(o, nullptr);
  const RunMetrics& m = r.summary.metrics;
  EXPECT_TRUE(r.completed);
  // One lap of ~160 m at 1 m/s (slower with slip): 1600 samples ideal, ~1780 in wet grass.
  EXPECT_GT(m.samples, 1550);
  EXPECT_LT(m.samples, 2000);
  EXPECT_EQ(m.bound_violations, 0);
  EXPECT_EQ(m.solver_failures, 0);
  EXPECT_GT(m.errors.tractor_straight.samples, 400);
  EXPECT_GT(m.errors.tractor_curved.samples, 400);
  EXPECT_LT(m.errors.tractor_straight.mean_m, c.tractor_mean_m);
  EXPECT_LT(m.errors.tractor_curved.mean_m, c.tractor_mean_m * 2.0);
  EXPECT_LT(m.errors.trailer_straight.mean_m, c.trailer_mean_m);
  EXPECT_LT(m.errors.trailer_curved.mean_m, c.trailer_mean_m * 1.5);
  for (const ErrorStats* e : {&m.errors.tractor_straight, &m.errors.tractor_curved,
                              &m.errors.trailer_straight, &m.errors.trailer_curved}) {
    EXPECT_LT(e->max_m, c.max_m);
  }
  const EstimatorSummary& e = r.summary.estimator;
  EXPECT_EQ(e.solver, "rti");
  EXPECT_EQ(e.samples, m.samples);
  EXPECT_EQ(e.failures, 0);
  EXPECT_LT(e.tractor_yaw_rad.mean, deg_to_rad(1.0));
  EXPECT_LT(e.trailer_yaw_rad.mean, deg_to_rad(1.0));
  EXPECT_LT(e.tractor_yaw_rad.max, deg_to_rad(4.0));
  EXPECT_LT(e.trailer_yaw_rad.max, deg_to_rad(4.0));
  EXPECT_NEAR(e.mean_estimate.mu, e.mean_truth.mu, 0.02);  // mu is well observed
  EXPECT_EQ(r.summary.controller, to_string(c.structure));
  EXPECT_EQ(r.summary.scenario, c.scenario);
}

INSTANTIATE_TEST_SUITE_P(
    Structures, Lap,
    ::testing::Values(LapCase{ControllerStructure::kCentralized, "ideal", 0.015, 0.015, 0.10},
                      LapCase{ControllerStructure::kDecentralized, "ideal", 0.015, 0.015, 0.10},
                      LapCase{ControllerStructure::kDistributed, "ideal", 0.015, 0.015, 0.10},
                      LapCase{ControllerStructure::kCentralized, "wet-grass", 0.04, 0.11, 0.45},
                      LapCase{ControllerStructure::kDecentralized, "wet-grass", 0.04, 0.11, 0.45},
                      LapCase{ControllerStructure::kDistributed, "wet-grass", 0.04, 0.11, 0.45}),
    [](const auto& param_info) {
      std::string name =
          std::string(to_string(param_info.param.structure)) + "_" + param_info.param.scenario;
      for (char& ch : name) {
        if (ch == '-') ch = '_';
      }
      return name;
    });

/// The real-time iteration (one QP per sample) tracks as well as Ipopt solved to convergence:
/// every mean error within 10% (issue #3), on the same scenario and seed.
class RtiAgainstIpopt : public ::testing::TestWithParam<ControllerStructure> {};

TEST_P(RtiAgainstIpopt, MeanErrorsWithinTenPercentOnWetGrass) {
  ClosedLoopOptions o;
  o.scenario = scenario_by_name("wet-grass");
  o.controller.model = prediction_model_for(o.scenario);
  o.controller.structure = GetParam();
  o.controller.solver = SolverKind::kIpopt;
  const RunMetrics ipopt = run_closed_loop(o, nullptr).summary.metrics;
  o.controller.solver = SolverKind::kRti;
  const RunMetrics rti = run_closed_loop(o, nullptr).summary.metrics;
  EXPECT_EQ(rti.solver_failures, 0);
  EXPECT_EQ(rti.bound_violations, 0);
  const auto means = [](const RunMetrics& m) {
    return std::vector<double>{m.errors.tractor_straight.mean_m, m.errors.tractor_curved.mean_m,
                               m.errors.trailer_straight.mean_m, m.errors.trailer_curved.mean_m};
  };
  const std::vector<double> a = means(rti), b = means(ipopt);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_LE(a[i], 1.10 * b[i]) << "error " << i << ": rti " << a[i] << " m, ipopt " << b[i];
    EXPECT_GT(a[i], 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Structures, RtiAgainstIpopt, ::testing::ValuesIn(kControllerStructures),
                         [](const auto& param_info) {
                           return std::string(to_string(param_info.param));
                         });

/// Records every command of a run.
class CommandLog final : public SampleObserver {
 public:
  void on_sample(const SampleRecord& r) override {
    commands.push_back(r.command.tractor_rad);
    commands.push_back(r.command.trailer_rad);
    errors.push_back(r.tractor_error_m);
    statuses.push_back(r.agents.items[0].status);
  }
  std::vector<double> commands, errors;
  std::vector<SolveStatus> statuses;
};

ClosedLoopOptions short_wet_grass(std::uint64_t seed) {
  ClosedLoopOptions o;
  o.scenario = scenario_by_name("wet-grass");
  o.controller.model = prediction_model_for(o.scenario);
  o.controller.structure = ControllerStructure::kDistributed;
  o.seed = seed;
  o.laps = 0.15;
  return o;
}

TEST(ClosedLoop, SameSeedGivesTheSameRunToTheLastDigit) {
  CommandLog a, b, c;
  run_closed_loop(short_wet_grass(7), nullptr, &a);
  run_closed_loop(short_wet_grass(7), nullptr, &b);
  run_closed_loop(short_wet_grass(8), nullptr, &c);
  ASSERT_GT(a.commands.size(), 200u);
  EXPECT_EQ(a.commands, b.commands);  // bit-identical
  EXPECT_EQ(a.errors, b.errors);
  EXPECT_NE(a.errors, c.errors);
}

TEST(ClosedLoop, ForcedSolverFailuresAreCountedAndTheLoopCarriesOn) {
  ClosedLoopOptions o = short_wet_grass(3);
  o.controller.structure = ControllerStructure::kCentralized;
  o.controller.solver = SolverKind::kIpopt;
  o.controller.ipopt.max_iterations = 2;  // too few for many samples
  CommandLog log;
  const ClosedLoopResult r = run_closed_loop(o, nullptr, &log);
  const RunMetrics& m = r.summary.metrics;
  EXPECT_TRUE(r.completed);
  EXPECT_GT(m.solver_failures, 0);
  EXPECT_EQ(m.fallback_commands, m.solver_failures);
  EXPECT_EQ(m.bound_violations, 0);
  int max_iteration_reports = 0;
  for (SolveStatus s : log.statuses) max_iteration_reports += s == SolveStatus::kMaxIterations;
  EXPECT_EQ(max_iteration_reports, m.solver_failures);
  for (double u : log.commands) EXPECT_TRUE(std::isfinite(u));
}

TEST(ClosedLoop, BadOptionsAreRejectedNamingTheField) {
  auto message = [](const ClosedLoopOptions& o) {
    return testing::invalid_argument_message([&] { run_closed_loop(o, nullptr); });
  };
  ClosedLoopOptions o = short_wet_grass(1);
  o.laps = 0.0;
  EXPECT_NE(message(o).find("laps"), std::string::npos);
  o = short_wet_grass(1);
  o.laps = std::nan("");
  EXPECT_NE(message(o).find("laps"), std::string::npos);
  o = short_wet_grass(1);
  o.scenario.gnss_sigma_m = -1.0;
  EXPECT_NE(message(o).find("gnss_sigma_m"), std::string::npos);
  o = short_wet_grass(1);
  o.controller.horizon.dt_s = 0.0;
  EXPECT_NE(message(o).find("dt_s"), std::string::npos);
  EXPECT_THROW(scenario_by_name("mud"), std::invalid_argument);
}

}  // namespace
}  // namespace hitch::control

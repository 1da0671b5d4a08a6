// Laps of the three structures on the figure-8: the shipped control loop against the virtual
// vehicle (run_simulation), TRUE errors over the engaged samples.
//
// Error bounds come from the runs measured on 2026-12-25 (seed 1, N = 30, Ts = 0.1 s, RTI, the
// steered-axle prediction model on wet grass and eq. (1) on the ideal plant, on the moving
// horizon estimator started from the first GNSS fixes, engaged after its warm-up;
// docs/benchmarks.md), with margin. Measured means (tractor straight/curved, trailer
// straight/curved), m:
//   ideal:     all three 0.007/0.007 and 0.002/0.002 (decentralized trailer 0.003/0.018),
//              maxima <= 0.067 (at the curvature jumps between straights and circles)
//   wet-grass: centralized and distributed 0.025/0.039, 0.008/0.015; decentralized
//              0.025/0.039, 0.008/0.019; maxima <= 0.086
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "hitch/simulation/run.hpp"

namespace hitch::simulation {
namespace {

using control::ControllerStructure;

struct LapCase {
  ControllerStructure structure;
  const char* scenario;
  double tractor_mean_m;  ///< bound on the straight and curved means
  double trailer_mean_m;
  double max_m;  ///< bound on every maximum
};

/// Readable parameter in ctest's test names.
void PrintTo(const LapCase& c, std::ostream* os) {
  *os << control::to_string(c.structure) << " on " << c.scenario;
}

/// A lap of `structure` on `scenario`, seed 1, with the runtime's defaults (as `hitch sim`).
SimulationOptions lap(ControllerStructure structure, const std::string& scenario) {
  SimulationOptions o = options_for(control::scenario_by_name(scenario));
  o.runtime.initial_mode = runtime::mode_of(structure);
  return o;
}

class Lap : public ::testing::TestWithParam<LapCase> {};

TEST_P(Lap, CompletesWithBoundedErrorsAndNoBoundViolation) {
  // The run's estimator worked too: no failures, yaw errors within a few degrees.
  const LapCase& c = GetParam();
  const SimulationResult r = run_simulation(lap(c.structure, c.scenario), nullptr);
  const control::RunMetrics& m = r.summary.metrics;
  EXPECT_EQ(r.end, RunEnd::kLapsCompleted) << describe_end(r);
  EXPECT_LE(r.engaged_at_sample, 20) << "warm-up";
  // One lap of ~160 m at 1 m/s (slower with slip): 1600 samples ideal, ~1770 in wet grass.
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
  for (const control::ErrorStats* e : {&m.errors.tractor_straight, &m.errors.tractor_curved,
                                       &m.errors.trailer_straight, &m.errors.trailer_curved}) {
    EXPECT_LT(e->max_m, c.max_m);
  }
  const control::EstimatorSummary& e = r.summary.estimator;
  EXPECT_EQ(e.solver, "rti");
  EXPECT_EQ(e.samples, m.samples);
  EXPECT_EQ(e.failures, 0);
  EXPECT_LT(e.tractor_yaw_rad.mean, control::deg_to_rad(1.0));
  EXPECT_LT(e.trailer_yaw_rad.mean, control::deg_to_rad(1.0));
  EXPECT_LT(e.tractor_yaw_rad.max, control::deg_to_rad(4.0));
  EXPECT_LT(e.trailer_yaw_rad.max, control::deg_to_rad(4.0));
  EXPECT_NEAR(e.mean_estimate.mu, e.mean_truth.mu, 0.02);  // mu is well observed
  EXPECT_EQ(r.summary.controller, control::to_string(c.structure));
  EXPECT_EQ(r.summary.scenario, c.scenario);
}

INSTANTIATE_TEST_SUITE_P(
    Structures, Lap,
    ::testing::Values(LapCase{ControllerStructure::kCentralized, "ideal", 0.015, 0.015, 0.10},
                      LapCase{ControllerStructure::kDecentralized, "ideal", 0.015, 0.015, 0.10},
                      LapCase{ControllerStructure::kDistributed, "ideal", 0.015, 0.015, 0.10},
                      LapCase{ControllerStructure::kCentralized, "wet-grass", 0.035, 0.015, 0.15},
                      LapCase{ControllerStructure::kDecentralized, "wet-grass", 0.035, 0.015, 0.15},
                      LapCase{ControllerStructure::kDistributed, "wet-grass", 0.035, 0.015, 0.15}),
    [](const auto& param_info) {
      std::string name = std::string(control::to_string(param_info.param.structure)) + "_" +
                         param_info.param.scenario;
      for (char& ch : name) {
        if (ch == '-') ch = '_';
      }
      return name;
    });

/// The real-time iteration (one QP per sample) tracks as well as Ipopt solved to convergence:
/// every mean error within 10 %, on the same scenario and seed, in the shipped loop.
class RtiAgainstIpopt : public ::testing::TestWithParam<ControllerStructure> {};

TEST_P(RtiAgainstIpopt, MeanErrorsWithinTenPercentOnWetGrass) {
  SimulationOptions o = lap(GetParam(), "wet-grass");
  o.runtime.controller.solver = control::SolverKind::kIpopt;
  const SimulationResult ipopt = run_simulation(o, nullptr);
  o.runtime.controller.solver = control::SolverKind::kRti;
  const SimulationResult rti = run_simulation(o, nullptr);
  EXPECT_EQ(ipopt.end, RunEnd::kLapsCompleted) << describe_end(ipopt);
  EXPECT_EQ(rti.end, RunEnd::kLapsCompleted) << describe_end(rti);
  EXPECT_EQ(rti.summary.metrics.solver_failures, 0);
  EXPECT_EQ(rti.summary.metrics.bound_violations, 0);
  const auto means = [](const control::RunMetrics& m) {
    return std::vector<double>{m.errors.tractor_straight.mean_m, m.errors.tractor_curved.mean_m,
                               m.errors.trailer_straight.mean_m, m.errors.trailer_curved.mean_m};
  };
  const std::vector<double> a = means(rti.summary.metrics), b = means(ipopt.summary.metrics);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_LE(a[i], 1.10 * b[i]) << "error " << i << ": rti " << a[i] << " m, ipopt " << b[i];
    EXPECT_GT(a[i], 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Structures, RtiAgainstIpopt,
                         ::testing::ValuesIn(control::kControllerStructures),
                         [](const auto& param_info) {
                           return std::string(control::to_string(param_info.param));
                         });

}  // namespace
}  // namespace hitch::simulation

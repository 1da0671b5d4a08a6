// The tracking goals of the three structures in wet grass on the figure-8, over seeds 1-10 (the
// shipped control loop against the virtual vehicle, TRUE errors over the engaged samples, the
// runtime's defaults as `hitch compare --scenario wet-grass --seeds 1-10` runs them):
//   - centralized: trailer <= 0.015 m on the straights and <= 0.020 m on the curves, tractor
//     <= 0.030 m / 0.045 m (means over the ten seeds);
//   - every structure's trailer at least as good as its tractor on the straights, every seed;
//   - the paper's ordering on the trailer: distributed <= decentralized on every seed, and the
//     distributed equal to the centralized to within a few per cent either way. The cooperative
//     tractor agent minimises the centralized cost (its trailer terms weighted by rho_2) and the
//     trailer agent sees the tractor's plan one sample old, so the two give the same closed loop
//     up to the noise of the run; measured on 2026-12-25, |Di - Ce| / Ce <= 1.3 % on the
//     straights and <= 1.9 % on the curves, of both signs, while the decentralized trailer is
//     2.5-9.7 % / 26-43 % worse than the centralized (docs/tuning.md).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

#include "hitch/simulation/run.hpp"

namespace hitch::simulation {
namespace {

using control::ControllerStructure;

constexpr int kSeeds = 10;

struct Means {
  double tractor_straight_m = 0.0, tractor_curved_m = 0.0;
  double trailer_straight_m = 0.0, trailer_curved_m = 0.0;
};

Means run_one(ControllerStructure structure, std::uint64_t seed) {
  SimulationOptions o = options_for(control::scenario_by_name("wet-grass"));
  o.runtime.initial_mode = runtime::mode_of(structure);
  o.vehicle.seed = seed;
  const SimulationResult r = run_simulation(o, nullptr);
  EXPECT_EQ(r.end, RunEnd::kLapsCompleted) << describe_end(r);
  const control::RunMetrics& m = r.summary.metrics;
  EXPECT_EQ(m.solver_failures, 0);
  EXPECT_EQ(m.bound_violations, 0);
  return Means{m.errors.tractor_straight.mean_m, m.errors.tractor_curved.mean_m,
               m.errors.trailer_straight.mean_m, m.errors.trailer_curved.mean_m};
}

TEST(TrackingGoals, WetGrassFigureEightOverTenSeeds) {
  // runs[structure][seed - 1], structures in kControllerStructures order.
  std::array<std::array<Means, kSeeds>, 3> runs{};
  std::array<Means, 3> mean{};
  for (std::size_t k = 0; k < 3; ++k) {
    const ControllerStructure structure = control::kControllerStructures[k];
    for (int seed = 1; seed <= kSeeds; ++seed) {
      SCOPED_TRACE(std::string(control::to_string(structure)) + ", seed " + std::to_string(seed));
      const Means m = run_one(structure, static_cast<std::uint64_t>(seed));
      runs[k][seed - 1] = m;
      mean[k].tractor_straight_m += m.tractor_straight_m / kSeeds;
      mean[k].tractor_curved_m += m.tractor_curved_m / kSeeds;
      mean[k].trailer_straight_m += m.trailer_straight_m / kSeeds;
      mean[k].trailer_curved_m += m.trailer_curved_m / kSeeds;
      EXPECT_LE(m.trailer_straight_m, m.tractor_straight_m) << "trailer worse than its tractor";
    }
  }
  const auto index = [](ControllerStructure s) {
    for (std::size_t k = 0; k < 3; ++k) {
      if (control::kControllerStructures[k] == s) return k;
    }
    return std::size_t{0};
  };
  const std::size_t ce = index(ControllerStructure::kCentralized);
  const std::size_t di = index(ControllerStructure::kDistributed);
  const std::size_t de = index(ControllerStructure::kDecentralized);
  EXPECT_LE(mean[ce].trailer_straight_m, 0.015);
  EXPECT_LE(mean[ce].trailer_curved_m, 0.020);
  EXPECT_LE(mean[ce].tractor_straight_m, 0.030);
  EXPECT_LE(mean[ce].tractor_curved_m, 0.045);
  for (int i = 0; i < kSeeds; ++i) {
    SCOPED_TRACE("seed " + std::to_string(i + 1));
    const Means& c = runs[ce][i];
    const Means& d = runs[di][i];
    const Means& n = runs[de][i];
    EXPECT_LE(d.trailer_straight_m, n.trailer_straight_m);
    EXPECT_LE(d.trailer_curved_m, n.trailer_curved_m);
    EXPECT_LE(std::abs(d.trailer_straight_m - c.trailer_straight_m), 0.03 * c.trailer_straight_m);
    EXPECT_LE(std::abs(d.trailer_curved_m - c.trailer_curved_m), 0.03 * c.trailer_curved_m);
    // The decentralized trailer is clearly the worst on the curves, where the tractor's plan
    // matters most to it.
    EXPECT_GE(n.trailer_curved_m, 1.1 * c.trailer_curved_m);
  }
}

}  // namespace
}  // namespace hitch::simulation

// The lockstep scheme of hitch::simulation: when the vehicle ticks, when the loop samples, when
// frames arrive, for periods that are and are not multiples of the vehicle's tick; the frame
// filter; and the test rig (tests/runtime/lockstep_rig.hpp) as a thin wrapper of it.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "hitch/simulation/lockstep.hpp"
#include "hitch/vio/j1939.hpp"
#include "runtime/lockstep_rig.hpp"
#include "support/invalid_argument.hpp"

namespace hitch::simulation {
namespace {

using runtime::SampleContext;
using runtime::SampleTelemetry;
using runtime::SupervisorState;

std::uint32_t pgn_of(const vio::CanFrame& f) { return vio::decode_id(f.id).pgn; }

TEST(Lockstep, SamplesShortlyAfterEachPeriodBoundaryAndTheVehicleTicksUpToIt) {
  SimulationOptions o;
  LockstepSimulation sim(o);
  std::vector<std::int64_t> gnss_stamps_ns;
  sim.set_filter([&](Direction d, vio::CanFrame& f, double now_s) {
    if (d == Direction::kToController && pgn_of(f) == vio::pgn::kPositionRapidUpdate) {
      EXPECT_EQ(f.timestamp_ns, std::llround(now_s * 1e9));
      gnss_stamps_ns.push_back(f.timestamp_ns);
    }
    if (d == Direction::kToVehicle) {
      // Sent at the sample's instant: gnss_phase_s after the period boundary.
      EXPECT_NEAR(now_s, sim.time_s() + o.runtime.loop.gnss_phase_s, 1e-9);
    }
    return true;
  });
  SampleTelemetry t;
  for (int k = 1; k <= 30; ++k) {
    sim.step(SampleContext{}, t);
    SCOPED_TRACE(k);
    EXPECT_DOUBLE_EQ(sim.time_s(), 0.1 * k);
    EXPECT_EQ(t.scheduled_ns, std::llround((0.1 * k + 0.002) * 1e9));
    EXPECT_EQ(t.started_ns, t.scheduled_ns);
    EXPECT_EQ(t.lateness_s, 0.0);
    // The truth is the vehicle's at the boundary: the instant of the fixes this sample used.
    EXPECT_NEAR(sim.truth().time_s, 0.1 * k, 1e-9);
    EXPECT_NEAR(sim.vehicle().time_s(), 0.1 * k, 1e-9) << "no tick between sample and command";
  }
  // Two fixes (tractor, trailer) per boundary 0, 0.1, ..., 3.0 s; those of time 0 go out at
  // the first poll, after the first tick (0.01 s).
  ASSERT_EQ(gnss_stamps_ns.size(), 62u);
  EXPECT_EQ(gnss_stamps_ns[0], 10'000'000);
  EXPECT_EQ(gnss_stamps_ns[2], 100'000'000);
  EXPECT_EQ(gnss_stamps_ns[61], 3'000'000'000);
  EXPECT_EQ(sim.samples(), 30);
  EXPECT_GT(sim.frames_to_vehicle(), 0u);
  EXPECT_EQ(t.state, SupervisorState::kEngaged) << "engaged at start after the warm-up";
}

TEST(Lockstep, APeriodThatIsNoMultipleOfTheTickKeepsItsScheduleWithoutDrift) {
  SimulationOptions o;
  o.runtime.loop.period_s = 0.025;                   // four samples per GNSS fix
  o.runtime.controller.horizon.horizon_steps = 120;  // a 3 s horizon, as at Ts = 0.1 s
  LockstepSimulation sim(o);
  SampleTelemetry t;
  int new_fixes = 0;
  bool engaged = false;
  for (int k = 1; k <= 400; ++k) {
    sim.step(SampleContext{}, t);
    EXPECT_DOUBLE_EQ(sim.time_s(), std::round(k * 0.025 * 1e6) / 1e6);
    // The vehicle has ticked up to the sample (10 ms ticks) and no further.
    EXPECT_LE(sim.truth().time_s, sim.time_s() + 0.002 + 1e-9);
    EXPECT_GT(sim.truth().time_s, sim.time_s() + 0.002 - 0.01);
    new_fixes += t.new_tractor_fix ? 1 : 0;
    engaged = engaged || t.state == SupervisorState::kEngaged;
  }
  EXPECT_EQ(new_fixes, 101) << "one fix per 0.1 s (0 ... 10 s): every fourth sample";
  EXPECT_TRUE(engaged);
  EXPECT_EQ(t.state, SupervisorState::kEngaged);
  EXPECT_LT(sim.truth().tractor_error_m, 0.2);
}

TEST(Lockstep, TheFilterDropsAndCorruptsFramesInEitherDirection) {
  SimulationOptions o;
  LockstepSimulation sim(o);
  int to_vehicle = 0;
  sim.set_filter([&](Direction d, vio::CanFrame& f, double) {
    if (d == Direction::kToVehicle) {
      ++to_vehicle;
      if (pgn_of(f) == vio::pgn::kTrailerSteeringCommand) f.data[7] ^= 0x01;  // breaks the CRC
      return true;
    }
    return pgn_of(f) != vio::pgn::kPositionRapidUpdate;  // no GNSS: the estimator cannot start
  });
  SampleTelemetry t;
  for (int k = 0; k < 20; ++k) sim.step(SampleContext{}, t);
  EXPECT_EQ(t.state, SupervisorState::kInitialising);
  EXPECT_EQ(t.estimator_status, control::SolveStatus::kNotRun);
  EXPECT_EQ(sim.frames_to_vehicle(), static_cast<std::uint64_t>(to_vehicle));
  EXPECT_GT(sim.vehicle().counters().rejected_checksum, 0u);
  EXPECT_EQ(sim.vehicle().counters().trailer_commands_applied, 0u);
}

TEST(Lockstep, BadOptionsAreRejectedNamingTheField) {
  const auto message = [](const SimulationOptions& o) {
    return testing::invalid_argument_message([&] { LockstepSimulation sim(o); });
  };
  SimulationOptions o;
  o.command_delay_s = 0.5;
  EXPECT_NE(message(o).find("simulation.command_delay_s"), std::string::npos) << message(o);
  o = SimulationOptions{};
  o.laps = 0.0;
  EXPECT_NE(message(o).find("simulation.laps"), std::string::npos);
  o = SimulationOptions{};
  o.max_samples = -1;
  EXPECT_NE(message(o).find("simulation.max_samples"), std::string::npos);
  o = SimulationOptions{};
  o.runtime.loop.period_s = 0.0;
  EXPECT_NE(message(o).find("loop.period_s"), std::string::npos);
  o = SimulationOptions{};
  o.vehicle.tick_s = 0.0;
  EXPECT_NE(message(o).find("vehicle.tick_s"), std::string::npos);
}

/// The rig of the runtime's tests is the simulation stepped by hand: same frames, same samples.
TEST(Lockstep, TheTestRigRunsExactlyTheSimulation) {
  runtime::testing::LockstepRig rig(runtime::testing::rig_options(),
                                    vehicle::VirtualVehicleOptions{});
  SimulationOptions o;
  LockstepSimulation sim(o);
  SampleTelemetry t;
  for (int k = 0; k < 80; ++k) {
    rig.step();
    sim.step(SampleContext{}, t);
    ASSERT_EQ(rig.telemetry.command.tractor_rad, t.command.tractor_rad) << k;
    ASSERT_EQ(rig.telemetry.command.trailer_rad, t.command.trailer_rad) << k;
    ASSERT_EQ(rig.telemetry.state, t.state) << k;
  }
  EXPECT_EQ(rig.frames_to_controller, sim.frames_to_controller());
  EXPECT_DOUBLE_EQ(rig.time_s, sim.time_s());
  EXPECT_EQ(rig.history.size(), 80u);
  EXPECT_EQ(rig.vehicle.plant_state().x, sim.vehicle().plant_state().x);
}

}  // namespace
}  // namespace hitch::simulation

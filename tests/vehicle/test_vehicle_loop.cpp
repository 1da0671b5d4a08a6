// run_virtual_vehicle() in real time on a thread, with a fake controller on the other end of a
// socketpair. The checks are on what happened, not on how long it took.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>
#include <vector>

#include "fake_controller.hpp"
#include "hitch/control/sim/scenario.hpp"
#include "hitch/vehicle/vehicle_loop.hpp"
#include "hitch/vio/guidance.hpp"
#include "hitch/vio/position.hpp"
#include "hitch/vio/socketpair_transport.hpp"

namespace hitch::vehicle {
namespace {

using namespace std::chrono_literals;
using testing::FakeController;
using vio::CanFrame;

VirtualVehicleOptions ideal_options() {
  VirtualVehicleOptions o;
  o.scenario = control::scenario_by_name("ideal");
  return o;
}

/// Receives for `duration`, sending the controller's frames every 100 ms; returns what arrived.
std::vector<CanFrame> exchange(vio::CanTransport& controller_end, FakeController& c,
                               std::chrono::milliseconds duration, double kappa) {
  std::vector<CanFrame> received;
  const auto end = std::chrono::steady_clock::now() + duration;
  auto next_send = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < end) {
    if (std::chrono::steady_clock::now() >= next_send) {
      EXPECT_TRUE(controller_end.send(c.steer(kappa)).ok());
      EXPECT_TRUE(controller_end.send(c.trailer(0.05, vio::TrailerSteerMode::kSteer)).ok());
      EXPECT_TRUE(controller_end.send(c.heartbeat()).ok());
      next_send += 100ms;
    }
    CanFrame f;
    if (controller_end.receive(f, 10ms).ok()) received.push_back(f);
  }
  return received;
}

TEST(VirtualVehicleLoop, DrivesTheVehicleFromFramesOverASocketpair) {
  auto [vehicle_end, controller_end] = vio::make_socketpair_transports();
  VirtualVehicle vehicle(ideal_options());
  std::atomic<bool> stop{false};
  std::atomic<int> ticks_seen{0};
  VehicleLoopOptions loop_options;
  loop_options.on_tick = [&](VirtualVehicle&, double) { ticks_seen.fetch_add(1); };
  VehicleLoopResult result;
  std::thread loop(
      [&] { result = run_virtual_vehicle(vehicle, *vehicle_end, stop, loop_options); });

  FakeController c;
  const std::vector<CanFrame> received = exchange(*controller_end, c, 500ms, 0.1);
  stop = true;
  loop.join();

  EXPECT_EQ(VehicleStopReason::kStopRequested, result.reason);
  EXPECT_GT(result.ticks, 0u);
  EXPECT_EQ(static_cast<std::uint64_t>(ticks_seen.load()), result.ticks);
  EXPECT_EQ(0u, result.send_failures);
  EXPECT_EQ(0u, result.receive_errors);
  EXPECT_EQ(result.frames_sent, vehicle.counters().frames_emitted);

  // The controller heard every kind of frame, as bytes that decode.
  const vio::BusAddresses a;
  const auto tractor_gnss =
      testing::select(received, vio::pgn::kPositionRapidUpdate, a.tractor_gnss);
  const auto trailer_gnss =
      testing::select(received, vio::pgn::kPositionRapidUpdate, a.trailer_gnss);
  const auto info = testing::select(received, vio::pgn::kGuidanceMachineInfo, a.tractor_steering);
  const auto feedback =
      testing::select(received, vio::pgn::kTrailerSteeringFeedback, a.trailer_steering);
  ASSERT_FALSE(tractor_gnss.empty());
  ASSERT_FALSE(trailer_gnss.empty());
  ASSERT_FALSE(info.empty());
  ASSERT_FALSE(feedback.empty());
  EXPECT_TRUE(vio::decode_position_rapid_update(tractor_gnss.back()).ok());
  EXPECT_TRUE(vio::decode_guidance_machine_info(info.back()).ok());
  EXPECT_TRUE(vio::decode_trailer_steering_feedback(feedback.back()).ok());

  // And the vehicle applied the controller's commands.
  const VehicleCounters& k = vehicle.counters();
  EXPECT_GT(k.guidance_commands_applied, 0u);
  EXPECT_GT(k.trailer_commands_applied, 0u);
  EXPECT_GT(k.heartbeats, 0u);
  EXPECT_EQ(0u, k.frames_rejected());
  EXPECT_EQ(0u, k.frames_ignored());
  EXPECT_EQ(k.frames_received, k.frames_accepted);
  EXPECT_EQ(TractorSteerMode::kGuided, vehicle.steering().tractor_mode);
  EXPECT_NEAR(std::atan(0.1 * 1.4), vehicle.plant_state().steer_rad(control::kDeltaT), 1e-3);
  EXPECT_NEAR(0.05, vehicle.plant_state().steer_rad(control::kDeltaI), 1e-4);
  EXPECT_GT(vehicle.progress_m(), 0.0);
}

TEST(VirtualVehicleLoop, StopsWhenThePeerIsGone) {
  auto [vehicle_end, controller_end] = vio::make_socketpair_transports();
  VirtualVehicle vehicle(ideal_options());
  const std::atomic<bool> stop{false};
  VehicleLoopResult result;
  std::thread loop([&] { result = run_virtual_vehicle(vehicle, *vehicle_end, stop); });
  CanFrame f;
  ASSERT_TRUE(controller_end->receive(f, 5s).ok());  // the loop runs
  controller_end->close();
  loop.join();
  EXPECT_EQ(VehicleStopReason::kTransportDown, result.reason);
  EXPECT_EQ(vio::BusState::kDown, vehicle_end->state());
}

TEST(VirtualVehicleLoop, StopsAtMaxLapsOfTrueProgress) {
  auto [vehicle_end, controller_end] = vio::make_socketpair_transports();
  VirtualVehicle vehicle(ideal_options());
  const std::atomic<bool> stop{false};
  VehicleLoopOptions loop_options;
  loop_options.max_laps = 0.3 / vehicle.path().length_m();  // 0.3 m at 1 m/s
  const VehicleLoopResult result = run_virtual_vehicle(vehicle, *vehicle_end, stop, loop_options);
  EXPECT_EQ(VehicleStopReason::kLapsReached, result.reason);
  EXPECT_GE(vehicle.laps(), loop_options.max_laps);
  // What it sent is still waiting on the controller's end.
  CanFrame f;
  EXPECT_TRUE(controller_end->receive(f, 0ms).ok());
}

TEST(VirtualVehicleLoop, ReasonsHaveNames) {
  EXPECT_EQ("stop requested", to_string(VehicleStopReason::kStopRequested));
  EXPECT_EQ("laps reached", to_string(VehicleStopReason::kLapsReached));
  EXPECT_EQ("transport down", to_string(VehicleStopReason::kTransportDown));
}

}  // namespace
}  // namespace hitch::vehicle

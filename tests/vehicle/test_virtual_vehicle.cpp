// The virtual vehicle as a pure, time-driven node: frames in through on_frame(), frames out of
// poll_frames(), the simulated time passed in. Every check is on simulated time, none on wall time.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "fake_controller.hpp"
#include "hitch/control/path/figure_eight.hpp"
#include "hitch/control/sim/scenario.hpp"
#include "hitch/vehicle/virtual_vehicle.hpp"
#include "hitch/vio/geodesy.hpp"
#include "hitch/vio/guidance.hpp"
#include "hitch/vio/position.hpp"
#include "hitch/vio/proprietary.hpp"
#include "support/invalid_argument.hpp"

namespace hitch::vehicle {
namespace {

using control::kDeltaI;
using control::kDeltaT;
using testing::FakeController;
using testing::select;
using vio::CanFrame;
using vio::CurvatureCommandStatus;
using vio::TrailerSteerMode;

constexpr double kLt = 1.4;  // tractor wheelbase of every scenario, m

VirtualVehicleOptions options_for(const char* scenario, std::uint64_t seed = 1) {
  VirtualVehicleOptions o;
  o.scenario = control::scenario_by_name(scenario);
  o.seed = seed;
  return o;
}

/// One frame the vehicle sent, with the time and the true plant state when it was sent.
struct Sent {
  double t_s = 0.0;
  CanFrame frame;
  control::State truth;
};

/// Drives a vehicle in 10 ms steps; every 0.1 s a controller callback may send frames first.
class Harness {
 public:
  using Controller = std::function<std::vector<CanFrame>(double t_s)>;

  explicit Harness(const VirtualVehicleOptions& options) : vehicle(options) {}

  /// Runs the steps up to and including t_end_s.
  void run_until(double t_end_s, const Controller& controller = {}) {
    for (; static_cast<double>(step_) * 0.01 <= t_end_s + 1e-9; ++step_) {
      const double t_s = static_cast<double>(step_) * 0.01;
      if (controller && step_ % 10 == 0) {
        for (const CanFrame& f : controller(t_s)) vehicle.on_frame(f, t_s);
      }
      std::array<CanFrame, VirtualVehicle::kMaxFramesPerPoll> buf{};
      const std::size_t n = vehicle.poll_frames(t_s, buf);
      for (std::size_t i = 0; i < n; ++i) sent.push_back({t_s, buf[i], vehicle.plant_state().x});
    }
  }

  std::vector<CanFrame> frames(std::uint32_t pgn, std::uint8_t source = 0xFF) const {
    std::vector<CanFrame> all;
    for (const Sent& s : sent) all.push_back(s.frame);
    return select(all, pgn, source);
  }

  /// The latest machine info / trailer feedback the vehicle sent.
  vio::GuidanceMachineInfo last_machine_info() const {
    const auto f = frames(vio::pgn::kGuidanceMachineInfo);
    EXPECT_FALSE(f.empty());
    const auto d = vio::decode_guidance_machine_info(f.back());
    EXPECT_TRUE(d.ok());
    return d.message;
  }
  vio::TrailerSteeringFeedback last_feedback() const {
    const auto f = frames(vio::pgn::kTrailerSteeringFeedback);
    EXPECT_FALSE(f.empty());
    const auto d = vio::decode_trailer_steering_feedback(f.back());
    EXPECT_TRUE(d.ok());
    return d.message;
  }

  VirtualVehicle vehicle;
  std::vector<Sent> sent;

 private:
  std::int64_t step_ = 0;
};

/// Every counted frame is in exactly one bucket.
void expect_counters_add_up(const VehicleCounters& c) {
  EXPECT_EQ(c.frames_received, c.frames_accepted + c.frames_ignored() + c.frames_rejected());
}

// ---------------------------------------------------------------------------------------------

TEST(VirtualVehicleOptions, ValidateNamesTheField) {
  using testing::invalid_argument_message;
  const auto message = [](const std::function<void(VirtualVehicleOptions&)>& edit) {
    VirtualVehicleOptions o;
    edit(o);
    return invalid_argument_message([&] { o.validate(); });
  };
  EXPECT_EQ("", message([](auto&) {}));
  EXPECT_EQ("vehicle.tick_s must be finite and in (0, 1]", message([](auto& o) { o.tick_s = 0; }));
  EXPECT_EQ("vehicle.gnss_period_s must be finite and >= tick_s",
            message([](auto& o) { o.gnss_period_s = 0.001; }));
  EXPECT_EQ("vehicle.feedback_period_s must be finite and >= tick_s",
            message([](auto& o) { o.feedback_period_s = NAN; }));
  EXPECT_EQ("vehicle.command_timeout_s must be finite and > 0",
            message([](auto& o) { o.command_timeout_s = 0; }));
  EXPECT_EQ("vehicle.stop_deceleration_mps2 must be finite and > 0",
            message([](auto& o) { o.stop_deceleration_mps2 = -1; }));
  EXPECT_EQ("vehicle.start_s_m must be finite", message([](auto& o) { o.start_s_m = INFINITY; }));
  EXPECT_EQ("vehicle.addresses.controller must be different from the vehicle's addresses",
            message([](auto& o) { o.addresses.controller = o.addresses.trailer_gnss; }));
  EXPECT_EQ("vehicle.addresses.trailer_gnss must be different from addresses.tractor_gnss",
            message([](auto& o) { o.addresses.trailer_gnss = o.addresses.tractor_gnss; }));
  EXPECT_EQ("vehicle.addresses.tractor_gnss must be a unicast address 0..253",
            message([](auto& o) { o.addresses.tractor_gnss = 0xFF; }));
  EXPECT_EQ("vehicle.field_origin: field origin: |latitude| must be below 89.9 deg",
            message([](auto& o) { o.field_origin.latitude_deg = 90.0; }));
  EXPECT_EQ("scenario.speed_mps must be finite and > 0",
            message([](auto& o) { o.scenario.speed_mps = 0.0; }));
  EXPECT_THROW(VirtualVehicle([] {
                 VirtualVehicleOptions o;
                 o.tick_s = -1;
                 return o;
               }()),
               std::invalid_argument);
}

TEST(VirtualVehicle, GnssFramesEveryPeriodDecodeToTheTruePositions) {
  Harness h(options_for("wet-grass", 3));
  h.run_until(5.0);
  const vio::BusAddresses a;
  const auto tractor = h.frames(vio::pgn::kPositionRapidUpdate, a.tractor_gnss);
  const auto trailer = h.frames(vio::pgn::kPositionRapidUpdate, a.trailer_gnss);
  EXPECT_EQ(51u, tractor.size());  // t = 0, 0.1, ..., 5.0
  EXPECT_EQ(51u, trailer.size());
  EXPECT_EQ(51u, h.frames(vio::pgn::kGuidanceMachineInfo, a.tractor_steering).size());
  EXPECT_EQ(51u, h.frames(vio::pgn::kTrailerSteeringFeedback, a.trailer_steering).size());
  EXPECT_EQ(51u, h.frames(vio::pgn::kTractorSteeringAngle, a.steering_angle_sensor).size());
  EXPECT_EQ(h.sent.size(), h.vehicle.counters().frames_emitted);
  EXPECT_EQ(0u, h.vehicle.counters().encode_errors);

  // Decode as the controller does: WGS84 about the default origin back to east/north.
  const vio::FieldFrame field(vio::kDefaultFieldOrigin);
  const double sigma_m = h.vehicle.options().scenario.gnss_sigma_m;
  double sum_sq_m2 = 0.0;
  int fixes = 0;
  double last_gnss_t_s = -1.0;
  for (const Sent& s : h.sent) {
    EXPECT_EQ(8, s.frame.dlc);  // a refused encoding would be a zeroed frame
    if (testing::pgn_of(s.frame) != vio::pgn::kPositionRapidUpdate) continue;
    const auto d = vio::decode_position_rapid_update(s.frame);
    ASSERT_TRUE(d.ok());
    const auto en = field.to_east_north(d.message.latitude_deg, d.message.longitude_deg);
    ASSERT_TRUE(en.has_value());
    const bool is_tractor = d.id.source_address == a.tractor_gnss;
    const double x = s.truth(is_tractor ? control::kXt : control::kXi);
    const double y = s.truth(is_tractor ? control::kYt : control::kYi);
    EXPECT_NEAR(en->east_m, x, 5.0 * sigma_m + 0.02) << s.t_s;
    EXPECT_NEAR(en->north_m, y, 5.0 * sigma_m + 0.02) << s.t_s;
    sum_sq_m2 += (en->east_m - x) * (en->east_m - x) + (en->north_m - y) * (en->north_m - y);
    fixes += 2;
    if (is_tractor) {
      if (last_gnss_t_s >= 0.0) {
        EXPECT_NEAR(s.t_s - last_gnss_t_s, 0.1, 1e-9);
      }
      last_gnss_t_s = s.t_s;
    }
  }
  // The noise is the scenario's (quantisation of 1e-7 deg adds about 0.004 m rms).
  const double rms_m = std::sqrt(sum_sq_m2 / fixes);
  EXPECT_GT(rms_m, 0.5 * sigma_m);
  EXPECT_LT(rms_m, 1.5 * sigma_m);

  // The vehicle started on the figure-8 at s = 5 m, heading along it.
  const control::PathPoint start = control::make_figure_eight().at(5.0);
  const auto first = vio::decode_position_rapid_update(tractor.front());
  const auto en = field.to_east_north(first.message.latitude_deg, first.message.longitude_deg);
  EXPECT_NEAR(en->east_m, start.x_m, 0.1);
  EXPECT_NEAR(en->north_m, start.y_m, 0.1);
}

TEST(VirtualVehicle, GnssNoiseDoesNotDependOnTheOtherRatesOrThePollRate) {
  VirtualVehicleOptions other = options_for("wet-grass", 7);
  other.machine_info_period_s = 0.05;
  other.feedback_period_s = 0.2;
  other.publish_tractor_angle_sensor = false;
  VirtualVehicle a(options_for("wet-grass", 7)), b(other);
  std::vector<CanFrame> gnss_a, gnss_b;
  std::array<CanFrame, VirtualVehicle::kMaxFramesPerPoll> buf{};
  for (int k = 0; k <= 300; ++k) {  // a polled every 10 ms, b every 50 ms
    const double t_s = k * 0.01;
    for (std::size_t i = 0, n = a.poll_frames(t_s, buf); i < n; ++i) gnss_a.push_back(buf[i]);
    if (k % 5 != 0) continue;
    for (std::size_t i = 0, n = b.poll_frames(t_s, buf); i < n; ++i) gnss_b.push_back(buf[i]);
  }
  gnss_a = select(gnss_a, vio::pgn::kPositionRapidUpdate);
  gnss_b = select(gnss_b, vio::pgn::kPositionRapidUpdate);
  ASSERT_EQ(62u, gnss_a.size());
  EXPECT_EQ(gnss_a, gnss_b);
}

TEST(VirtualVehicle, GuidanceCommandSteersTheTractorThroughTheActuatorLag) {
  Harness h(options_for("wet-grass"));
  FakeController c;
  const double kappa = 0.1;
  const double target = std::atan(kappa * kLt);
  h.run_until(0.99);  // the operator drives straight
  EXPECT_EQ(TractorSteerMode::kManual, h.vehicle.steering().tractor_mode);
  EXPECT_EQ(0.0, h.vehicle.plant_state().steer_rad(kDeltaT));

  const double tau_s = h.vehicle.options().scenario.tractor_actuator.time_constant_s;
  const auto steer = [&](double) { return std::vector<CanFrame>{c.steer(kappa)}; };
  for (const double x_s : {0.1, 0.5, 1.0, 3.0}) {
    h.run_until(1.0 + x_s, steer);
    // From 0, within the rate limit's band: the exact first-order response.
    EXPECT_NEAR(h.vehicle.plant_state().steer_rad(kDeltaT), target * (1.0 - std::exp(-x_s / tau_s)),
                1e-9)
        << x_s;
  }
  EXPECT_EQ(TractorSteerMode::kGuided, h.vehicle.steering().tractor_mode);
  EXPECT_NEAR(target, h.vehicle.steering().tractor_target_rad, 1e-3);  // curvature quantum
  EXPECT_TRUE(h.vehicle.guided());
  EXPECT_EQ(31u, h.vehicle.counters().guidance_commands_applied);
  EXPECT_GT(h.vehicle.plant_state().x(control::kPsiT),
            control::make_figure_eight().at(5.0).tangent_rad);

  // Machine info and the angle sensor report the measured angle (bias 0.3 deg, noise 0.1 deg).
  const auto info = h.last_machine_info();
  ASSERT_TRUE(info.estimated_curvature_per_m.has_value());
  EXPECT_NEAR(kappa, *info.estimated_curvature_per_m, 0.012);
  EXPECT_EQ(vio::MechanicalLockout::kNotActive, info.mechanical_lockout);
  EXPECT_EQ(vio::SteeringReadiness::kReady, info.steering_readiness);
  EXPECT_EQ(vio::RemoteEngageSwitch::kOn, info.remote_engage_switch);
  const auto angle =
      vio::decode_tractor_steering_angle(h.frames(vio::pgn::kTractorSteeringAngle).back());
  ASSERT_TRUE(angle.ok());
  EXPECT_NEAR(target + control::deg_to_rad(0.3), angle.message.angle_rad, control::deg_to_rad(0.5));
  EXPECT_EQ(vio::AngleSensorStatus::kOk, angle.message.status);

  // "Not intended to steer" holds the angle where it is when the command arrives.
  const auto not_intended = [&](double) {
    return std::vector<CanFrame>{c.guidance(-0.1, CurvatureCommandStatus::kNotIntendedToSteer)};
  };
  h.run_until(4.1, not_intended);
  const double held = h.vehicle.plant_state().steer_rad(kDeltaT);
  h.run_until(6.0, not_intended);
  EXPECT_EQ(TractorSteerMode::kHold, h.vehicle.steering().tractor_mode);
  EXPECT_EQ(held, h.vehicle.plant_state().steer_rad(kDeltaT));
  EXPECT_FALSE(h.vehicle.guided());
  expect_counters_add_up(h.vehicle.counters());
}

TEST(VirtualVehicle, TrailerCommandWithBadCrcOrRepeatedCounterIsRejectedAndNotApplied) {
  Harness h(options_for("ideal"));  // ideal actuators: the angle is the command at once
  FakeController c;
  h.vehicle.on_frame(c.trailer(0.1, TrailerSteerMode::kSteer), 0.0);  // counter 0
  h.run_until(0.2);
  EXPECT_NEAR(0.1, h.vehicle.plant_state().steer_rad(kDeltaI), 1e-12);
  EXPECT_EQ(1u, h.vehicle.counters().trailer_commands_applied);

  CanFrame corrupted = c.trailer(0.3, TrailerSteerMode::kSteer);  // counter 1
  corrupted.data[0] ^= 0x01;
  h.vehicle.on_frame(corrupted, 0.25);
  const CanFrame repeated = c.trailer(0.3, TrailerSteerMode::kSteer, 0);  // counter 0 again
  h.vehicle.on_frame(repeated, 0.26);
  h.run_until(0.5);
  EXPECT_NEAR(0.1, h.vehicle.plant_state().steer_rad(kDeltaI), 1e-12);
  EXPECT_EQ(1u, h.vehicle.counters().rejected_checksum);
  EXPECT_EQ(1u, h.vehicle.counters().rejected_repeated);
  EXPECT_EQ(1u, h.vehicle.counters().trailer_commands_applied);

  h.vehicle.on_frame(c.trailer(0.2, TrailerSteerMode::kSteer, 1), 0.55);  // the next counter
  h.run_until(0.7);
  EXPECT_NEAR(0.2, h.vehicle.plant_state().steer_rad(kDeltaI), 1e-12);
  EXPECT_EQ(2u, h.vehicle.counters().trailer_commands_applied);
  const auto fb = h.last_feedback();
  EXPECT_EQ(TrailerSteerMode::kSteer, fb.mode);
  EXPECT_NEAR(0.2, fb.angle_rad, 1e-4);
  EXPECT_FALSE(fb.at_limit);

  // Beyond the trailer's 25 deg the actuator saturates and reports it.
  h.vehicle.on_frame(c.trailer(0.6, TrailerSteerMode::kSteer, 2), 0.75);
  h.run_until(1.0);
  EXPECT_TRUE(h.last_feedback().at_limit);

  // A heartbeat with a bad CRC does not count as a sign of life either.
  CanFrame bad_heartbeat = c.heartbeat();
  bad_heartbeat.data[7] ^= 0xFF;
  h.vehicle.on_frame(bad_heartbeat, 1.0);
  EXPECT_EQ(2u, h.vehicle.counters().rejected_checksum);
  EXPECT_EQ(0u, h.vehicle.counters().heartbeats);
  expect_counters_add_up(h.vehicle.counters());
}

TEST(VirtualVehicle, TrailerHoldKeepsTheAngleItHadWhenTheCommandArrived) {
  Harness h(options_for("wet-grass"));  // lagging actuator: still moving at the hold
  FakeController c;
  h.vehicle.on_frame(c.trailer(0.3, TrailerSteerMode::kSteer), 0.0);
  h.run_until(0.5);
  h.vehicle.on_frame(c.trailer(0.3, TrailerSteerMode::kHold), 0.5);
  const double held = h.vehicle.plant_state().steer_rad(kDeltaI);
  EXPECT_GT(held, 0.05);
  EXPECT_LT(held, 0.25);
  h.run_until(3.0);
  EXPECT_EQ(held, h.vehicle.plant_state().steer_rad(kDeltaI));
  EXPECT_EQ(TrailerSteerMode::kHold, h.last_feedback().mode);
  h.vehicle.on_frame(c.trailer(0.0, TrailerSteerMode::kDisengaged), 3.0);
  h.run_until(3.4);  // within the command timeout (then it would report kHold again)
  EXPECT_EQ(held, h.vehicle.plant_state().steer_rad(kDeltaI));
  EXPECT_EQ(TrailerSteerMode::kDisengaged, h.last_feedback().mode);
}

TEST(VirtualVehicle, OperatorLockoutIgnoresCommandsAndShowsInMachineInfo) {
  Harness h(options_for("ideal"));
  FakeController c;
  const auto controller = [&](double kappa, double trailer_rad) {
    return [&c, kappa, trailer_rad](double) {
      return std::vector<CanFrame>{c.steer(kappa), c.trailer(trailer_rad, TrailerSteerMode::kSteer),
                                   c.heartbeat()};
    };
  };
  h.run_until(1.0, controller(0.1, 0.05));
  const double tractor_held = h.vehicle.plant_state().steer_rad(kDeltaT);
  EXPECT_NEAR(std::atan(0.1 * kLt), tractor_held, 1e-3);

  h.vehicle.set_operator_lockout(true);
  h.run_until(3.0, controller(-0.1, -0.1));
  EXPECT_TRUE(h.vehicle.operator_lockout());
  EXPECT_EQ(tractor_held, h.vehicle.plant_state().steer_rad(kDeltaT));
  EXPECT_NEAR(0.05, h.vehicle.plant_state().steer_rad(kDeltaI), 1e-12);
  EXPECT_EQ(TractorSteerMode::kHold, h.vehicle.steering().tractor_mode);
  EXPECT_FALSE(h.vehicle.guided());
  EXPECT_EQ(40u, h.vehicle.counters().commands_ignored_lockout);  // 20 periods, two commands
  EXPECT_NEAR(h.vehicle.options().scenario.speed_mps, h.vehicle.speed_mps(), 1e-12);  // alive
  const auto info = h.last_machine_info();
  EXPECT_EQ(vio::MechanicalLockout::kActive, info.mechanical_lockout);
  EXPECT_EQ(vio::GuidanceLimitStatus::kOperatorLimited, info.limit_status);
  const auto fb = h.last_feedback();
  EXPECT_TRUE(fb.manual_override);
  EXPECT_EQ(TrailerSteerMode::kHold, fb.mode);

  h.vehicle.set_operator_lockout(false);
  h.run_until(4.0, controller(-0.1, -0.1));
  EXPECT_NEAR(-std::atan(0.1 * kLt), h.vehicle.plant_state().steer_rad(kDeltaT), 1e-3);
  EXPECT_NEAR(-0.1, h.vehicle.plant_state().steer_rad(kDeltaI), 1e-12);
  EXPECT_EQ(vio::MechanicalLockout::kNotActive, h.last_machine_info().mechanical_lockout);
  EXPECT_TRUE(h.vehicle.guided());
  expect_counters_add_up(h.vehicle.counters());
}

TEST(VirtualVehicle, SilenceBeyondTheTimeoutStopsTheVehicleAndCommandsResume) {
  Harness h(options_for("ideal"));
  FakeController c;
  const auto guide = [&](double) {
    return std::vector<CanFrame>{c.steer(0.05), c.trailer(0.02, TrailerSteerMode::kSteer)};
  };
  const double cruise_mps = h.vehicle.options().scenario.speed_mps;
  h.run_until(1.0, guide);  // last frames at t = 1.0
  h.run_until(1.5);         // within command_timeout_s = 0.5 s: still driving, still steering
  EXPECT_TRUE(h.vehicle.controller_alive());
  EXPECT_EQ(cruise_mps, h.vehicle.speed_mps());
  EXPECT_EQ(0u, h.vehicle.counters().command_timeouts);

  h.run_until(2.0);
  EXPECT_FALSE(h.vehicle.controller_alive());
  EXPECT_EQ(1u, h.vehicle.counters().command_timeouts);
  EXPECT_LT(h.vehicle.speed_mps(), cruise_mps);  // decelerating at 1 m/s^2
  EXPECT_GT(h.vehicle.speed_mps(), 0.0);
  EXPECT_EQ(TractorSteerMode::kHold, h.vehicle.steering().tractor_mode);
  EXPECT_EQ(TrailerSteerMode::kHold, h.vehicle.steering().trailer_mode);
  const control::Input steer_held = h.vehicle.plant_state().steer_rad;

  h.run_until(3.0);
  EXPECT_EQ(0.0, h.vehicle.speed_mps());
  const control::State parked = h.vehicle.plant_state().x;
  h.run_until(5.0);
  EXPECT_EQ(parked, h.vehicle.plant_state().x);  // standstill
  EXPECT_EQ(steer_held, h.vehicle.plant_state().steer_rad);
  EXPECT_EQ(1u, h.vehicle.counters().command_timeouts);
  EXPECT_EQ(vio::TrailerSteerMode::kHold, h.last_feedback().mode);

  h.run_until(7.0, guide);  // the controller is back
  EXPECT_TRUE(h.vehicle.controller_alive());
  EXPECT_EQ(cruise_mps, h.vehicle.speed_mps());
  EXPECT_NE(parked, h.vehicle.plant_state().x);
  EXPECT_EQ(TractorSteerMode::kGuided, h.vehicle.steering().tractor_mode);
  EXPECT_EQ(TrailerSteerMode::kSteer, h.vehicle.steering().trailer_mode);
  EXPECT_NEAR(0.02, h.vehicle.plant_state().steer_rad(kDeltaI), 1e-12);
}

TEST(VirtualVehicle, GuidanceHandingBackAtThePathEndStopsTheVehicleUntilItEngagesAgain) {
  Harness h(options_for("ideal"));
  FakeController c;
  const auto guide = [&](double) {
    return std::vector<CanFrame>{c.steer(0.05), c.trailer(0.02, TrailerSteerMode::kSteer),
                                 c.heartbeat()};
  };
  // What the controller sends in standby after the end of the path: not intended to steer,
  // trailer disengaged, heartbeat "standby, path complete".
  const auto handed_back = [&](double) {
    return std::vector<CanFrame>{
        c.guidance(0.05, vio::CurvatureCommandStatus::kNotIntendedToSteer),
        c.trailer(0.02, TrailerSteerMode::kDisengaged),
        c.heartbeat(vio::ControllerState::kStandby, vio::kReasonPathComplete)};
  };
  const double cruise_mps = h.vehicle.options().scenario.speed_mps;
  h.run_until(1.0, guide);
  EXPECT_FALSE(h.vehicle.stopped_at_path_end());
  h.run_until(1.5, handed_back);
  EXPECT_TRUE(h.vehicle.stopped_at_path_end());
  EXPECT_TRUE(h.vehicle.controller_alive())
      << "the controller is alive: it is the driver who stops";
  EXPECT_LT(h.vehicle.speed_mps(), cruise_mps);
  EXPECT_GT(h.vehicle.speed_mps(), 0.0);
  EXPECT_EQ(TractorSteerMode::kHold, h.vehicle.steering().tractor_mode);
  EXPECT_EQ(TrailerSteerMode::kDisengaged, h.vehicle.steering().trailer_mode);
  const control::Input steer_held = h.vehicle.plant_state().steer_rad;
  h.run_until(2.5, handed_back);  // 1 m/s at 1 m/s^2: standstill after 1 s
  EXPECT_EQ(0.0, h.vehicle.speed_mps());
  const control::State parked = h.vehicle.plant_state().x;
  h.run_until(4.0, handed_back);
  EXPECT_EQ(parked, h.vehicle.plant_state().x);
  EXPECT_EQ(steer_held, h.vehicle.plant_state().steer_rad);
  EXPECT_EQ(0u, h.vehicle.counters().command_timeouts);
  // A heartbeat in standby without the reason (e.g. after a path switch) does not start it.
  h.run_until(4.5, [&](double) {
    return std::vector<CanFrame>{c.heartbeat(vio::ControllerState::kStandby, 0)};
  });
  EXPECT_TRUE(h.vehicle.stopped_at_path_end());
  EXPECT_EQ(parked, h.vehicle.plant_state().x);
  h.run_until(6.0, guide);  // engaged again: the driver drives on
  EXPECT_FALSE(h.vehicle.stopped_at_path_end());
  EXPECT_EQ(cruise_mps, h.vehicle.speed_mps());
  EXPECT_NE(parked, h.vehicle.plant_state().x);
  EXPECT_EQ(TractorSteerMode::kGuided, h.vehicle.steering().tractor_mode);
}

TEST(VirtualVehicle, HeartbeatsAloneKeepTheControllerAlive) {
  Harness h(options_for("ideal"));
  FakeController c;
  h.run_until(3.0, [&](double) { return std::vector<CanFrame>{c.heartbeat()}; });
  EXPECT_TRUE(h.vehicle.controller_alive());
  EXPECT_EQ(31u, h.vehicle.counters().heartbeats);
  EXPECT_EQ(0u, h.vehicle.counters().command_timeouts);
  EXPECT_EQ(TractorSteerMode::kManual, h.vehicle.steering().tractor_mode);
}

TEST(VirtualVehicle, TrueMetricsAreCountedOnlyWhileGuided) {
  Harness h(options_for("ideal", 4));
  FakeController c;
  h.run_until(2.0);  // operator only
  EXPECT_EQ(0, h.vehicle.summary().metrics.samples);
  h.run_until(5.0, [&](double) { return std::vector<CanFrame>{c.steer(0.0)}; });
  h.run_until(7.0, [&](double) {
    return std::vector<CanFrame>{c.guidance(0.0, CurvatureCommandStatus::kNotIntendedToSteer)};
  });

  const control::RunSummary s = h.vehicle.summary();
  EXPECT_EQ("unknown", s.controller);
  EXPECT_EQ("ideal", s.scenario);
  EXPECT_EQ(4u, s.seed);
  EXPECT_EQ(30, s.metrics.samples);  // the GNSS instants 2.1 .. 5.0 s (first command at 2.1)
  // Straight ahead on the first straight of the figure-8: both bodies on the path.
  EXPECT_EQ(30, s.metrics.errors.tractor_straight.samples);
  EXPECT_EQ(0, s.metrics.errors.tractor_curved.samples);
  EXPECT_LT(s.metrics.errors.tractor_straight.max_m, 1e-6);
  EXPECT_LT(s.metrics.errors.trailer_straight.max_m, 1e-6);
  EXPECT_EQ(0, s.metrics.bound_violations);
  // True progress: 7 s at 1 m/s along the path.
  EXPECT_NEAR(7.0, h.vehicle.progress_m(), 1e-6);
  EXPECT_NEAR(7.0 / control::make_figure_eight().length_m(), h.vehicle.laps(), 1e-9);
}

TEST(VirtualVehicle, FramesFromOthersAndUnknownFramesAreCountedAndIgnored) {
  Harness h(options_for("ideal"));
  const vio::BusAddresses a;
  FakeController stranger(vio::BusAddresses{.controller = 0x90});
  h.vehicle.on_frame(stranger.steer(0.1), 0.0);
  CanFrame standard = FakeController{}.steer(0.1);
  standard.extended = false;
  standard.id &= 0x7FF;
  h.vehicle.on_frame(standard, 0.0);
  const auto to_global =
      vio::encode(vio::GuidanceSystemCommand{0.1, CurvatureCommandStatus::kIntendedToSteer},
                  a.controller, vio::kGlobalAddress);
  h.vehicle.on_frame(to_global.frame, 0.0);
  const auto position = vio::encode(vio::PositionRapidUpdate{52.0, 8.0}, a.controller);
  h.vehicle.on_frame(position.frame, 0.0);
  CanFrame short_command = FakeController{}.steer(0.1);
  short_command.dlc = 3;
  h.vehicle.on_frame(short_command, 0.0);
  h.run_until(1.0);

  const VehicleCounters& k = h.vehicle.counters();
  EXPECT_EQ(5u, k.frames_received);
  EXPECT_EQ(2u, k.ignored_foreign_source);
  EXPECT_EQ(1u, k.ignored_wrong_destination);
  EXPECT_EQ(1u, k.ignored_unknown_pgn);
  EXPECT_EQ(1u, k.rejected_malformed);
  EXPECT_EQ(0u, k.frames_accepted);
  EXPECT_EQ(0u, k.guidance_commands_applied);
  EXPECT_EQ(0.0, h.vehicle.plant_state().steer_rad(kDeltaT));
  EXPECT_EQ(TractorSteerMode::kManual, h.vehicle.steering().tractor_mode);
  expect_counters_add_up(k);
}

}  // namespace
}  // namespace hitch::vehicle

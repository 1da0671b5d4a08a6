// The codec, the E2E checker and the geodesy conversions run in the control loop: they must not
// allocate. Every heap allocation of this binary (malloc and friends, hence operator new) is
// counted while a flag is set (tests/support/count_allocations.hpp).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <limits>

#include "hitch/vio/e2e.hpp"
#include "hitch/vio/geodesy.hpp"
#include "hitch/vio/guidance.hpp"
#include "hitch/vio/position.hpp"
#include "hitch/vio/proprietary.hpp"
#include "support/count_allocations.hpp"

namespace {
volatile double g_sink = 0.0;  // keeps the results alive
}  // namespace

namespace hitch::vio {
namespace {

TEST(CodecNoAllocation, EncodeDecodeCheckAndConvert) {
  const FieldFrame field(GeodeticPoint{48.7758, 9.1829, 250.0});  // allocates: not counted
  E2eChecker checker;
  RollingCounter counter;
  double sink = 0.0;
  long allocations = 0;
  {
    testing::AllocationCounter allocation_counter;
    for (int i = 0; i < 200; ++i) {
      const double x = (i - 100) * 0.01;
      const auto cmd =
          encode(GuidanceSystemCommand{x, CurvatureCommandStatus::kIntendedToSteer}, 0x80, 0x13);
      sink += *decode_guidance_system_command(cmd.frame).message.curvature_per_m;
      GuidanceMachineInfo info;
      info.estimated_curvature_per_m = x;
      sink += *decode_guidance_machine_info(encode(info, 0x13, 0xFF).frame)
                   .message.estimated_curvature_per_m;
      const auto pos = encode(PositionRapidUpdate{48.7758 + x * 1e-3, 9.1829 - x * 1e-3}, 0x1C);
      const auto fix = decode_position_rapid_update(pos.frame).message;
      sink += field.to_east_north(fix.latitude_deg, fix.longitude_deg)->east_m;
      sink += field.to_geodetic(EastNorth{x * 100, -x * 50})->latitude_deg;
      const auto trailer =
          encode(TrailerSteeringCommand{x * 0.5, TrailerSteerMode::kSteer, counter.next()}, 0x80);
      sink += checker.check(trailer.frame).accept() ? 1.0 : 0.0;
      sink += decode_trailer_steering_command(trailer.frame).message.angle_rad;
      sink += decode_trailer_steering_feedback(
                  encode(TrailerSteeringFeedback{x * 0.5, {}, {}, {}, {}, 0, 0}, 0x81).frame)
                  .message.angle_rad;
      sink += decode_tractor_steering_angle(encode(TractorSteeringAngle{x, {}, 0}, 0x82).frame)
                  .message.angle_rad;
      sink += decode_controller_heartbeat(encode(ControllerHeartbeat{}, 0x80).frame)
                  .message.cycle_count;
      sink +=
          encode(GuidanceSystemCommand{std::numeric_limits<double>::quiet_NaN(), {}}, 0x80, 0x13)
                  .ok()
              ? 1.0
              : 0.0;  // NaN path
    }
    allocations = allocation_counter.count();
  }
  EXPECT_EQ(allocations, 0);
  g_sink = sink;
}

}  // namespace
}  // namespace hitch::vio

// The codec, the E2E checker and the geodesy conversions run in the control loop: they must not
// allocate. Every heap allocation of this binary (malloc and friends, hence operator new) is
// counted while a flag is set (the interposition of tests/control/test_no_allocation.cpp).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <limits>

#include "hitch/vio/e2e.hpp"
#include "hitch/vio/geodesy.hpp"
#include "hitch/vio/guidance.hpp"
#include "hitch/vio/position.hpp"
#include "hitch/vio/proprietary.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
volatile double g_sink = 0.0;  // keeps the results alive
void count() noexcept {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t align, std::size_t size);
void __libc_free(void* p);

void* malloc(std::size_t size) {
  count();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  count();
  return __libc_realloc(p, size);
}
void* aligned_alloc(std::size_t align, std::size_t size) {
  count();
  return __libc_memalign(align, size);
}
int posix_memalign(void** out, std::size_t align, std::size_t size) {
  count();
  *out = __libc_memalign(align, size);
  return *out != nullptr ? 0 : 12;  // ENOMEM
}
void free(void* p) { __libc_free(p); }
}

namespace hitch::vio {
namespace {

TEST(CodecNoAllocation, EncodeDecodeCheckAndConvert) {
  const FieldFrame field(GeodeticPoint{48.7758, 9.1829, 250.0});  // allocates: not counted
  E2eChecker checker;
  RollingCounter counter;
  double sink = 0.0;
  g_allocations = 0;
  g_counting = true;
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
    sink +=
        decode_controller_heartbeat(encode(ControllerHeartbeat{}, 0x80).frame).message.cycle_count;
    sink +=
        encode(GuidanceSystemCommand{std::numeric_limits<double>::quiet_NaN(), {}}, 0x80, 0x13).ok()
            ? 1.0
            : 0.0;  // NaN path
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  g_sink = sink;
}

}  // namespace
}  // namespace hitch::vio

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "hitch/control/path/figure_eight.hpp"
#include "hitch/control/path/horizon_reference.hpp"
#include "hitch/control/path/path.hpp"
#include "support/invalid_argument.hpp"

// Counts global operator new calls so that the tests can check update() does not allocate.
// noinline keeps GCC from pairing the inlined malloc/free with new/delete expressions
// (-Wmismatched-new-delete false positive).
namespace {
std::atomic<long> g_allocations{0};
}  // namespace

__attribute__((noinline)) void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
__attribute__((noinline)) void operator delete(void* p) noexcept { std::free(p); }
__attribute__((noinline)) void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace hitch::control {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

template <typename Fn>
void expect_invalid(Fn&& fn, const std::string& part) {
  const std::string what = hitch::testing::invalid_argument_message(fn);
  if (what.empty()) ADD_FAILURE() << "expected std::invalid_argument";
  EXPECT_NE(what.find(part), std::string::npos) << what;
}

std::shared_ptr<const Path> figure_eight() {
  return std::make_shared<const Path>(make_figure_eight());
}

/// Straight 100 m along +x.
std::shared_ptr<const Path> straight() {
  return std::make_shared<const Path>(
      Path::from_segments({LineSegment{{0.0, 0.0}, {100.0, 0.0}}}, false));
}

struct Eight {
  double alpha = std::asin(10.0 / 22.0);
  double straight_m = 2.0 * std::sqrt(22.0 * 22.0 - 10.0 * 10.0);
  double circle_m = 10.0 * (kPi + 2.0 * std::asin(10.0 / 22.0));
};

TEST(HorizonReferenceOptions, ValidationNamesTheField) {
  EXPECT_NO_THROW(HorizonReferenceOptions{}.validate());
  HorizonReferenceOptions o;
  o.horizon_steps = 0;
  expect_invalid([&] { o.validate(); }, "HorizonReferenceOptions.horizon_steps");
  o = {};
  o.dt_s = 0.0;
  expect_invalid([&] { o.validate(); }, "HorizonReferenceOptions.dt_s");
  o = {};
  o.speed_mps = -1.0;
  expect_invalid([&] { o.validate(); }, "HorizonReferenceOptions.speed_mps");
  o = {};
  o.speed_mps = kNaN;
  expect_invalid([&] { o.validate(); }, "HorizonReferenceOptions.speed_mps");
  o = {};
  o.window_back_m = -0.1;
  expect_invalid([&] { o.validate(); }, "HorizonReferenceOptions.window_back_m");
  o = {};
  o.window_ahead_m = 0.0;
  expect_invalid([&] { o.validate(); }, "HorizonReferenceOptions.window_ahead_m");
  o = {};
  o.window_ahead_m = std::numeric_limits<double>::infinity();
  expect_invalid([&] { o.validate(); }, "HorizonReferenceOptions.window_ahead_m");
  // The tracker validates too, and rejects a null path.
  o = {};
  o.dt_s = -0.1;
  expect_invalid([&] { BodyReferenceTracker t(figure_eight(), o); }, "dt_s");
  expect_invalid([] { BodyReferenceTracker t(nullptr, HorizonReferenceOptions{}); }, "null");
  expect_invalid([] { HorizonReference r(0); }, "horizon_steps");
}

TEST(HorizonReference, AllocatesNPlusOneColumns) {
  const HorizonReference ref(30);
  EXPECT_EQ(ref.pose.rows(), 3);
  EXPECT_EQ(ref.pose.cols(), 31);
  EXPECT_EQ(ref.curvature_per_m.size(), 31);
}

TEST(BodyReferenceTracker, SpacingIsSpeedTimesDtOnAStraight) {
  HorizonReferenceOptions o;
  o.speed_mps = 1.5;
  BodyReferenceTracker tracker(straight(), o);
  HorizonReference ref(o.horizon_steps);
  tracker.update(10.0, 0.3, 0.05, ref);
  EXPECT_NEAR(ref.projection.s_m, 10.0, 1e-12);
  EXPECT_NEAR(ref.projection.lateral_m, 0.3, 1e-12);
  EXPECT_EQ(ref.progress_m, 0.0);
  for (int k = 0; k <= o.horizon_steps; ++k) {
    EXPECT_NEAR(ref.pose(0, k), 10.0 + 0.15 * k, 1e-12) << k;
    EXPECT_NEAR(ref.pose(1, k), 0.0, 1e-12);
    EXPECT_NEAR(ref.pose(2, k), 0.0, 1e-12);
    EXPECT_EQ(ref.curvature_per_m(k), 0.0);
  }
}

TEST(BodyReferenceTracker, PointsRunOnStraightPastTheEndOfAnOpenPath) {
  BodyReferenceTracker tracker(straight(), HorizonReferenceOptions{});
  HorizonReference ref(30);
  tracker.update(99.0, -0.2, 0.0, ref);
  EXPECT_NEAR(ref.pose(0, 5), 99.5, 1e-12);
  for (int k = 10; k <= 30; ++k) EXPECT_NEAR(ref.pose(0, k), 99.0 + 0.1 * k, 1e-12) << k;
}

TEST(BodyReferenceTracker, SpacingAlongTheFigureEightCircles) {
  const auto path = figure_eight();
  const Eight g;
  HorizonReferenceOptions o;
  o.speed_mps = 2.0;  // spacing 0.2 m
  BodyReferenceTracker tracker(path, o);
  HorizonReference ref(o.horizon_steps);
  // Start 1 m before the end of line 1: the horizon enters the right circle.
  const double s0 = g.straight_m - 1.0;
  const PathPoint start = path->at(s0);
  tracker.update(start.x_m, start.y_m, start.tangent_rad, ref);
  ASSERT_NEAR(ref.projection.s_m, s0, 1e-9);
  for (int k = 0; k <= o.horizon_steps; ++k) {
    const PathProjection p = path->project_near(ref.pose(0, k), ref.pose(1, k), s0, 1.0, 8.0);
    EXPECT_NEAR(p.s_m, s0 + 0.2 * k, 1e-9) << k;
    EXPECT_NEAR(p.distance_m, 0.0, 1e-9);
    if (k != 5) {  // k = 5 sits on the line/arc joint
      EXPECT_NEAR(ref.curvature_per_m(k), k < 5 ? 0.0 : -0.1, 1e-12) << k;
    }
  }
  // Chord between two points on the circle: 2 r sin(0.2 / (2 r)).
  const double chord =
      std::hypot(ref.pose(0, 20) - ref.pose(0, 19), ref.pose(1, 20) - ref.pose(1, 19));
  EXPECT_NEAR(chord, 2.0 * 10.0 * std::sin(0.2 / 20.0), 1e-12);
  // Another tracker on the same path with its own speed.
  HorizonReferenceOptions slow = o;
  slow.speed_mps = 0.5;
  BodyReferenceTracker slow_tracker(path, slow);
  HorizonReference slow_ref(slow.horizon_steps);
  slow_tracker.update(start.x_m, start.y_m, start.tangent_rad, slow_ref);
  EXPECT_NEAR(std::hypot(slow_ref.pose(0, 1) - slow_ref.pose(0, 0),
                         slow_ref.pose(1, 1) - slow_ref.pose(1, 0)),
              0.05, 1e-12);
}

TEST(BodyReferenceTracker, YawIsContinuousAcrossPiOnTheLeftCircle) {
  const auto path = figure_eight();
  const Eight g;
  // Top of the left circle (-22, 10): the counter-clockwise tangent passes pi there.
  const double s_top = 2.0 * g.straight_m + g.circle_m + 10.0 * g.alpha;
  const PathPoint body = path->at(s_top - 1.0);
  EXPECT_NEAR(body.tangent_rad, kPi - 0.1, 1e-9);
  BodyReferenceTracker tracker(path, HorizonReferenceOptions{});
  HorizonReference ref(30);
  tracker.update(body.x_m, body.y_m, body.tangent_rad, ref);
  EXPECT_NEAR(ref.pose(2, 0), kPi - 0.1, 1e-9);
  for (int k = 1; k <= 30; ++k) {
    EXPECT_NEAR(ref.pose(2, k) - ref.pose(2, k - 1), 0.01, 1e-9) << k;  // v dt / r
  }
  EXPECT_NEAR(ref.pose(2, 30), kPi + 0.2, 1e-9);

  // The first yaw is unwrapped to within pi of the hint.
  tracker.reset();
  tracker.update(body.x_m, body.y_m, body.tangent_rad + 6.0 * kPi + 0.5, ref);
  EXPECT_NEAR(ref.pose(2, 0), kPi - 0.1 + 6.0 * kPi, 1e-9);
  EXPECT_NEAR(ref.pose(2, 30), kPi + 0.2 + 6.0 * kPi, 1e-9);
  tracker.reset();
  tracker.update(body.x_m, body.y_m, -kPi + 0.05, ref);  // same heading, other representation
  EXPECT_NEAR(ref.pose(2, 0), -kPi - 0.1, 1e-9);
  EXPECT_NEAR(ref.pose(2, 30), -kPi + 0.2, 1e-9);
}

TEST(BodyReferenceTracker, YawIsContinuousAcrossMinusPiOnTheRightCircle) {
  const auto path = figure_eight();
  const Eight g;
  // Bottom of the right circle (22, -10): the clockwise tangent passes -pi there.
  const double s_bottom = g.straight_m + 10.0 * (kPi + g.alpha);
  const PathPoint bottom = path->at(s_bottom);
  EXPECT_NEAR(bottom.x_m, 22.0, 1e-9);
  EXPECT_NEAR(bottom.y_m, -10.0, 1e-9);
  const PathPoint body = path->at(s_bottom - 1.0);
  BodyReferenceTracker tracker(path, HorizonReferenceOptions{});
  HorizonReference ref(30);
  tracker.update(body.x_m, body.y_m, -kPi + 0.1, ref);
  EXPECT_NEAR(ref.pose(2, 0), -kPi + 0.1, 1e-9);
  for (int k = 1; k <= 30; ++k) EXPECT_NEAR(ref.pose(2, k) - ref.pose(2, k - 1), -0.01, 1e-9);
  EXPECT_NEAR(ref.pose(2, 30), -kPi - 0.2, 1e-9);
  for (int k = 0; k <= 30; ++k) EXPECT_NEAR(ref.curvature_per_m(k), -0.1, 1e-12);
}

TEST(BodyReferenceTracker, ProgressCountsLaps) {
  const auto path = figure_eight();
  const double lap_m = path->length_m();
  BodyReferenceTracker tracker(path, HorizonReferenceOptions{});
  HorizonReference ref(30);
  const double s0 = 5.0;
  const int steps = static_cast<int>(std::lround(1.25 * lap_m / 0.1));
  for (int i = 0; i <= steps; ++i) {
    const PathPoint p = path->at(s0 + 0.1 * i);
    tracker.update(p.x_m, p.y_m, p.tangent_rad, ref);
    ASSERT_NEAR(ref.progress_m, 0.1 * i, 1e-6) << i;
    ASSERT_NEAR(ref.projection.s_m, path->wrap_s(s0 + 0.1 * i), 1e-6) << i;
  }
  EXPECT_GT(ref.progress_m, lap_m);
  // Driving backwards counts down.
  for (int i = 1; i <= 10; ++i) {
    const PathPoint p = path->at(s0 + 0.1 * (steps - i));
    tracker.update(p.x_m, p.y_m, p.tangent_rad, ref);
  }
  EXPECT_NEAR(ref.progress_m, 0.1 * (steps - 10), 1e-6);
}

TEST(BodyReferenceTracker, NeverJumpsBranchesAtTheCrossing) {
  const auto path = figure_eight();
  const double lap_m = path->length_m();
  for (const double offset_m : {0.0, 0.4, -0.4}) {
    BodyReferenceTracker tracker(path, HorizonReferenceOptions{});
    HorizonReference ref(30);
    int global_jumps = 0;
    double previous_yaw = 0.0;
    const int steps = static_cast<int>(2.0 * lap_m / 0.1);
    for (int i = 0; i <= steps; ++i) {
      const double s = 0.1 * i;
      const PathPoint p = path->at(s);
      const double x = p.x_m - offset_m * std::sin(p.tangent_rad);  // offset to the left
      const double y = p.y_m + offset_m * std::cos(p.tangent_rad);
      tracker.update(x, y, p.tangent_rad, ref);
      ASSERT_NEAR(ref.progress_m, s, 1e-6) << "offset " << offset_m << " step " << i;
      ASSERT_NEAR(ref.projection.lateral_m, offset_m, 1e-6) << "step " << i;
      ASSERT_NEAR(std::remainder(ref.projection.point.tangent_rad - p.tangent_rad, 2.0 * kPi), 0.0,
                  1e-9);
      if (i > 0) {
        ASSERT_LT(std::abs(std::remainder(ref.pose(2, 0) - previous_yaw, 2 * kPi)), 0.02);
      }
      previous_yaw = ref.pose(2, 0);
      const PathProjection global = path->project(x, y);
      if (std::abs(std::remainder(global.s_m - s, lap_m)) > 1.0) ++global_jumps;
    }
    // A global projection would have jumped branches near the crossing for offset paths.
    if (offset_m != 0.0) {
      EXPECT_GT(global_jumps, 0) << offset_m;
    }
  }
}

TEST(BodyReferenceTracker, ResetAndResetAtChooseTheSearch) {
  const auto path = figure_eight();
  const Eight g;
  const double s2 = 1.5 * g.straight_m + g.circle_m;  // line 2 at the origin
  // On line 1, 5 cm past the origin: 5 cm * sin(2 alpha) from line 2.
  const double x = 0.05 * std::cos(g.alpha);
  const double y = 0.05 * std::sin(g.alpha);
  BodyReferenceTracker tracker(path, HorizonReferenceOptions{});
  HorizonReference ref(30);
  EXPECT_FALSE(tracker.initialised());
  tracker.update(x, y, 0.0, ref);  // global
  EXPECT_TRUE(tracker.initialised());
  EXPECT_NEAR(ref.projection.s_m, 0.5 * g.straight_m + 0.05, 1e-9);
  EXPECT_NEAR(ref.projection.distance_m, 0.0, 1e-9);
  tracker.reset_at(s2 - 0.5);  // searches line 2 only
  tracker.update(x, y, 0.0, ref);
  EXPECT_NEAR(ref.projection.point.tangent_rad, kPi - g.alpha, 1e-9);
  EXPECT_NEAR(ref.projection.distance_m, 0.05 * std::sin(2.0 * g.alpha), 1e-9);
  EXPECT_NEAR(ref.progress_m, 0.5 - 0.05 * std::cos(2.0 * g.alpha), 1e-9);
  EXPECT_NEAR(tracker.last_s_m(), ref.projection.s_m, 0.0);
  tracker.reset();
  tracker.update(x, y, 0.0, ref);
  EXPECT_NEAR(ref.projection.s_m, 0.5 * g.straight_m + 0.05, 1e-9);
  EXPECT_EQ(ref.progress_m, 0.0);
}

TEST(BodyReferenceTracker, UpdateDoesNotAllocate) {
  // A 10^4-point closed polyline and the figure-8.
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 10000; ++i) {
    const double a = 2.0 * kPi * i / 10000;
    points.emplace_back(100.0 * std::cos(a), 100.0 * std::sin(a));
  }
  for (const auto& path :
       {figure_eight(), std::make_shared<const Path>(Path::from_polyline(points, true))}) {
    BodyReferenceTracker tracker(path, HorizonReferenceOptions{});
    HorizonReference ref(30);
    const long before = g_allocations.load();
    for (int i = 0; i < 2000; ++i) {
      const PathPoint p = path->at(0.1 * i);
      tracker.update(p.x_m + 0.1, p.y_m, p.tangent_rad, ref);
    }
    EXPECT_EQ(g_allocations.load(), before);
    EXPECT_NEAR(ref.progress_m, 0.1 * 1999, 0.25);  // the 0.1 m x offset shifts the foot
  }
}

}  // namespace
}  // namespace hitch::control

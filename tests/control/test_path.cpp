#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "hitch/control/path/figure_eight.hpp"
#include "hitch/control/path/path.hpp"
#include "support/invalid_argument.hpp"

namespace hitch::control {
namespace {

constexpr double kTol = 1e-9;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Expects fn() to throw std::invalid_argument whose message contains every one of `parts`.
template <typename Fn>
void expect_invalid(Fn&& fn, const std::vector<std::string>& parts) {
  const std::string what = hitch::testing::invalid_argument_message(fn);
  if (what.empty()) ADD_FAILURE() << "expected std::invalid_argument";
  for (const auto& part : parts) {
    EXPECT_NE(what.find(part), std::string::npos) << "'" << part << "' not in: " << what;
  }
}

double angle_diff(double a_rad, double b_rad) { return std::remainder(a_rad - b_rad, 2.0 * kPi); }

/// Figure-8 quantities computed by hand from r and c.
struct EightGeometry {
  double r, c, alpha, straight_m, circle_m, lap_m;
  EightGeometry(double radius_m, double offset_m)
      : r(radius_m),
        c(offset_m),
        alpha(std::asin(radius_m / offset_m)),
        straight_m(2.0 * std::sqrt(offset_m * offset_m - radius_m * radius_m)),
        circle_m(radius_m * (kPi + 2.0 * std::asin(radius_m / offset_m))),
        lap_m(2.0 * straight_m + 2.0 * circle_m) {}
  double line1_origin_s() const { return 0.5 * straight_m; }
  double line2_origin_s() const { return 1.5 * straight_m + circle_m; }
};

// ---------------------------------------------------------------------------------------------
// Lines and arcs

TEST(PathLine, PointTangentCurvatureAndClamping) {
  const Path path = Path::from_segments({LineSegment{{1.0, 2.0}, {4.0, 6.0}}}, false);
  EXPECT_NEAR(path.length_m(), 5.0, kTol);
  EXPECT_FALSE(path.closed());
  const PathPoint p = path.at(2.5);
  EXPECT_NEAR(p.s_m, 2.5, kTol);
  EXPECT_NEAR(p.x_m, 2.5, kTol);
  EXPECT_NEAR(p.y_m, 4.0, kTol);
  EXPECT_NEAR(p.tangent_rad, std::atan2(4.0, 3.0), kTol);
  EXPECT_EQ(p.curvature_per_m, 0.0);
  const PathPoint before = path.at(-1.0);
  EXPECT_NEAR(before.s_m, 0.0, kTol);
  EXPECT_NEAR(before.x_m, 1.0, kTol);
  EXPECT_NEAR(before.y_m, 2.0, kTol);
  const PathPoint after = path.at(7.0);
  EXPECT_NEAR(after.s_m, 5.0, kTol);
  EXPECT_NEAR(after.x_m, 4.0, kTol);
  EXPECT_NEAR(after.y_m, 6.0, kTol);
  EXPECT_NEAR(path.at(kNaN).s_m, 0.0, kTol);
}

TEST(PathArc, CounterClockwisePointTangentCurvature) {
  ArcSegment arc;
  arc.center_m = {1.0, 1.0};
  arc.radius_m = 2.0;
  arc.start_angle_rad = 0.0;
  arc.sweep_rad = 0.5 * kPi;
  const Path path = Path::from_segments({arc}, false);
  EXPECT_NEAR(path.length_m(), kPi, kTol);  // r * sweep = 2 * pi / 2
  const PathPoint start = path.at(0.0);
  EXPECT_NEAR(start.x_m, 3.0, kTol);
  EXPECT_NEAR(start.y_m, 1.0, kTol);
  EXPECT_NEAR(start.tangent_rad, 0.5 * kPi, kTol);
  const PathPoint mid = path.at(0.5 * kPi);  // polar angle pi/4
  EXPECT_NEAR(mid.x_m, 1.0 + std::sqrt(2.0), kTol);
  EXPECT_NEAR(mid.y_m, 1.0 + std::sqrt(2.0), kTol);
  EXPECT_NEAR(mid.tangent_rad, 0.75 * kPi, kTol);
  EXPECT_NEAR(mid.curvature_per_m, 0.5, kTol);
  const PathPoint end = path.at(kPi);
  EXPECT_NEAR(end.x_m, 1.0, kTol);
  EXPECT_NEAR(end.y_m, 3.0, kTol);
  EXPECT_NEAR(std::abs(end.tangent_rad), kPi, kTol);
}

TEST(PathArc, ClockwisePointTangentCurvature) {
  ArcSegment arc;
  arc.center_m = {0.0, 0.0};
  arc.radius_m = 2.0;
  arc.start_angle_rad = 0.5 * kPi;
  arc.sweep_rad = -0.5 * kPi;
  const Path path = Path::from_segments({arc}, false);
  const PathPoint mid = path.at(0.5 * kPi);
  EXPECT_NEAR(mid.x_m, std::sqrt(2.0), kTol);
  EXPECT_NEAR(mid.y_m, std::sqrt(2.0), kTol);
  EXPECT_NEAR(mid.tangent_rad, -0.25 * kPi, kTol);
  EXPECT_NEAR(mid.curvature_per_m, -0.5, kTol);
  const PathPoint end = path.at(kPi);
  EXPECT_NEAR(end.x_m, 2.0, kTol);
  EXPECT_NEAR(end.y_m, 0.0, kTol);
  EXPECT_NEAR(end.tangent_rad, -0.5 * kPi, kTol);
}

TEST(PathArc, TangentIsWrappedToPlusMinusPi) {
  ArcSegment arc;  // unit circle, left half, counter-clockwise from the top
  arc.radius_m = 1.0;
  arc.start_angle_rad = 0.5 * kPi;
  arc.sweep_rad = kPi;
  const Path path = Path::from_segments({arc}, false);
  EXPECT_NEAR(path.at(0.5 * kPi).tangent_rad, -0.5 * kPi, kTol);  // at (-1, 0), heading south
  EXPECT_NEAR(path.at(0.5 * kPi).x_m, -1.0, kTol);
}

TEST(PathBuilder, LineArcLineGeometry) {
  const Path path =
      PathBuilder(Pose2{0.0, 0.0, 0.0}).line(10.0).arc(5.0, 0.5 * kPi).line(3.0).build(false);
  ASSERT_EQ(path.segments().size(), 3u);
  EXPECT_NEAR(path.length_m(), 13.0 + 2.5 * kPi, kTol);
  EXPECT_NEAR(path.segment_start_s_m(2), 10.0 + 2.5 * kPi, kTol);
  const auto& arc = std::get<ArcSegment>(path.segments()[1]);
  EXPECT_NEAR(arc.center_m.x(), 10.0, kTol);
  EXPECT_NEAR(arc.center_m.y(), 5.0, kTol);
  const PathPoint on_arc = path.at(10.0 + 1.25 * kPi);  // 45 degrees into the turn
  EXPECT_NEAR(on_arc.x_m, 10.0 + 5.0 * std::sqrt(0.5), kTol);
  EXPECT_NEAR(on_arc.y_m, 5.0 - 5.0 * std::sqrt(0.5), kTol);
  EXPECT_NEAR(on_arc.tangent_rad, 0.25 * kPi, kTol);
  EXPECT_NEAR(on_arc.curvature_per_m, 0.2, kTol);
  const PathPoint end = path.at(path.length_m());
  EXPECT_NEAR(end.x_m, 15.0, kTol);
  EXPECT_NEAR(end.y_m, 8.0, kTol);
  EXPECT_NEAR(end.tangent_rad, 0.5 * kPi, kTol);
  EXPECT_EQ(path.at(11.0).curvature_per_m, 0.2);
  EXPECT_EQ(path.at(9.0).curvature_per_m, 0.0);
}

TEST(PathBuilder, RightTurnAndValidation) {
  const Path path = PathBuilder(Pose2{0.0, 0.0, 0.5 * kPi}).arc(2.0, -0.5 * kPi).build(false);
  const PathPoint end = path.at(path.length_m());
  EXPECT_NEAR(end.x_m, 2.0, kTol);
  EXPECT_NEAR(end.y_m, 2.0, kTol);
  EXPECT_NEAR(end.tangent_rad, 0.0, kTol);
  EXPECT_NEAR(end.curvature_per_m, -0.5, kTol);
  expect_invalid([] { PathBuilder(Pose2{}).line(-1.0); }, {"length_m"});
  expect_invalid([] { PathBuilder(Pose2{}).line(kNaN); }, {"length_m"});
  expect_invalid([] { PathBuilder(Pose2{}).arc(0.0, 1.0); }, {"radius_m"});
  expect_invalid([] { PathBuilder(Pose2{}).arc(1.0, 0.0); }, {"sweep_rad"});
  expect_invalid([] { (void)PathBuilder(Pose2{}).line(1.0).build(true); }, {"segment 0"});
}

TEST(PathClosed, AtWrapsModuloLength) {
  // Stadium: 10 m straights, half circles of radius 5.
  const Path path =
      PathBuilder(Pose2{}).line(10.0).arc(5.0, kPi).line(10.0).arc(5.0, kPi).build(true);
  EXPECT_TRUE(path.closed());
  const double lap_m = 20.0 + 10.0 * kPi;
  EXPECT_NEAR(path.length_m(), lap_m, kTol);
  const PathPoint p = path.at(lap_m + 3.0);
  EXPECT_NEAR(p.s_m, 3.0, 1e-9);
  EXPECT_NEAR(p.x_m, 3.0, 1e-9);
  EXPECT_NEAR(p.y_m, 0.0, 1e-9);
  EXPECT_NEAR(path.at(2.0 * lap_m + 3.0).x_m, 3.0, 1e-9);
  const PathPoint back = path.at(-3.0);
  const PathPoint same = path.at(lap_m - 3.0);
  EXPECT_NEAR(back.s_m, lap_m - 3.0, 1e-9);
  EXPECT_NEAR(back.x_m, same.x_m, 1e-9);
  EXPECT_NEAR(back.y_m, same.y_m, 1e-9);
  EXPECT_EQ(path.at(path.length_m()).s_m, 0.0);
  EXPECT_NEAR(path.wrap_s(-lap_m - 1.0), lap_m - 1.0, 1e-9);
}

TEST(PathValidation, FromSegmentsNamesIndexAndReason) {
  expect_invalid([] { (void)Path::from_segments({}, false); }, {"at least one segment"});
  expect_invalid(
      [] {
        (void)Path::from_segments({LineSegment{{0, 0}, {1, 0}}, LineSegment{{1, 0}, {kNaN, 0}}},
                                  false);
      },
      {"segment 1", "non-finite"});
  ArcSegment zero_radius;
  zero_radius.radius_m = 0.0;
  zero_radius.sweep_rad = 1.0;
  expect_invalid([&] { (void)Path::from_segments({zero_radius}, false); },
                 {"segment 0", "radius_m"});
  ArcSegment zero_sweep;
  zero_sweep.radius_m = 1.0;
  zero_sweep.sweep_rad = 0.0;
  expect_invalid(
      [&] {
        (void)Path::from_segments({LineSegment{{1, 0}, {2, 0}}, zero_sweep}, false);
      },
      {"segment 1", "sweep"});
  expect_invalid(
      [] {
        (void)Path::from_segments({LineSegment{{1, 1}, {1, 1}}}, false);
      },
      {"segment 0", "zero length"});
  expect_invalid(
      [] {
        (void)Path::from_segments({LineSegment{{0, 0}, {1, 0}}, LineSegment{{1, 0.1}, {2, 0}}},
                                  false);
      },
      {"segment 1", "segment 0"});
  expect_invalid(
      [] {
        (void)Path::from_segments({LineSegment{{0, 0}, {1, 0}}, LineSegment{{1, 0}, {1, 1}}}, true);
      },
      {"segment 0", "segment 1", "closing"});
  // A gap within the 1e-6 m tolerance is accepted.
  EXPECT_NO_THROW((void)Path::from_segments(
      {LineSegment{{0, 0}, {1, 0}}, LineSegment{{1, 5e-7}, {2, 0}}}, false));
}

// ---------------------------------------------------------------------------------------------
// Figure-8

TEST(FigureEight, LapLengthMatchesClosedForm) {
  const EightGeometry g(10.0, 22.0);
  const Path path = make_figure_eight();
  EXPECT_TRUE(path.closed());
  ASSERT_EQ(path.segments().size(), 4u);
  EXPECT_NEAR(path.length_m(),
              2.0 * 2.0 * std::sqrt(22.0 * 22.0 - 10.0 * 10.0) +
                  2.0 * 10.0 * (kPi + 2.0 * std::asin(10.0 / 22.0)),
              1e-9);
  EXPECT_NEAR(path.length_m(), 160.09, 0.01);
  EXPECT_NEAR(path.segment_start_s_m(1), g.straight_m, 1e-9);
  EXPECT_NEAR(path.segment_start_s_m(2), g.straight_m + g.circle_m, 1e-9);
  EXPECT_NEAR(path.segment_start_s_m(3), 2.0 * g.straight_m + g.circle_m, 1e-9);

  const EightGeometry small(5.0, 12.0);
  EXPECT_NEAR(make_figure_eight({5.0, 12.0}).length_m(), small.lap_m, 1e-9);
}

TEST(FigureEight, ContinuousPositionAndTangent) {
  const Path path = make_figure_eight();
  const double lap_m = path.length_m();
  for (std::size_t i = 0; i <= path.segments().size(); ++i) {
    const double s_b = i < path.segments().size() ? path.segment_start_s_m(i) : lap_m;
    const PathPoint a = path.at(s_b - 1e-7);
    const PathPoint b = path.at(s_b + 1e-7);
    EXPECT_NEAR(std::hypot(a.x_m - b.x_m, a.y_m - b.y_m), 0.0, 1e-6) << "boundary " << i;
    EXPECT_NEAR(angle_diff(a.tangent_rad, b.tangent_rad), 0.0, 1e-6) << "boundary " << i;
  }
  // Sampled every 1 cm: no jumps in position (chord <= step) or heading (<= step / r).
  PathPoint prev = path.at(0.0);
  for (int k = 1; k <= static_cast<int>(lap_m / 0.01); ++k) {
    const PathPoint p = path.at(0.01 * k);
    ASSERT_LE(std::hypot(p.x_m - prev.x_m, p.y_m - prev.y_m), 0.01 + 1e-9) << "s " << p.s_m;
    ASSERT_LE(std::abs(angle_diff(p.tangent_rad, prev.tangent_rad)), 0.01 / 10.0 + 1e-9);
    prev = p;
  }
}

TEST(FigureEight, CurvatureSignAndRadiusOnEachCircle) {
  const EightGeometry g(10.0, 22.0);
  const Path path = make_figure_eight();
  for (double f = 0.05; f < 1.0; f += 0.1) {
    const PathPoint right = path.at(g.straight_m + f * g.circle_m);
    EXPECT_NEAR(right.curvature_per_m, -0.1, kTol);
    EXPECT_NEAR(std::hypot(right.x_m - 22.0, right.y_m), 10.0, kTol);
    const PathPoint left = path.at(2.0 * g.straight_m + g.circle_m + f * g.circle_m);
    EXPECT_NEAR(left.curvature_per_m, 0.1, kTol);
    EXPECT_NEAR(std::hypot(left.x_m + 22.0, left.y_m), 10.0, kTol);
    EXPECT_EQ(path.at(f * g.straight_m).curvature_per_m, 0.0);
    EXPECT_EQ(path.at(g.straight_m + g.circle_m + f * g.straight_m).curvature_per_m, 0.0);
  }
  // Rightmost point (32, 0): clockwise from polar angle pi/2 + alpha down to 0, heading south.
  const PathPoint east = path.at(g.straight_m + 10.0 * (0.5 * kPi + g.alpha));
  EXPECT_NEAR(east.x_m, 32.0, kTol);
  EXPECT_NEAR(east.y_m, 0.0, kTol);
  EXPECT_NEAR(east.tangent_rad, -0.5 * kPi, kTol);
  // Leftmost point (-32, 0): counter-clockwise from pi/2 - alpha up to pi, heading south too.
  const PathPoint west = path.at(2.0 * g.straight_m + g.circle_m + 10.0 * (0.5 * kPi + g.alpha));
  EXPECT_NEAR(west.x_m, -32.0, kTol);
  EXPECT_NEAR(west.y_m, 0.0, kTol);
  EXPECT_NEAR(west.tangent_rad, -0.5 * kPi, kTol);
}

TEST(FigureEight, StraightsCrossAtTheOrigin) {
  const EightGeometry g(10.0, 22.0);
  const Path path = make_figure_eight();
  const PathPoint start = path.at(0.0);
  EXPECT_NEAR(start.x_m, -22.0 * std::cos(g.alpha) * std::cos(g.alpha), kTol);
  EXPECT_NEAR(start.y_m, -22.0 * std::cos(g.alpha) * std::sin(g.alpha), kTol);
  EXPECT_NEAR(start.tangent_rad, g.alpha, kTol);
  const PathPoint cross1 = path.at(g.line1_origin_s());
  EXPECT_NEAR(cross1.x_m, 0.0, kTol);
  EXPECT_NEAR(cross1.y_m, 0.0, kTol);
  EXPECT_NEAR(cross1.tangent_rad, g.alpha, kTol);
  const PathPoint cross2 = path.at(g.line2_origin_s());
  EXPECT_NEAR(cross2.x_m, 0.0, kTol);
  EXPECT_NEAR(cross2.y_m, 0.0, kTol);
  EXPECT_NEAR(cross2.tangent_rad, kPi - g.alpha, kTol);
}

TEST(FigureEight, MatchesTurtleConstruction) {
  const EightGeometry g(10.0, 22.0);
  const Path turtle = PathBuilder(Pose2{-22.0 * std::cos(g.alpha) * std::cos(g.alpha),
                                        -22.0 * std::cos(g.alpha) * std::sin(g.alpha), g.alpha})
                          .line(g.straight_m)
                          .arc(10.0, -(kPi + 2.0 * g.alpha))
                          .line(g.straight_m)
                          .arc(10.0, kPi + 2.0 * g.alpha)
                          .build(true);
  const Path eight = make_figure_eight();
  EXPECT_NEAR(turtle.length_m(), eight.length_m(), 1e-9);
  for (double s = 0.0; s < eight.length_m(); s += 0.37) {
    const PathPoint a = turtle.at(s);
    const PathPoint b = eight.at(s);
    EXPECT_NEAR(a.x_m, b.x_m, 1e-9);
    EXPECT_NEAR(a.y_m, b.y_m, 1e-9);
    EXPECT_NEAR(angle_diff(a.tangent_rad, b.tangent_rad), 0.0, 1e-9);
    EXPECT_EQ(a.curvature_per_m, b.curvature_per_m);
  }
}

TEST(FigureEight, OptionsValidationNamesTheField) {
  EXPECT_NO_THROW(FigureEightOptions{}.validate());
  expect_invalid([] { FigureEightOptions{0.0, 22.0}.validate(); }, {"radius_m"});
  expect_invalid([] { FigureEightOptions{kNaN, 22.0}.validate(); }, {"radius_m"});
  expect_invalid([] { FigureEightOptions{10.0, 10.0}.validate(); }, {"center_offset_m"});
  expect_invalid([] { FigureEightOptions{10.0, kNaN}.validate(); }, {"center_offset_m"});
  expect_invalid([] { (void)make_figure_eight({10.0, 5.0}); }, {"center_offset_m"});
}

// ---------------------------------------------------------------------------------------------
// Projection

TEST(PathProjection, LineDistanceAndLateralSign) {
  const Path path = Path::from_segments({LineSegment{{0, 0}, {10, 0}}}, false);
  const PathProjection left = path.project(4.0, 2.0);
  EXPECT_NEAR(left.s_m, 4.0, kTol);
  EXPECT_NEAR(left.distance_m, 2.0, kTol);
  EXPECT_NEAR(left.lateral_m, 2.0, kTol);
  EXPECT_NEAR(left.point.x_m, 4.0, kTol);
  const PathProjection right = path.project(4.0, -3.0);
  EXPECT_NEAR(right.distance_m, 3.0, kTol);
  EXPECT_NEAR(right.lateral_m, -3.0, kTol);
  // Beyond the ends of an open path: foot at the end, lateral is the sideways component.
  const PathProjection behind = path.project(-3.0, 4.0);
  EXPECT_NEAR(behind.s_m, 0.0, kTol);
  EXPECT_NEAR(behind.distance_m, 5.0, kTol);
  EXPECT_NEAR(behind.lateral_m, 4.0, kTol);
  const PathProjection beyond = path.project(13.0, -4.0);
  EXPECT_NEAR(beyond.s_m, 10.0, kTol);
  EXPECT_NEAR(beyond.distance_m, 5.0, kTol);
  EXPECT_NEAR(beyond.lateral_m, -4.0, kTol);
}

TEST(PathProjection, LateralSignOnBothCircles) {
  const EightGeometry g(10.0, 22.0);
  const Path path = make_figure_eight();
  // Inside the counter-clockwise left circle: left of the path. Foot at its top (-22, 10).
  const PathProjection inside_left = path.project(-22.0, 5.0);
  EXPECT_NEAR(inside_left.s_m, 2.0 * g.straight_m + g.circle_m + 10.0 * g.alpha, 1e-9);
  EXPECT_NEAR(inside_left.distance_m, 5.0, 1e-9);
  EXPECT_NEAR(inside_left.lateral_m, 5.0, 1e-9);
  EXPECT_NEAR(inside_left.point.y_m, 10.0, 1e-9);
  // Inside the clockwise right circle: right of the path. Foot at its top (22, 10).
  const PathProjection inside_right = path.project(22.0, 5.0);
  EXPECT_NEAR(inside_right.s_m, g.straight_m + 10.0 * g.alpha, 1e-9);
  EXPECT_NEAR(inside_right.distance_m, 5.0, 1e-9);
  EXPECT_NEAR(inside_right.lateral_m, -5.0, 1e-9);
  // Outside the right circle, to the east: left of the (southbound) path.
  const PathProjection outside_right = path.project(34.0, 0.0);
  EXPECT_NEAR(outside_right.lateral_m, 2.0, 1e-9);
  EXPECT_NEAR(outside_right.point.curvature_per_m, -0.1, 1e-12);
}

TEST(PathProjection, CrossingFollowsTheHintedBranch) {
  const EightGeometry g(10.0, 22.0);
  const Path path = make_figure_eight();
  const double s1 = g.line1_origin_s();
  const double s2 = g.line2_origin_s();
  // A point near the crossing goes to the branch the hint is on.
  const PathProjection on1 = path.project_near(0.05, 0.02, s1 - 0.5, 2.0, 6.0);
  EXPECT_NEAR(on1.point.tangent_rad, g.alpha, kTol);
  EXPECT_NEAR(on1.s_m, s1, 0.1);
  const PathProjection on2 = path.project_near(0.05, 0.02, s2 - 0.5, 2.0, 6.0);
  EXPECT_NEAR(on2.point.tangent_rad, kPi - g.alpha, kTol);
  EXPECT_NEAR(on2.s_m, s2, 0.1);

  // The window matters: a point lying on line 2, 0.5 m past the origin, stays on line 1 with a
  // line-1 hint (distance 0.5 sin(2 alpha) from line 1); a lap-wide window finds line 2.
  const double px = -0.5 * std::cos(g.alpha);
  const double py = 0.5 * std::sin(g.alpha);
  const PathProjection windowed = path.project_near(px, py, s1, 2.0, 6.0);
  EXPECT_NEAR(windowed.point.tangent_rad, g.alpha, kTol);
  EXPECT_NEAR(windowed.distance_m, 0.5 * std::sin(2.0 * g.alpha), 1e-9);
  EXPECT_NEAR(windowed.s_m, s1 - 0.5 * std::cos(2.0 * g.alpha), 1e-9);
  const PathProjection wide = path.project_near(px, py, s1, 0.5 * g.lap_m, 0.5 * g.lap_m);
  EXPECT_NEAR(wide.distance_m, 0.0, 1e-9);
  EXPECT_NEAR(wide.s_m, s2 + 0.5, 1e-9);
  const PathProjection global = path.project(px, py);
  EXPECT_NEAR(global.s_m, s2 + 0.5, 1e-9);
}

TEST(PathProjection, WindowRestrictsAndClipsOnOpenPaths) {
  const Path path = Path::from_segments({LineSegment{{0, 0}, {100, 0}}}, false);
  const PathProjection far = path.project_near(50.0, 1.0, 10.0, 2.0, 6.0);
  EXPECT_NEAR(far.s_m, 16.0, kTol);
  EXPECT_NEAR(far.distance_m, std::sqrt(34.0 * 34.0 + 1.0), kTol);
  const PathProjection near = path.project_near(50.0, 1.0, 52.0, 2.0, 6.0);
  EXPECT_NEAR(near.s_m, 50.0, kTol);
  EXPECT_NEAR(near.lateral_m, 1.0, kTol);
  EXPECT_NEAR(path.project_near(50.0, 1.0, -5.0, 2.0, 6.0).s_m, 6.0, kTol);    // hint clamped
  EXPECT_NEAR(path.project_near(50.0, 1.0, 500.0, 2.0, 6.0).s_m, 98.0, kTol);  // hint clamped
  EXPECT_NEAR(path.project_near(50.0, 1.0, kNaN, 2.0, 6.0).s_m, 50.0, kTol);   // -> global
}

TEST(PathProjection, WindowWrapsAroundTheStartOfAClosedPath) {
  const Path path = make_figure_eight();
  const double lap_m = path.length_m();
  const PathPoint late = path.at(lap_m - 1.0);
  const PathProjection back = path.project_near(late.x_m, late.y_m, 0.5, 2.0, 6.0);
  EXPECT_NEAR(back.s_m, lap_m - 1.0, 1e-9);
  EXPECT_NEAR(back.distance_m, 0.0, 1e-9);
  const PathPoint early = path.at(2.0);
  const PathProjection ahead = path.project_near(early.x_m, early.y_m, lap_m - 0.5, 2.0, 6.0);
  EXPECT_NEAR(ahead.s_m, 2.0, 1e-9);
  EXPECT_NEAR(ahead.distance_m, 0.0, 1e-9);
  // Outside the window the foot sits on the window edge.
  EXPECT_NEAR(path.project_near(late.x_m, late.y_m, 10.0, 2.0, 6.0).s_m, 8.0, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Polylines

TEST(PathPolyline, ValidationNamesThePointIndex) {
  using V = Eigen::Vector2d;
  expect_invalid([] { (void)Path::from_polyline({V(0, 0)}, false); }, {"at least 2", "got 1"});
  expect_invalid([] { (void)Path::from_polyline({}, false); }, {"at least 2", "got 0"});
  expect_invalid(
      [] {
        (void)Path::from_polyline({V(0, 0), V(1, 0), V(2, 0), V(kNaN, 1), V(4, 0)}, false);
      },
      {"point 3", "not finite"});
  expect_invalid(
      [] {
        (void)Path::from_polyline({V(0, 0), V(1, 0), V(1, 0), V(2, 0)}, false);
      },
      {"point 2", "point 1"});
  expect_invalid(
      [] {
        (void)Path::from_polyline({V(0, 0), V(1, 0), V(1.005, 0)}, false, 0.01);
      },
      {"point 2"});
  expect_invalid([] { (void)Path::from_polyline({V(0, 0), V(1, 0)}, true); }, {"at least 3"});
  expect_invalid(
      [] {
        (void)Path::from_polyline({V(0, 0), V(1, 0)}, false, 0.0);
      },
      {"min_spacing_m"});
}

TEST(PathPolyline, PiecewiseLinearWithInterpolatedMengerCurvature) {
  using V = Eigen::Vector2d;
  const Path path = Path::from_polyline({V(0, 0), V(2, 0), V(4, 0), V(4, 2)}, false);
  ASSERT_EQ(path.segments().size(), 3u);
  EXPECT_NEAR(path.length_m(), 6.0, kTol);
  // Vertex 2: a = (2,0), b = (4,0), c = (4,2): 2 * cross(b-a, c-a) / (|ab||bc||ca|) = 1/sqrt(2).
  const double k2 = 1.0 / std::sqrt(2.0);
  EXPECT_NEAR(path.at(1.0).curvature_per_m, 0.0, kTol);  // vertices 0 (copied) and 1 are 0
  EXPECT_NEAR(path.at(3.0).curvature_per_m, 0.5 * k2, kTol);
  EXPECT_NEAR(path.at(4.0).curvature_per_m, k2, kTol);
  EXPECT_NEAR(path.at(6.0).curvature_per_m, k2, kTol);  // end vertex copies its neighbour
  const PathPoint p = path.at(5.0);
  EXPECT_NEAR(p.x_m, 4.0, kTol);
  EXPECT_NEAR(p.y_m, 1.0, kTol);
  EXPECT_NEAR(p.tangent_rad, 0.5 * kPi, kTol);
  EXPECT_NEAR(path.at(3.0).tangent_rad, 0.0, kTol);
}

std::vector<Eigen::Vector2d> circle_points(double radius_m, int count, bool clockwise) {
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < count; ++i) {
    const double angle = (clockwise ? -1.0 : 1.0) * 2.0 * kPi * i / count;
    points.emplace_back(radius_m * std::cos(angle), radius_m * std::sin(angle));
  }
  return points;
}

TEST(PathPolyline, MengerCurvatureOfACircleIsOneOverRadius) {
  const Path ccw = Path::from_polyline(circle_points(10.0, 72, false), true);
  const Path cw = Path::from_polyline(circle_points(10.0, 72, true), true);
  ASSERT_EQ(ccw.segments().size(), 72u);
  for (double s = 0.0; s < ccw.length_m(); s += 0.7) {
    EXPECT_NEAR(ccw.at(s).curvature_per_m, 0.1, 1e-9) << "s " << s;
    EXPECT_NEAR(cw.at(s).curvature_per_m, -0.1, 1e-9) << "s " << s;
  }
  // Chord length 2 r sin(pi / 72) per segment.
  EXPECT_NEAR(ccw.length_m(), 72.0 * 2.0 * 10.0 * std::sin(kPi / 72.0), 1e-9);
  // Open half circle: end vertices copy their neighbours.
  std::vector<Eigen::Vector2d> half;
  for (int i = 0; i <= 36; ++i)
    half.emplace_back(10.0 * std::cos(kPi * i / 36), 10.0 * std::sin(kPi * i / 36));
  const Path open = Path::from_polyline(half, false);
  EXPECT_NEAR(open.at(0.0).curvature_per_m, 0.1, 1e-9);
  EXPECT_NEAR(open.at(open.length_m()).curvature_per_m, 0.1, 1e-9);
}

TEST(PathPolyline, ClosedRingMayRepeatItsFirstPoint) {
  using V = Eigen::Vector2d;
  const Path ring = Path::from_polyline({V(0, 0), V(2, 0), V(2, 2), V(0, 2), V(0, 0)}, true);
  EXPECT_EQ(ring.segments().size(), 4u);
  EXPECT_NEAR(ring.length_m(), 8.0, kTol);
  EXPECT_NEAR(ring.at(7.0).x_m, 0.0, kTol);
  EXPECT_NEAR(ring.at(7.0).y_m, 1.0, kTol);
  EXPECT_NEAR(ring.at(7.0).tangent_rad, -0.5 * kPi, kTol);
}

TEST(PathPolyline, LargePolylineWindowedProjectionMatchesGlobal) {
  // 10^4 points on a circle of radius 100 m (6.3 cm spacing).
  const Path path = Path::from_polyline(circle_points(100.0, 10000, false), true);
  double hint_m = 0.0;
  for (double s = 0.0; s < 2.0 * path.length_m(); s += 0.5) {
    const PathPoint on = path.at(s);
    const double x = on.x_m * 1.003;  // 0.3 m outside: right of the counter-clockwise path
    const double y = on.y_m * 1.003;
    const PathProjection near = path.project_near(x, y, hint_m, 2.0, 6.0);
    ASSERT_NEAR(near.s_m, path.wrap_s(s), 1e-3) << "s " << s;
    ASSERT_NEAR(near.lateral_m, -0.3, 1e-3);
    hint_m = near.s_m;
  }
  const PathProjection global = path.project(0.0, 101.0);
  EXPECT_NEAR(global.s_m, 0.25 * path.length_m(), 1e-6);
  EXPECT_NEAR(global.distance_m, 1.0, 1e-3);
}

}  // namespace
}  // namespace hitch::control

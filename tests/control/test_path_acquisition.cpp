// Acquiring a path: the heading-aware projection (Path::project_heading_aware), the straight
// continuation past an open path's ends (Path::at_extended), and the reference tracker's first
// projection after a reset, which uses the first.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include "hitch/control/path/figure_eight.hpp"
#include "hitch/control/path/horizon_reference.hpp"
#include "hitch/control/path/path.hpp"

namespace hitch::control {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Two passes 3 m apart joined by a half circle: east along y = 0 from x = 0 to 40, then west
/// along y = 3 back to x = 0 (open).
Path two_passes() {
  return PathBuilder(Pose2{0.0, 0.0, 0.0}).line(40.0).arc(1.5, kPi).line(40.0).build(false);
}

/// A field pattern: 4 passes of 40 m, 3 m apart, joined by bulb turns of radius 4 m (turn away
/// by alpha, round by pi + 2 alpha, turn back in by alpha; cos alpha = (d + 2 r) / (4 r)).
Path field_pattern() {
  const double r = 4.0;
  const double alpha = std::acos((3.0 + 2.0 * r) / (4.0 * r));
  PathBuilder b(Pose2{0.0, 0.0, 0.0});
  double side = 1.0;  // the next pass is to the left (+) of the present heading
  for (int pass = 0; pass < 4; ++pass) {
    b.line(40.0);
    if (pass == 3) break;
    b.arc(r, -side * alpha).arc(r, side * (kPi + 2.0 * alpha)).arc(r, -side * alpha);
    side = -side;
  }
  return b.build(false);
}

/// Brute force: the nearest of the points every 1 cm whose tangent is within 90 deg of yaw.
double brute_distance(const Path& path, double x, double y, double yaw, bool& found) {
  double best = std::numeric_limits<double>::infinity();
  found = false;
  for (double s = 0.0; s <= path.length_m(); s += 0.01) {
    const PathPoint p = path.at(s);
    if (std::cos(p.tangent_rad - yaw) < 0.0) continue;
    found = true;
    best = std::min(best, std::hypot(p.x_m - x, p.y_m - y));
  }
  return best;
}

TEST(PathHeadingAware, NextToTwoPassesProjectsOntoTheOneDrivenAlong) {
  const Path path = two_passes();
  // 2 m north of the first pass, 1 m south of the second: the nearest point is on the second.
  EXPECT_GT(path.project(10.0, 2.0).s_m, 40.0);
  const auto east = path.project_heading_aware(10.0, 2.0, 0.1);
  ASSERT_TRUE(east.has_value());
  EXPECT_NEAR(east->s_m, 10.0, 1e-9);
  EXPECT_NEAR(east->distance_m, 2.0, 1e-9);
  EXPECT_NEAR(east->lateral_m, 2.0, 1e-9) << "left of the first pass";
  const auto west = path.project_heading_aware(10.0, 2.0, kPi - 0.1);
  ASSERT_TRUE(west.has_value());
  EXPECT_NEAR(west->s_m, 40.0 + 1.5 * kPi + 30.0, 1e-9);
  EXPECT_NEAR(west->distance_m, 1.0, 1e-9);
}

TEST(PathHeadingAware, NothingFacesTheHeadingOrNoHeading) {
  const Path line = Path::from_segments({LineSegment{{0.0, 0.0}, {100.0, 0.0}}}, false);
  EXPECT_FALSE(line.project_heading_aware(5.0, 0.0, kPi).has_value()) << "driving backwards";
  EXPECT_FALSE(line.project_heading_aware(5.0, 0.0, kNaN).has_value());
  EXPECT_FALSE(line.project_heading_aware(kNaN, 0.0, 0.0).has_value());
  // Exactly perpendicular still faces it (cos = 0): the boundary is admissible.
  EXPECT_TRUE(line.project_heading_aware(5.0, 1.0, 0.5 * kPi).has_value());
}

TEST(PathHeadingAware, OnACircleOnlyTheHalfFacingTheHeadingCounts) {
  // Counter-clockwise circle of radius 5 about the origin, starting at the bottom heading east.
  ArcSegment arc;
  arc.radius_m = 5.0;
  arc.start_angle_rad = -0.5 * kPi;
  arc.sweep_rad = 2.0 * kPi;
  const Path circle = Path::from_segments({arc}, true);
  // From (6, 0), heading north: the nearest point (5, 0) itself, whose tangent is north.
  const auto north = circle.project_heading_aware(6.0, 0.0, 0.5 * kPi);
  ASSERT_TRUE(north.has_value());
  EXPECT_NEAR(north->point.x_m, 5.0, 1e-9);
  EXPECT_NEAR(north->distance_m, 1.0, 1e-9);
  // Heading south: only the left half faces south; its nearest points are its two ends (0, -5)
  // and (0, 5), both at 90 deg; the tie goes to the lowest arc length, the start.
  const auto south = circle.project_heading_aware(6.0, 0.0, -0.5 * kPi);
  ASSERT_TRUE(south.has_value());
  EXPECT_NEAR(south->s_m, 0.0, 1e-9);
  EXPECT_NEAR(south->distance_m, std::sqrt(61.0), 1e-9);
  // Heading south-west from (-6, 0): the nearest point (-5, 0) has tangent south: admissible.
  const auto west = circle.project_heading_aware(-6.0, 0.0, -0.75 * kPi);
  ASSERT_TRUE(west.has_value());
  EXPECT_NEAR(west->point.x_m, -5.0, 1e-9);
  EXPECT_NEAR(west->s_m, 7.5 * kPi, 1e-9);
}

TEST(PathHeadingAware, AtTheFigureEightCrossingEachHeadingTakesItsOwnBranch) {
  const Path path = make_figure_eight();
  const double alpha = std::asin(10.0 / 22.0);
  const double straight_m = 2.0 * std::sqrt(22.0 * 22.0 - 10.0 * 10.0);
  const double circle_m = 10.0 * (kPi + 2.0 * alpha);
  for (const double x : {-0.02, 0.0, 0.03}) {
    const auto one = path.project_heading_aware(x, 0.01, alpha + 0.2);
    ASSERT_TRUE(one.has_value());
    EXPECT_NEAR(one->point.tangent_rad, alpha, 1e-9) << x;
    EXPECT_NEAR(one->s_m, 0.5 * straight_m, 0.1);
    const auto two = path.project_heading_aware(x, 0.01, kPi - alpha - 0.2);
    ASSERT_TRUE(two.has_value());
    EXPECT_NEAR(two->point.tangent_rad, kPi - alpha, 1e-9) << x;
    EXPECT_NEAR(two->s_m, 1.5 * straight_m + circle_m, 0.1);
  }
}

TEST(PathHeadingAware, MatchesABruteForceSearchOnArcsAndLines) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> heading(-kPi, kPi);
  for (const Path& path : {make_figure_eight(), field_pattern()}) {
    std::uniform_real_distribution<double> along(0.0, path.length_m());
    std::normal_distribution<double> offset(0.0, 3.0);
    for (int i = 0; i < 60; ++i) {
      const PathPoint near = path.at(along(rng));
      const double x = near.x_m + offset(rng);
      const double y = near.y_m + offset(rng);
      const double yaw = heading(rng);
      bool found = false;
      const double brute = brute_distance(path, x, y, yaw, found);
      const auto p = path.project_heading_aware(x, y, yaw);
      ASSERT_EQ(p.has_value(), found) << i;
      if (!found) continue;
      EXPECT_GE(std::cos(p->point.tangent_rad - yaw), -1e-9) << "faces the heading, " << i;
      EXPECT_LE(p->distance_m, brute + 1e-9) << i;
      EXPECT_GE(p->distance_m, brute - 0.01) << "no nearer admissible point is missed, " << i;
    }
  }
}

TEST(PathAtExtended, OpenEndsContinueStraightClosedPathsWrap) {
  const Path hook = PathBuilder(Pose2{0.0, 0.0, 0.0}).line(10.0).arc(5.0, 0.5 * kPi).build(false);
  const double length_m = hook.length_m();
  const PathPoint end = hook.at(length_m);
  EXPECT_NEAR(end.x_m, 15.0, 1e-9);
  EXPECT_NEAR(end.y_m, 5.0, 1e-9);
  const PathPoint past = hook.at_extended(length_m + 2.0);
  EXPECT_NEAR(past.x_m, 15.0, 1e-9);
  EXPECT_NEAR(past.y_m, 7.0, 1e-9);
  EXPECT_NEAR(past.tangent_rad, 0.5 * kPi, 1e-9);
  EXPECT_EQ(past.curvature_per_m, 0.0);
  EXPECT_EQ(past.s_m, length_m + 2.0);
  const PathPoint before = hook.at_extended(-3.0);
  EXPECT_NEAR(before.x_m, -3.0, 1e-9);
  EXPECT_NEAR(before.y_m, 0.0, 1e-9);
  EXPECT_EQ(before.s_m, -3.0);
  for (const double s : {0.0, 4.0, 12.0, length_m}) {  // inside: exactly at()
    EXPECT_EQ(hook.at_extended(s).x_m, hook.at(s).x_m);
    EXPECT_EQ(hook.at_extended(s).curvature_per_m, hook.at(s).curvature_per_m);
  }
  EXPECT_EQ(hook.at_extended(kNaN).x_m, hook.at(0.0).x_m);
  const Path eight = make_figure_eight();
  EXPECT_EQ(eight.at_extended(eight.length_m() + 3.0).x_m, eight.at(3.0).x_m);
}

TEST(BodyReferenceTracker, AcquiresThePassItDrivesAlongAndRunsOnPastTheEnd) {
  const auto path = std::make_shared<const Path>(two_passes());
  BodyReferenceTracker tracker(path, HorizonReferenceOptions{});
  HorizonReference ref(30);
  tracker.update(10.0, 2.0, 0.05, ref);  // nearer to the second pass, heading east
  EXPECT_NEAR(ref.projection.s_m, 10.0, 1e-9);
  EXPECT_NEAR(ref.pose(0, 0), 10.0, 1e-9);
  EXPECT_NEAR(ref.pose(1, 0), 0.0, 1e-9);
  tracker.reset();
  tracker.update(10.0, 2.0, kPi, ref);  // the same place heading west: the second pass
  EXPECT_NEAR(ref.pose(1, 0), 3.0, 1e-9);
  EXPECT_NEAR(ref.pose(2, 0), kPi, 1e-9);
  // Facing away from a straight path: the nearest point (the heading error is then obvious).
  const auto line = std::make_shared<const Path>(
      Path::from_segments({LineSegment{{0.0, 0.0}, {100.0, 0.0}}}, false));
  BodyReferenceTracker backwards(line, HorizonReferenceOptions{});
  backwards.update(98.5, 0.2, kPi, ref);
  EXPECT_NEAR(ref.projection.s_m, 98.5, 1e-9);
  // Past the end the points run on along x at v Ts = 0.1 m, none piles up on the end point.
  for (int k = 0; k <= 30; ++k) {
    EXPECT_NEAR(ref.pose(0, k), 98.5 + 0.1 * k, 1e-9) << k;
    EXPECT_NEAR(ref.pose(1, k), 0.0, 1e-12);
    EXPECT_EQ(ref.curvature_per_m(k), 0.0);
  }
}

}  // namespace
}  // namespace hitch::control

// The headland pattern: passes where they should be, tangent turns of the given radius, the
// closed-form length, the three kinds of turn and the refused options.

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <variant>

#include "hitch/control/path/headland_pattern.hpp"

namespace hitch::control {
namespace {

/// The unit tangent at the start (at_end false) or end of a segment.
Eigen::Vector2d tangent(const PathSegment& segment, bool at_end) {
  if (const auto* line = std::get_if<LineSegment>(&segment)) {
    return (line->end_m - line->start_m).normalized();
  }
  const auto& arc = std::get<ArcSegment>(segment);
  const double a = arc.start_angle_rad + (at_end ? arc.sweep_rad : 0.0);
  const double sign = arc.sweep_rad > 0.0 ? 1.0 : -1.0;
  return sign * Eigen::Vector2d(-std::sin(a), std::cos(a));
}

Eigen::Vector2d point(const PathSegment& segment, bool at_end) {
  if (const auto* line = std::get_if<LineSegment>(&segment)) {
    return at_end ? line->end_m : line->start_m;
  }
  const auto& arc = std::get<ArcSegment>(segment);
  const double a = arc.start_angle_rad + (at_end ? arc.sweep_rad : 0.0);
  return arc.center_m + arc.radius_m * Eigen::Vector2d(std::cos(a), std::sin(a));
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

/// The passes of a pattern: the lines that are as long as a pass (a flat turn's line is not).
std::vector<LineSegment> passes_of(const Path& path, double pass_length_m) {
  std::vector<LineSegment> passes;
  for (const PathSegment& segment : path.segments()) {
    const auto* line = std::get_if<LineSegment>(&segment);
    if (line != nullptr && std::abs((line->end_m - line->start_m).norm() - pass_length_m) < 1e-9) {
      passes.push_back(*line);
    }
  }
  return passes;
}

/// Checks every property the header promises for `o`.
void expect_pattern(const HeadlandPatternOptions& o) {
  SCOPED_TRACE("passes " + std::to_string(o.passes) + ", w " + std::to_string(o.pass_spacing_m) +
               ", r " + std::to_string(o.turn_radius_m));
  const Path path = make_headland_pattern(o);
  EXPECT_FALSE(path.closed());
  const auto& segments = path.segments();
  // Tangent and continuous everywhere.
  for (std::size_t i = 0; i + 1 < segments.size(); ++i) {
    EXPECT_LT((point(segments[i], true) - point(segments[i + 1], false)).norm(), 1e-9) << i;
    const Eigen::Vector2d a = tangent(segments[i], true);
    const Eigen::Vector2d b = tangent(segments[i + 1], false);
    EXPECT_LT(std::abs(std::atan2(cross(a, b), a.dot(b))), 1e-9) << "joint " << i;
  }
  // Every arc has the turn radius.
  for (const PathSegment& segment : segments) {
    if (const auto* arc = std::get_if<ArcSegment>(&segment)) {
      EXPECT_DOUBLE_EQ(arc->radius_m, o.turn_radius_m);
    }
  }
  for (double s = 0.0; s < path.length_m(); s += 0.37) {
    const double k = std::abs(path.at(s).curvature_per_m);
    EXPECT_TRUE(k == 0.0 || std::abs(k - 1.0 / o.turn_radius_m) < 1e-12) << "s " << s;
  }
  // The passes: parallel, alternating, each pass_spacing_m from the previous on the chosen side.
  const std::vector<LineSegment> passes = passes_of(path, o.pass_length_m);
  ASSERT_EQ(passes.size(), o.passes);
  const Eigen::Vector2d u(std::cos(o.start.yaw_rad), std::sin(o.start.yaw_rad));
  const Eigen::Vector2d left(-u.y(), u.x());
  const Eigen::Vector2d n = o.side == PatternSide::kLeft ? left : Eigen::Vector2d(-left);
  EXPECT_LT((passes[0].start_m - Eigen::Vector2d(o.start.x_m, o.start.y_m)).norm(), 1e-12);
  for (std::size_t k = 0; k < passes.size(); ++k) {
    const Eigen::Vector2d d = passes[k].end_m - passes[k].start_m;
    EXPECT_NEAR(d.norm(), o.pass_length_m, 1e-9);
    EXPECT_LT((d.normalized() - (k % 2 == 0 ? u : Eigen::Vector2d(-u))).norm(), 1e-12) << k;
    if (k == 0) continue;
    // The offset of this pass from the previous one, across and along the passes.
    const Eigen::Vector2d offset = passes[k].start_m - passes[k - 1].end_m;
    EXPECT_NEAR(offset.dot(n), o.pass_spacing_m, 1e-9) << "pass " << k;
    EXPECT_NEAR(offset.dot(u), 0.0, 1e-9) << "pass " << k;
  }
  const double turns = static_cast<double>(o.passes - 1);
  EXPECT_NEAR(path.length_m(),
              static_cast<double>(o.passes) * o.pass_length_m + turns * o.turn_length_m(), 1e-9);
}

TEST(HeadlandPattern, DefaultIsEightPassesWithBulbTurns) {
  const HeadlandPatternOptions o;
  expect_pattern(o);
  const Path path = make_headland_pattern(o);
  // 8 passes and 7 bulb turns of 3 arcs.
  ASSERT_EQ(path.segments().size(), 8u + 7u * 3u);
  const double beta = std::acos(11.0 / 16.0);  // cos(beta) = (w + 2 r) / (4 r)
  EXPECT_NEAR(o.turn_length_m(), 4.0 * (kPi + 4.0 * beta), 1e-12);
  EXPECT_NEAR(path.length_m(), 320.0 + 7.0 * 4.0 * (kPi + 4.0 * beta), 1e-9);
  // Turn 0: away from the next pass (right, clockwise), round by 180 deg + 2 beta, back.
  const auto& a1 = std::get<ArcSegment>(path.segments()[1]);
  const auto& a2 = std::get<ArcSegment>(path.segments()[2]);
  const auto& a3 = std::get<ArcSegment>(path.segments()[3]);
  EXPECT_NEAR(a1.sweep_rad, -beta, 1e-12);
  EXPECT_NEAR(a2.sweep_rad, kPi + 2.0 * beta, 1e-12);
  EXPECT_NEAR(a3.sweep_rad, -beta, 1e-12);
  EXPECT_LT((a1.center_m - Eigen::Vector2d(40.0, -4.0)).norm(), 1e-12);
  EXPECT_LT((a2.center_m - Eigen::Vector2d(40.0 + 8.0 * std::sin(beta), 1.5)).norm(), 1e-12);
  EXPECT_LT((a3.center_m - Eigen::Vector2d(40.0, 7.0)).norm(), 1e-12);
  // The second pass runs west 3 m north of the first; the last ends at the west end, 21 m north.
  const auto& pass1 = std::get<LineSegment>(path.segments()[4]);
  EXPECT_LT((pass1.start_m - Eigen::Vector2d(40.0, 3.0)).norm(), 1e-12);
  EXPECT_LT((pass1.end_m - Eigen::Vector2d(0.0, 3.0)).norm(), 1e-12);
  const auto end = path.at(path.length_m());
  EXPECT_NEAR(end.x_m, 0.0, 1e-9);
  EXPECT_NEAR(end.y_m, 21.0, 1e-9);
  EXPECT_NEAR(std::abs(end.tangent_rad), kPi, 1e-9);  // heading west
}

TEST(HeadlandPattern, RightSideAnyHeadingAndOtherSpacings) {
  HeadlandPatternOptions o;
  o.side = PatternSide::kRight;
  o.start = Pose2{12.5, -7.0, 0.7};
  o.passes = 5;
  expect_pattern(o);

  HeadlandPatternOptions u_turn;  // w = 2 r: one half circle per turn
  u_turn.pass_spacing_m = 8.0;
  expect_pattern(u_turn);
  EXPECT_EQ(make_headland_pattern(u_turn).segments().size(), 8u + 7u);
  EXPECT_NEAR(u_turn.turn_length_m(), 4.0 * kPi, 1e-12);

  HeadlandPatternOptions flat;  // w > 2 r: quarter circle, straight, quarter circle
  flat.pass_spacing_m = 12.0;
  flat.side = PatternSide::kRight;
  expect_pattern(flat);
  EXPECT_EQ(make_headland_pattern(flat).segments().size(), 8u + 7u * 3u);
  EXPECT_NEAR(flat.turn_length_m(), 4.0 * kPi + 4.0, 1e-12);

  HeadlandPatternOptions one;  // a single pass is a line
  one.passes = 1;
  expect_pattern(one);
  EXPECT_EQ(make_headland_pattern(one).segments().size(), 1u);

  HeadlandPatternOptions tight;  // narrow passes, wide turns: a deep bulb
  tight.pass_spacing_m = 0.5;
  tight.turn_radius_m = 6.0;
  tight.passes = 3;
  expect_pattern(tight);
}

void expect_refused(const HeadlandPatternOptions& o, const std::string& field) {
  try {
    (void)make_headland_pattern(o);
    ADD_FAILURE() << "accepted; expected a complaint about " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("HeadlandPatternOptions." + field), std::string::npos)
        << e.what();
  }
}

TEST(HeadlandPattern, InvalidOptionsAreRefusedNamingTheField) {
  HeadlandPatternOptions o;
  o.passes = 0;
  expect_refused(o, "passes");
  o = {};
  o.pass_length_m = 0.01;
  expect_refused(o, "pass_length_m");
  o = {};
  o.pass_spacing_m = -3.0;
  expect_refused(o, "pass_spacing_m");
  o = {};
  o.turn_radius_m = std::nan("");
  expect_refused(o, "turn_radius_m");
  o = {};
  o.start.yaw_rad = INFINITY;
  expect_refused(o, "start");
  // Just below and just above 2 r, the turn would have pieces shorter than 5 cm.
  o = {};
  o.pass_spacing_m = 8.0 - 1e-4;
  expect_refused(o, "pass_spacing_m");
  o.pass_spacing_m = 8.0 + 0.01;
  expect_refused(o, "pass_spacing_m");
  o.pass_spacing_m = 8.0 + 0.06;
  EXPECT_NO_THROW((void)make_headland_pattern(o));
}

}  // namespace
}  // namespace hitch::control

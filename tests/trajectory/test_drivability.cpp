// The vertex rule (docs/trajectories.md, "Vertices"): the same verdict and the same curvature for
// the same geometry in every point format, whatever the rounding of the coordinates; corners
// judged by what rounding them takes; sampled arcs by their radius.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "hitch/control/path/headland_pattern.hpp"
#include "hitch/trajectory/export.hpp"
#include "hitch/trajectory/import.hpp"
#include "trajectory_test_support.hpp"

namespace hitch::trajectory {
namespace {

using testing::all_uploads;
using testing::dump;
using testing::import_as;
using testing::Upload;
using testing::upload_name;

constexpr double kTolerance_m = ImportOptions{}.shape_tolerance_m;
constexpr double kMinRadius_m = 1.0 / kTractorMaxCurvaturePerM;

/// The documented radius of a vertex turning by theta between legs cut to l:
/// l / (2 tan(theta / 2)) + min(tau, (l / 2) tan(theta / 4)).
double rule_radius_m(double theta_rad, double leg_m) {
  const double t = std::abs(theta_rad);
  return leg_m / (2.0 * std::tan(t / 2.0)) +
         std::min(kTolerance_m, leg_m / 2.0 * std::tan(t / 4.0));
}

/// The leg at which a turn of theta needs exactly the tractor's least radius (the radius grows
/// with the leg).
double critical_leg_m(double theta_rad) {
  double lo = 1e-6;
  double hi = 1e3;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (rule_radius_m(theta_rad, mid) < kMinRadius_m ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// 8 passes of 40 m, 3 m apart, joined by 90 deg corners: (0,0), (40,0), (40,3), (0,3), ...
std::vector<Eigen::Vector2d> corner_pattern() {
  std::vector<Eigen::Vector2d> points;
  for (int k = 0; k < 8; ++k) {
    const double y = 3.0 * k;
    const bool east = k % 2 == 0;
    points.emplace_back(east ? 0.0 : 40.0, y);
    points.emplace_back(east ? 40.0 : 0.0, y);
  }
  return points;
}

/// A corner at the origin: a leg of back_m along +x into it, one of ahead_m at theta out of it,
/// each with a point every `step_m` (0: the ends only).
std::vector<Eigen::Vector2d> corner(double theta_rad, double back_m, double ahead_m,
                                    double step_m = 0.0) {
  std::vector<Eigen::Vector2d> points;
  const auto leg = [&](const Eigen::Vector2d& from, const Eigen::Vector2d& to, double length_m) {
    const int pieces = step_m > 0.0 ? std::max(1, static_cast<int>(length_m / step_m)) : 1;
    for (int i = 0; i < pieces; ++i) points.push_back(from + (to - from) * i / double(pieces));
  };
  const Eigen::Vector2d out(std::cos(theta_rad), std::sin(theta_rad));
  // Offset from the field origin so that WGS84 rounding is not aligned with the corner.
  const Eigen::Vector2d o(13.37, 21.71);
  leg(o + Eigen::Vector2d(-back_m, 0.0), o, back_m);
  leg(o, o + ahead_m * out, ahead_m);
  points.push_back(o + ahead_m * out);
  return points;
}

/// Points every ~spacing_m along: 10 m east, a left turn of `sweep_rad` on a circle of radius_m,
/// 10 m straight on.
std::vector<Eigen::Vector2d> sampled_turn(double radius_m, double sweep_rad, double spacing_m) {
  const control::Path path = control::PathBuilder(control::Pose2{5.0, -3.0, 0.3})
                                 .line(10.0)
                                 .arc(radius_m, sweep_rad)
                                 .line(10.0)
                                 .build(false);
  return sample_path(path, spacing_m);
}

/// The curvature in a curvature_too_high message ("(curvature 0.645 1/m exceeds").
double curvature_in(const std::string& message) {
  const auto at = message.find("(curvature ");
  return at == std::string::npos ? -1.0 : std::stod(message.substr(at + 11));
}

TEST(TrajectoryDrivability, CornerOnlyPatternIsRefusedInEveryFormat) {
  const std::vector<Eigen::Vector2d> points = corner_pattern();
  // Each corner turns 90 deg between a 40 m pass and a 3 m link: l = 3 m.
  const double expected = 1.0 / rule_radius_m(control::kPi / 2.0, 3.0);
  ASSERT_GT(expected, kTractorMaxCurvaturePerM);
  for (const Upload upload : all_uploads()) {
    SCOPED_TRACE(upload_name(upload));
    const ImportResult r = import_as(points, false, upload);
    ASSERT_FALSE(r.ok());
    ASSERT_EQ(r.problems.size(), 14u) << dump(r);  // every interior point is a corner
    std::set<std::size_t> indices;
    for (const Problem& p : r.problems) {
      EXPECT_EQ(p.code, "curvature_too_high") << p.message;
      // Rounding to 1e-7 deg moves each end of the 3 m leg by up to 6 mm: 0.4 %.
      EXPECT_NEAR(curvature_in(p.message), expected, 0.004 * expected) << p.message;
      indices.insert(*p.index);
    }
    EXPECT_EQ(indices.size(), 14u);
    EXPECT_EQ(*indices.begin(), 1u);
    EXPECT_EQ(*indices.rbegin(), 14u);
    const std::string& m = r.problems.front().message;
    for (const char* fragment : {"turns 90.0 deg", "between legs of at least 20.00 m and ",
                                 "rounding it within half of the shorter leg needs a radius of "
                                 "1.55 m, less than 2.00 m"}) {
      EXPECT_NE(m.find(fragment), std::string::npos) << m;
    }
  }
}

TEST(TrajectoryDrivability, SampledHeadlandPatternIsAcceptedInEveryFormat) {
  const control::Path pattern = control::make_headland_pattern({});
  const ImportResult segments =
      import_trajectory(export_segments_json(pattern, "p"), Format::kJsonSegments, {});
  ASSERT_TRUE(segments.ok()) << dump(segments);
  EXPECT_DOUBLE_EQ(segments.trajectory->max_abs_curvature_per_m, 0.25);
  for (const double spacing_m : {0.3, 0.5}) {
    const std::vector<Eigen::Vector2d> points = sample_path(pattern, spacing_m);
    for (const Upload upload : all_uploads()) {
      SCOPED_TRACE(std::string(upload_name(upload)) + ", arcs sampled every " +
                   std::to_string(spacing_m) + " m");
      const ImportResult r = import_as(points, false, upload);
      ASSERT_TRUE(r.ok()) << dump(r);
      EXPECT_FALSE(r.trajectory->closed);
      // Near the arcs' 1/r whatever the format: within 8 % where the coordinates are rounded
      // (docs/trajectories.md: 3 m end arcs of the bulbs do not fix a curvature better at
      // 1e-7 deg), within 0.5 % where they are not.
      const bool rounded = upload != Upload::kJsonField && upload != Upload::kGeoJsonDouble;
      EXPECT_NEAR(r.trajectory->max_abs_curvature_per_m, 0.25, rounded ? 0.02 : 0.00125);
      EXPECT_NEAR(r.trajectory->length_m, pattern.length_m(), 0.002 * pattern.length_m());
    }
  }
}

TEST(TrajectoryDrivability, CornersJustDrivableAndJustNot) {
  // (Turns of 45 deg and more: no circle follows such a corner within tau, so R = R_round.)
  for (const double theta_deg : {45.0, 60.0, 90.0, 135.0, -90.0}) {
    const double theta = control::deg_to_rad(theta_deg);
    const double l = critical_leg_m(theta);
    SCOPED_TRACE("turn " + std::to_string(theta_deg) + " deg, critical leg " + std::to_string(l));
    for (const double step_m : {0.0, 0.1}) {  // the legs as one edge, or sampled every 0.1 m
      SCOPED_TRACE("points every " + std::to_string(step_m) + " m along the legs");
      // Just drivable: legs 1 % longer; the other leg longer still (the shorter one counts).
      const ImportResult ok =
          import_as(corner(theta, 1.01 * l, 3.0 * l, step_m), false, Upload::kJsonField);
      ASSERT_TRUE(ok.ok()) << dump(ok);
      EXPECT_NEAR(ok.trajectory->max_abs_curvature_per_m, 1.0 / rule_radius_m(theta, 1.01 * l),
                  1e-9);
      // Just not: 1 % shorter.
      const ImportResult not_ok =
          import_as(corner(theta, 3.0 * l, 0.99 * l, step_m), false, Upload::kJsonField);
      ASSERT_FALSE(not_ok.ok());
      ASSERT_EQ(not_ok.problems.size(), 1u) << dump(not_ok);
      EXPECT_EQ(not_ok.problems[0].code, "curvature_too_high");
      EXPECT_NEAR(curvature_in(not_ok.problems[0].message), 1.0 / rule_radius_m(theta, 0.99 * l),
                  1e-3);
      EXPECT_NE(not_ok.problems[0].message.find(theta_deg > 0 ? "left" : "right"),
                std::string::npos);
    }
  }
  // A gentle corner sampled along its legs may be followed within tau by the circle fitted to
  // its points, which is then what the vehicle must drive: never more than R_round, which is
  // all that its three points alone can show.
  const double gentle = control::deg_to_rad(20.0);
  const double l = 0.99 * critical_leg_m(gentle);
  const ImportResult sparse = import_as(corner(gentle, l, l), false, Upload::kJsonField);
  const ImportResult dense = import_as(corner(gentle, l, l, 0.05), false, Upload::kJsonField);
  ASSERT_FALSE(sparse.ok());
  EXPECT_NEAR(curvature_in(sparse.problems.at(0).message), 1.0 / rule_radius_m(gentle, l), 1e-3);
  ASSERT_TRUE(dense.ok()) << dump(dense);
  EXPECT_LT(dense.trajectory->max_abs_curvature_per_m, 1.0 / rule_radius_m(gentle, l));
  // A reversal has no rounding within its legs: R = tau.
  const ImportResult back = import_as({{0, 0}, {10, 0}, {0, 0.001}}, false, Upload::kJsonField);
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.problems[0].message.find("hairpin"), std::string::npos) << dump(back);
  EXPECT_NEAR(curvature_in(back.problems[0].message), 1.0 / kTolerance_m, 0.5);
}

TEST(TrajectoryDrivability, SampledArcsMeasureTheirRadius) {
  for (const double radius_m : {2.1, 4.0, 10.0}) {
    for (const double spacing_m : {0.1, 0.3, 0.5, 1.0}) {
      SCOPED_TRACE("r " + std::to_string(radius_m) + " every " + std::to_string(spacing_m));
      const ImportResult r =
          import_as(sampled_turn(radius_m, 2.5, spacing_m), false, Upload::kJsonField);
      ASSERT_TRUE(r.ok()) << dump(r);
      // Exact for points on a circle, a little more where the line meets the arc.
      EXPECT_NEAR(r.trajectory->max_abs_curvature_per_m, 1.0 / radius_m, 0.005 / radius_m);
    }
  }
  // Unevenly sampled (0.2 m and 0.5 m alternately): still the radius.
  std::vector<Eigen::Vector2d> uneven;
  double a = 0.0;
  for (int i = 0; a < 3.0; ++i) {
    uneven.emplace_back(3.0 * std::cos(a), 3.0 * std::sin(a));
    a += (i % 2 == 0 ? 0.2 : 0.5) / 3.0;
  }
  const ImportResult r = import_as(uneven, false, Upload::kJsonField);
  ASSERT_TRUE(r.ok()) << dump(r);
  EXPECT_NEAR(r.trajectory->max_abs_curvature_per_m, 1.0 / 3.0, 1e-3);
  // Around the tractor's least radius the verdict is the one of the same arc as a segment.
  const ImportResult wide =
      import_as(sampled_turn(1.01 * kMinRadius_m, 2.0, 0.25), false, Upload::kJsonField);
  EXPECT_TRUE(wide.ok()) << dump(wide);
  const ImportResult tight =
      import_as(sampled_turn(0.99 * kMinRadius_m, 2.0, 0.25), false, Upload::kJsonField);
  EXPECT_FALSE(tight.ok());
}

TEST(TrajectoryDrivability, AFourMetreTurnRoundedToTheFormatsResolutionIsNoSpike) {
  // Sampled every 0.3 to 0.5 m, written to 1e-7 deg (up to 5.6 mm of rounding north) after a
  // random shift of up to half a unit of the last digit: the max curvature stays near 1/4.
  std::mt19937 random(12345);
  double worst = 0.0;
  double lowest = 1.0;
  double highest = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    for (const double spacing_m : {0.3, 0.4, 0.5}) {
      for (const Upload upload : {Upload::kCsvWgs84, Upload::kGeoJson, Upload::kCsvFieldMm}) {
        const ImportResult r = import_as(sampled_turn(4.0, 3.0, spacing_m), false, upload, &random);
        ASSERT_TRUE(r.ok()) << upload_name(upload) << " " << spacing_m << "\n" << dump(r);
        const double k = r.trajectory->max_abs_curvature_per_m;
        worst = std::max(worst, std::abs(k - 0.25));
        lowest = std::min(lowest, k);
        highest = std::max(highest, k);
      }
    }
  }
  EXPECT_LT(worst, 0.0075) << "3 % of the arc's curvature";
  std::printf("4 m turn, 180 roundings: max curvature %.4f..%.4f 1/m\n", lowest, highest);
}

TEST(TrajectoryDrivability, RoundingDoesNotFlipTheVerdict) {
  std::mt19937 random(2024);
  const control::Path pattern = control::make_headland_pattern({});
  const std::vector<Eigen::Vector2d> sampled = sample_path(pattern, 0.5);
  double lowest = 1.0;
  double highest = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    for (const Upload upload : all_uploads()) {
      SCOPED_TRACE(std::string(upload_name(upload)) + ", trial " + std::to_string(trial));
      EXPECT_FALSE(import_as(corner_pattern(), false, upload, &random).ok());
      const ImportResult r = import_as(sampled, false, upload, &random);
      ASSERT_TRUE(r.ok()) << dump(r);
      EXPECT_NEAR(r.trajectory->max_abs_curvature_per_m, 0.25, 0.02);
      lowest = std::min(lowest, r.trajectory->max_abs_curvature_per_m);
      highest = std::max(highest, r.trajectory->max_abs_curvature_per_m);
      for (const double theta_deg : {30.0, 90.0, 135.0}) {
        const double theta = control::deg_to_rad(theta_deg);
        const double l = critical_leg_m(theta);
        EXPECT_TRUE(import_as(corner(theta, 1.05 * l, 1.05 * l), false, upload, &random).ok())
            << theta_deg;
        EXPECT_FALSE(import_as(corner(theta, 0.95 * l, 0.95 * l), false, upload, &random).ok())
            << theta_deg;
      }
    }
  }
  std::printf("headland pattern, 60 uploads: max curvature %.4f..%.4f 1/m\n", lowest, highest);
}

TEST(TrajectoryDrivability, StraightLegsCountHoweverDenselySampled) {
  // The same 90 deg corner between 10 m and 5 m legs, as three points and every 0.25 m: both
  // accepted, with the same curvature (the 5 m leg decides).
  const double theta = control::kPi / 2.0;
  const ImportResult sparse = import_as(corner(theta, 10.0, 5.0), false, Upload::kJsonField);
  const ImportResult dense = import_as(corner(theta, 10.0, 5.0, 0.25), false, Upload::kJsonField);
  ASSERT_TRUE(sparse.ok()) << dump(sparse);
  ASSERT_TRUE(dense.ok()) << dump(dense);
  EXPECT_NEAR(sparse.trajectory->max_abs_curvature_per_m, 1.0 / rule_radius_m(theta, 5.0), 1e-12);
  EXPECT_NEAR(dense.trajectory->max_abs_curvature_per_m, sparse.trajectory->max_abs_curvature_per_m,
              1e-9);
  // Legs count up to 20 m: a 150 deg turn between 30 m legs is judged on 20 m.
  const double wide = control::deg_to_rad(150.0);
  const ImportResult capped = import_as(corner(wide, 30.0, 30.0), false, Upload::kJsonField);
  ASSERT_TRUE(capped.ok()) << dump(capped);
  EXPECT_NEAR(capped.trajectory->max_abs_curvature_per_m, 1.0 / rule_radius_m(wide, 20.0), 1e-9);
}

TEST(TrajectoryDrivability, ToleranceZeroJudgesEachVertexByItsOwnEdges) {
  ImportOptions options;
  options.shape_tolerance_m = 0.0;
  const double theta = control::kPi / 2.0;
  const ImportResult r =
      import_as(corner(theta, 10.0, 5.0), false, Upload::kJsonField, nullptr, options);
  ASSERT_TRUE(r.ok()) << dump(r);
  EXPECT_NEAR(r.trajectory->max_abs_curvature_per_m, 2.0 * std::tan(theta / 2.0) / 5.0, 1e-12);
  options.shape_tolerance_m = 0.6;
  EXPECT_EQ(import_trajectory("{\"points\": [[0, 0], [1, 0]]}", Format::kJsonPoints, options)
                .problems.at(0)
                .code,
            "bad_options");
}

TEST(TrajectoryDrivability, SegmentJointsFollowTheSameRule) {
  // A 10 deg kink between two 0.2 m lines, allowed by max_joint_angle_deg = 15, needs a radius
  // of 0.2 / (2 tan(5 deg)) + min(tau, ...) = 1.15 m: refused as curvature_too_high.
  ImportOptions options;
  options.max_joint_angle_deg = 15.0;
  const double a = control::deg_to_rad(10.0);
  const std::string body = R"({"segments": [{"type": "line", "start": [0, 0], "end": [0.2, 0]},
      {"type": "line", "start": [0.2, 0], "end": [)" +
                           testing::num(0.2 + 0.2 * std::cos(a)) + ", " +
                           testing::num(0.2 * std::sin(a)) + "]}]}";
  const ImportResult r = import_trajectory(body, Format::kJsonSegments, options);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.problems[0].code, "curvature_too_high") << dump(r);
  EXPECT_EQ(r.problems[0].index, 1u);
  EXPECT_NE(r.problems[0].message.find("the joint of segment 0 (line) and segment 1 (line)"),
            std::string::npos)
      << dump(r);
  EXPECT_NEAR(curvature_in(r.problems[0].message), 1.0 / rule_radius_m(a, 0.2), 1e-3);
  // The same kink between 20 m lines is fine.
  const std::string long_body = R"({"segments": [{"type": "line", "start": [0, 0], "end": [20, 0]},
      {"type": "line", "start": [20, 0], "end": [)" +
                                testing::num(20 + 20 * std::cos(a)) + ", " +
                                testing::num(20 * std::sin(a)) + "]}]}";
  const ImportResult fine = import_trajectory(long_body, Format::kJsonSegments, options);
  ASSERT_TRUE(fine.ok()) << dump(fine);
  EXPECT_NEAR(fine.trajectory->max_abs_curvature_per_m, 1.0 / rule_radius_m(a, 20.0), 1e-9);
  // The corner pattern as segments is a chain of kinks.
  std::string corners = R"({"segments": [)";
  const auto points = corner_pattern();
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    corners += std::string(i > 0 ? "," : "") + R"({"type": "line", "start": [)" +
               testing::num(points[i].x()) + "," + testing::num(points[i].y()) + R"(], "end": [)" +
               testing::num(points[i + 1].x()) + "," + testing::num(points[i + 1].y()) + "]}";
  }
  const ImportResult kinks = import_trajectory(corners + "]}", Format::kJsonSegments, {});
  ASSERT_EQ(kinks.problems.size(), 14u) << dump(kinks);
  for (const Problem& p : kinks.problems) EXPECT_EQ(p.code, "kink");
}

}  // namespace
}  // namespace hitch::trajectory

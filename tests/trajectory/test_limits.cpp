// Size limits: 10^6 points are refused in linear time, without building them; the largest
// accepted uploads go through.

#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "hitch/trajectory/import.hpp"
#include "trajectory_test_support.hpp"

namespace hitch::trajectory {
namespace {

using testing::dump;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// 10^6 points along the x axis, 0.1 m apart, as JSON points.
std::string million_points_json() {
  std::string body = R"({"name": "huge", "points": [)";
  body.reserve(16000000);
  for (int i = 0; i < 1000000; ++i) {
    if (i > 0) body += ',';
    body += '[';
    body += std::to_string(i / 10);
    body += '.';
    body += std::to_string(i % 10);
    body += ",0]";
  }
  return body + "]}";
}

TEST(TrajectoryLimits, AMillionJsonPointsAreRefusedQuickly) {
  const std::string body = million_points_json();
  const auto start = std::chrono::steady_clock::now();
  const ImportResult result = import_trajectory(body, Format::kJsonPoints, {});
  const double elapsed_s = seconds_since(start);
  ASSERT_EQ(result.problems.size(), 1u) << dump(result);
  EXPECT_EQ(result.problems[0].code, "too_many_points");
  EXPECT_NE(result.problems[0].message.find("1000000 points; the limit is 100000"),
            std::string::npos)
      << result.problems[0].message;
  EXPECT_LT(elapsed_s, 2.0) << "linear in the body size, " << body.size() << " bytes";
}

TEST(TrajectoryLimits, AMillionGeoJsonAndCsvPointsAreRefusedQuickly) {
  std::string geojson = R"({"type": "LineString", "coordinates": [)";
  std::string csv = "lon_deg,lat_deg\n";
  for (int i = 0; i < 1000000; ++i) {
    const std::string lon = "8.0" + std::to_string(100000 + i);
    geojson += (i > 0 ? ",[" : "[") + lon + ",52.282]";
    csv += lon + ",52.282\n";
  }
  geojson += "]}";
  auto start = std::chrono::steady_clock::now();
  const ImportResult g = import_trajectory(geojson, Format::kGeoJson, {});
  EXPECT_LT(seconds_since(start), 2.0);
  ASSERT_FALSE(g.problems.empty());
  EXPECT_EQ(g.problems[0].code, "too_many_points") << dump(g);
  start = std::chrono::steady_clock::now();
  const ImportResult c = import_trajectory(csv, Format::kCsv, {});
  EXPECT_LT(seconds_since(start), 2.0);
  const Problem* too_many = testing::find_problem(c, "too_many_points");
  ASSERT_NE(too_many, nullptr) << dump(c);
  EXPECT_NE(too_many->message.find("1000000 points"), std::string::npos);
}

TEST(TrajectoryLimits, TooManySegments) {
  std::string body = R"({"segments": [)";
  for (int i = 0; i < 10001; ++i) {
    body += (i > 0 ? "," : "") + std::string(R"({"type": "line", "start": [)") + std::to_string(i) +
            R"(, 0], "end": [)" + std::to_string(i + 1) + ", 0]}";
  }
  body += "]}";
  const ImportResult result = import_trajectory(body, Format::kJsonSegments, {});
  ASSERT_EQ(result.problems.size(), 1u) << dump(result);
  EXPECT_EQ(result.problems[0].code, "too_many_segments");
  EXPECT_NE(result.problems[0].message.find("10001 segments"), std::string::npos);
}

TEST(TrajectoryLimits, TruncatedBodyPastTheLimitStillSaysTooMany) {
  std::string body = million_points_json();
  body.resize(body.size() / 2);
  const ImportResult result = import_trajectory(body, Format::kJsonPoints, {});
  ASSERT_EQ(result.problems.size(), 1u) << dump(result);
  EXPECT_EQ(result.problems[0].code, "too_many_points");
  EXPECT_NE(result.problems[0].message.find("at least"), std::string::npos);
}

TEST(TrajectoryLimits, TheLargestAcceptedUploadIsImportedInLinearTime) {
  // max_points points on a 20 m circle (0.00126 m apart: below the default spacing, so lowered).
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 100000; ++i) {
    const double a = 2.0 * control::kPi * i / 100000.0;
    points.emplace_back(20.0 * std::cos(a), 20.0 * std::sin(a));
  }
  const std::string body = testing::points_json(points, true);
  ImportOptions options;
  options.min_spacing_m = 0.001;
  const auto start = std::chrono::steady_clock::now();
  const ImportResult result = import_trajectory(body, Format::kJsonPoints, options);
  const double elapsed_s = seconds_since(start);
  ASSERT_TRUE(result.ok()) << dump(result);
  EXPECT_EQ(result.trajectory->element_count, 100000u);
  EXPECT_NEAR(result.trajectory->max_abs_curvature_per_m, 0.05, 1e-6);
  EXPECT_NEAR(result.trajectory->length_m, 2.0 * control::kPi * 20.0, 1e-4);
  EXPECT_EQ(result.trajectory->preview_m.size(), kMaxPreviewPoints);
  // Points this dense make every vertex look at 128 points either way (the vertex rule's
  // bound): about 1 s. Quadratic work would take minutes.
  EXPECT_LT(elapsed_s, 5.0);
}

TEST(TrajectoryLimits, ManyBadPointsAreReportedWorstFirstAndCounted) {
  // A zig-zag: every interior vertex turns sharply; the tightest ones come first.
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i < 1000; ++i) points.emplace_back(i * 1.0, (i % 2) * (i < 500 ? 0.5 : 0.8));
  const ImportResult result =
      import_trajectory(testing::points_json(points, false), Format::kJsonPoints, {});
  ASSERT_EQ(result.problems.size(), kMaxProblems) << dump(result);
  EXPECT_EQ(result.omitted_problems, 998 - kMaxProblems);
  for (const Problem& p : result.problems) {
    EXPECT_EQ(p.code, "curvature_too_high");
    EXPECT_GE(*p.index, 500u) << "the 0.8 m zig-zags curve harder than the 0.5 m ones";
  }
}

}  // namespace
}  // namespace hitch::trajectory

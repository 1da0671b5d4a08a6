// The bad-input battery: each upload is rejected with the expected code, and the problem names
// the point, segment or line.

#include <gtest/gtest.h>

#include <string>

#include "hitch/trajectory/import.hpp"
#include "trajectory_test_support.hpp"

namespace hitch::trajectory {
namespace {

using testing::dump;

/// Imports `body` and expects its first problem to have `code`, `index` (if given) and a
/// message containing every one of `fragments`.
void expect_rejected(std::string_view body, Format format, const std::string& code,
                     std::optional<std::size_t> index,
                     std::initializer_list<std::string_view> fragments = {},
                     const ImportOptions& options = {}) {
  const ImportResult result = import_trajectory(body, format, options);
  ASSERT_FALSE(result.ok()) << body.substr(0, 200);
  ASSERT_FALSE(result.problems.empty());
  const Problem& p = result.problems.front();
  EXPECT_EQ(p.code, code) << dump(result);
  EXPECT_EQ(p.index, index) << dump(result);
  for (const auto fragment : fragments) {
    EXPECT_NE(p.message.find(fragment), std::string::npos)
        << "'" << fragment << "' not in: " << p.message;
  }
}

TEST(TrajectoryRejections, MalformedAndTruncatedJson) {
  expect_rejected(R"({"points": [[0, 0] [1, 1]]})", Format::kJsonPoints, "bad_json", 1,
                  {"line 1, column 20", "points[1]"});
  expect_rejected("{\"points\": [[0, 0],\n [1, 1],\n [2,", Format::kJsonPoints, "bad_json", 2,
                  {"line 3", "points[2]", "unexpected end of input"});
  expect_rejected("", Format::kJsonSegments, "bad_json", std::nullopt, {"empty"});
  expect_rejected(R"({"points": []} trailing)", Format::kJsonPoints, "bad_json", std::nullopt);
  expect_rejected(R"({"points": [[0, 0], [1, 1]], "points": [[5, 5]]})", Format::kJsonPoints,
                  "bad_json", std::nullopt, {"duplicate key \"points\""});
  expect_rejected("{\"name\": \"\xff\", \"points\": []}", Format::kJsonPoints, "bad_json",
                  std::nullopt, {"UTF-8"});
  expect_rejected(R"([[0, 0], [1, 1]])", Format::kJsonPoints, "bad_value", std::nullopt,
                  {"an array of 2; expected an object"});
  const ImportResult utf8 =
      import_trajectory("{\"name\": \"\xff\", \"points\": []}", Format::kJsonPoints, {});
  ASSERT_FALSE(utf8.problems.empty());
  EXPECT_EQ(utf8.problems[0].message.find('\xff'), std::string::npos)
      << "messages stay valid UTF-8 (they quote the body)";
  const ImportResult truncated =
      import_trajectory("{\"points\": [[0, 0],\n [1, 1],\n [2,", Format::kJsonPoints, {});
  EXPECT_EQ(truncated.problems.size(), 1u) << "parsing stops at the syntax error";
  EXPECT_EQ(truncated.problems.front().line, 3u);
}

TEST(TrajectoryRejections, DeepNestingIsRefusedQuickly) {
  const std::string brackets(100000, '[');
  expect_rejected(brackets, Format::kJsonPoints, "bad_json", std::nullopt,
                  {"nested deeper than 32"});
  expect_rejected(R"({"points": )" + brackets, Format::kJsonPoints, "bad_json", 0,
                  {"nested deeper than 32"});
  std::string objects;
  for (int i = 0; i < 100000; ++i) objects += "{\"a\":";
  expect_rejected(objects, Format::kGeoJson, "bad_json", std::nullopt, {"nested deeper"});
}

TEST(TrajectoryRejections, NonFiniteNumbers) {
  expect_rejected(R"({"points": [[0, 0], [NaN, 1]]})", Format::kJsonPoints, "bad_json", 1,
                  {"NaN or Infinity", "points[1][0]"});
  expect_rejected(R"({"points": [[0, 0], [1, -Infinity]]})", Format::kJsonPoints, "bad_json", 1,
                  {"NaN or Infinity"});
  expect_rejected(R"({"points": [[0, 0], [1, 1], [1e400, 2]]})", Format::kJsonPoints, "not_finite",
                  2, {"1e400", "points[2][0]"});
  expect_rejected(R"({"segments": [{"type": "arc", "center": [0, 0], "radius": -1e999,
                  "start_angle_deg": 0, "sweep_deg": 90}]})",
                  Format::kJsonSegments, "not_finite", 0, {"segments[0].radius"});
  expect_rejected("x_m,y_m\n0,0\nnan,1\n", Format::kCsv, "not_finite", 1, {"line 3"});
  expect_rejected("x_m,y_m\n0,0\n1,1e400\n", Format::kCsv, "not_finite", 1, {"range"});
  expect_rejected("lon_deg,lat_deg\n8.023,52.282\ninf,52.282\n", Format::kCsv, "not_finite", 1);
}

TEST(TrajectoryRejections, NumbersAsStringsAndWrongTypes) {
  expect_rejected(R"({"points": [[0, 0], ["12.5", 3]]})", Format::kJsonPoints, "bad_value", 1,
                  {"point 1[0]", "numbers must not be quoted"});
  expect_rejected(R"({"points": [[0, 0], [1]]})", Format::kJsonPoints, "bad_value", 1,
                  {"an array of 1"});
  expect_rejected(R"({"points": [[0, 0], {"x": 1, "y": 2}]})", Format::kJsonPoints, "bad_value", 1,
                  {"an object"});
  expect_rejected(R"({"points": {"0": [0, 0]}})", Format::kJsonPoints, "bad_value", std::nullopt,
                  {"\"points\" is an object"});
  expect_rejected(R"({"closed": "yes", "points": [[0, 0], [1, 1]]})", Format::kJsonPoints,
                  "bad_value", std::nullopt, {"closed", "true or false"});
  expect_rejected(R"({"name": 7, "points": [[0, 0], [1, 1]]})", Format::kJsonPoints, "bad_value",
                  std::nullopt, {"name is a number"});
  expect_rejected(R"({"segments": [{"type": "line", "start": [0, 0], "end": "10,0"}]})",
                  Format::kJsonSegments, "bad_value", 0, {"segment 0 (line).end"});
  expect_rejected(R"({"segments": [{"type": "spline", "knots": []}]})", Format::kJsonSegments,
                  "bad_value", 0, {"\"spline\""});
  expect_rejected(R"({"segments": [{"type": "arc", "center": [0, 0], "radius": 5,
                  "sweep_deg": 90}]})",
                  Format::kJsonSegments, "missing_field", 0, {"start_angle_deg"});
  expect_rejected(R"({"segments": [{"type": "arc", "center": [0, 0], "radius": 0,
                  "start_angle_deg": 0, "sweep_deg": 90}]})",
                  Format::kJsonSegments, "bad_value", 0, {"radius"});
  expect_rejected(R"({"points": [[0, 0], [1, 1]], "colsed": true})", Format::kJsonPoints,
                  "unknown_field", std::nullopt, {"\"colsed\""});
  expect_rejected(R"({"name": "x", "closed": false})", Format::kJsonPoints, "missing_field",
                  std::nullopt, {"\"points\""});
  expect_rejected(R"({"frame": "utm", "points": [[0, 0], [1, 1]]})", Format::kJsonPoints,
                  "bad_value", std::nullopt, {"\"utm\""});
}

TEST(TrajectoryRejections, SpacingAndDuplicates) {
  expect_rejected(R"({"points": [[0, 0], [1, 0], [1, 0], [2, 0]]})", Format::kJsonPoints,
                  "too_close", 2, {"point 2 (x 1.00, y 0.00) repeats point 1"});
  expect_rejected(R"({"points": [[0, 0], [1, 0], [1.01, 0], [2, 0]]})", Format::kJsonPoints,
                  "too_close", 2, {"0.010 m from point 1", "0.050 m"});
  expect_rejected(R"({"segments": [{"type": "line", "start": [0, 0], "end": [0.01, 0]}]})",
                  Format::kJsonSegments, "too_close", 0, {"0.010 m long"});
  // Near the limit, messages show enough digits to tell the numbers apart.
  expect_rejected(R"({"points": [[0, 0], [1, 0], [1.0499999, 0], [2, 0]]})", Format::kJsonPoints,
                  "too_close", 2, {"0.0499999 m from point 1", "at least 0.0500000 m"});
  expect_rejected(R"({"segments": [{"type": "arc", "center": [0, 0], "radius": 1.999,
                  "start_angle_deg": 0, "sweep_deg": 90}]})",
                  Format::kJsonSegments, "curvature_too_high", 0, {"radius 1.9990 m < 1.9994 m"});
}

TEST(TrajectoryRejections, CurvatureBeyondTheTractorsSteering) {
  expect_rejected(R"({"segments": [{"type": "line", "start": [0, -1.5], "end": [10, -1.5]},
        {"type": "arc", "center": [10, 0], "radius": 1.5, "start_angle_deg": -90,
         "sweep_deg": 180}]})",
                  Format::kJsonSegments, "curvature_too_high", 1,
                  {"segment 1 (arc)", "curvature 0.667 1/m exceeds 0.500 1/m",
                   "radius 1.50 m < 2.00 m", "the tractor steers at most 35 deg at 1.4 m"});
  // A sharp corner of a polyline: 90 deg at (10, 0) between legs of 10 m and 3 m, each sampled
  // every 0.5 m. Rounded within half of the 3 m leg: radius 1.5 m + 0.05 m (shape_tolerance_m).
  std::vector<Eigen::Vector2d> corner;
  for (int i = 0; i <= 20; ++i) corner.emplace_back(0.5 * i, 0.0);
  for (int i = 1; i <= 6; ++i) corner.emplace_back(10.0, 0.5 * i);
  const std::string body = testing::points_json(corner, false);
  expect_rejected(body, Format::kJsonPoints, "curvature_too_high", 20,
                  {"point 20 (x 10.00, y 0.00): turns 90.0 deg left between legs of 10.00 m and "
                   "3.00 m; rounding it within half of the shorter leg needs a radius of 1.55 m, "
                   "less than 2.00 m (curvature 0.645 1/m exceeds 0.500 1/m; the tractor steers "
                   "at most 35 deg at 1.4 m wheelbase)"});
  // The same corner with 5 m legs can be rounded with a radius of 2.55 m.
  for (int i = 7; i <= 10; ++i) corner.emplace_back(10.0, 0.5 * i);
  const ImportResult rounded =
      import_trajectory(testing::points_json(corner, false), Format::kJsonPoints, {});
  ASSERT_TRUE(rounded.ok()) << dump(rounded);
  EXPECT_NEAR(rounded.trajectory->max_abs_curvature_per_m, 1.0 / 2.55, 1e-9);
  // A hairpin: only a circle of about tau could turn back within its legs.
  expect_rejected(R"({"points": [[0, 0], [5, 0], [2.5, 0.3], [0, 0.6]]})", Format::kJsonPoints,
                  "curvature_too_high", 1, {"turns 173.2 deg left (it turns back: a hairpin"});
  // A loop checks its wrap-around vertices: point 0 is a corner of this 3 m square.
  std::vector<Eigen::Vector2d> square_points;
  for (int i = 0; i < 6; ++i) square_points.emplace_back(0.5 * i, 0.0);
  for (int i = 0; i < 6; ++i) square_points.emplace_back(3.0, 0.5 * i);
  for (int i = 0; i < 6; ++i) square_points.emplace_back(3.0 - 0.5 * i, 3.0);
  for (int i = 0; i < 6; ++i) square_points.emplace_back(0.0, 3.0 - 0.5 * i);
  const std::string loop = testing::points_json(square_points, true);
  const ImportResult square = import_trajectory(loop, Format::kJsonPoints, {});
  ASSERT_EQ(square.problems.size(), 4u) << dump(square);
  EXPECT_NE(testing::find_problem(square, "curvature_too_high"), nullptr);
  bool corner_zero = false;
  for (const Problem& p : square.problems) corner_zero |= p.index == 0u;
  EXPECT_TRUE(corner_zero) << dump(square);
  // Worst offenders first.
  const ImportResult two = import_trajectory(R"({"segments": [
        {"type": "arc", "center": [0, 0], "radius": 1.8, "start_angle_deg": 0, "sweep_deg": 90},
        {"type": "arc", "center": [0, 0.3], "radius": 1.5, "start_angle_deg": 90,
         "sweep_deg": 90}]})",
                                             Format::kJsonSegments, {});
  ASSERT_EQ(two.problems.size(), 2u) << dump(two);
  EXPECT_EQ(two.problems[0].index, 1u);
  EXPECT_EQ(two.problems[1].index, 0u);
}

TEST(TrajectoryRejections, DiscontinuousAndKinkedSegments) {
  expect_rejected(R"({"segments": [{"type": "line", "start": [0, 0], "end": [10, 0]},
                                  {"type": "line", "start": [10.25, 0], "end": [20, 0]}]})",
                  Format::kJsonSegments, "discontinuous", 1,
                  {"segment 1 (line) starts at (x 10.250, y 0.000), 0.25 m from the end of "
                   "segment 0 (line)"});
  expect_rejected(R"({"closed": true, "segments": [
                     {"type": "line", "start": [0, 0], "end": [10, 0]},
                     {"type": "arc", "center": [10, 5], "radius": 5, "start_angle_deg": -90,
                      "sweep_deg": 180},
                     {"type": "line", "start": [10, 10], "end": [0, 10]}]})",
                  Format::kJsonSegments, "discontinuous", 0, {"closing the loop"});
  expect_rejected(R"({"segments": [{"type": "line", "start": [0, 0], "end": [10, 0]},
                                  {"type": "line", "start": [10, 0], "end": [10, 10]}]})",
                  Format::kJsonSegments, "kink", 1, {"90.00 deg"});
}

TEST(TrajectoryRejections, OutOfTheField) {
  expect_rejected(R"({"points": [[0, 0], [10, 0], [100000, 0]]})", Format::kJsonPoints,
                  "out_of_field", 2, {"point 2 (x 100000.00, y 0.00) is 100.0 km", "5000 m"});
  // 0.9 deg of latitude north of the origin: 100 km.
  expect_rejected(R"({"type": "LineString", "coordinates": [[8.023, 52.282], [8.023, 53.182]]})",
                  Format::kGeoJson, "out_of_field", 1, {"lat 53.1820000", "km"});
  expect_rejected(R"({"segments": [{"type": "arc", "center": [4990, 0], "radius": 20,
                  "start_angle_deg": -90, "sweep_deg": 180}]})",
                  Format::kJsonSegments, "out_of_field", 0, {"(x 5010.000, y 0.000)"});
  expect_rejected(R"({"points": [[0, 0], [1e300, 1]]})", Format::kJsonPoints, "bad_value", 1,
                  {"max_coordinate_abs_m"});
  expect_rejected(R"({"type": "LineString", "coordinates": [[8.023, 52.282], [52.282, 95]]})",
                  Format::kGeoJson, "bad_value", 1, {"-90..90"});
}

TEST(TrajectoryRejections, TooFewPointsAndSegments) {
  expect_rejected(R"({"points": []})", Format::kJsonPoints, "too_few_points", std::nullopt,
                  {"has 0"});
  expect_rejected(R"({"points": [[1, 2]]})", Format::kJsonPoints, "too_few_points", std::nullopt,
                  {"at least 2", "has 1"});
  expect_rejected(R"({"closed": true, "points": [[0, 0], [5, 0], [0, 0]]})", Format::kJsonPoints,
                  "too_few_points", std::nullopt, {"at least 3"});
  expect_rejected(R"({"segments": []})", Format::kJsonSegments, "too_few_segments", std::nullopt);
  expect_rejected("x_m,y_m\n# nothing\n", Format::kCsv, "too_few_points", std::nullopt);
  expect_rejected(R"({"type": "LineString", "coordinates": []})", Format::kGeoJson,
                  "too_few_points", std::nullopt);
}

TEST(TrajectoryRejections, UnsupportedGeoJson) {
  expect_rejected(R"({"type": "Feature", "properties": null, "geometry": {"type": "Polygon",
                  "coordinates": [[[8.02, 52.28], [8.03, 52.28], [8.03, 52.29], [8.02, 52.28]]]}})",
                  Format::kGeoJson, "unsupported_geometry", std::nullopt,
                  {"Polygon", "only a LineString"});
  expect_rejected(R"({"type": "FeatureCollection", "features": []})", Format::kGeoJson,
                  "unsupported_geometry", std::nullopt, {"0 features"});
  expect_rejected(R"({"type": "Feature", "geometry": null})", Format::kGeoJson,
                  "unsupported_geometry", std::nullopt);
  expect_rejected(R"({"type": "LineString", "coordinates": [[8.02, 52.28], [8.03, 52.28]],
                  "crs": {"type": "name", "properties": {"name": "EPSG:25832"}}})",
                  Format::kGeoJson, "unsupported_geometry", std::nullopt, {"crs"});
  expect_rejected(R"({"type": "Topology"})", Format::kGeoJson, "bad_value", std::nullopt);
}

TEST(TrajectoryRejections, CsvBadLineAndMissingColumn) {
  std::string csv = "# header comment\nx_m,y_m\n";
  for (int line = 3; line <= 50; ++line) {
    csv += line == 37 ? "12.0,abc\n" : std::to_string(line) + ".0,0\n";
  }
  const ImportResult bad = import_trajectory(csv, Format::kCsv, {});
  ASSERT_EQ(bad.problems.size(), 1u) << dump(bad);
  EXPECT_EQ(bad.problems[0].code, "bad_csv");
  EXPECT_EQ(bad.problems[0].line, 37u);
  EXPECT_EQ(bad.problems[0].index, 34u);
  EXPECT_NE(bad.problems[0].message.find("line 37: point 34: y_m \"abc\" is not a number"),
            std::string::npos)
      << bad.problems[0].message;

  const ImportResult missing = import_trajectory("x_m,y_m\n0,0\n1\n2,0\n3,\n", Format::kCsv, {});
  ASSERT_EQ(missing.problems.size(), 2u) << dump(missing);
  EXPECT_EQ(missing.problems[0].line, 3u);
  EXPECT_NE(missing.problems[0].message.find("1 field; the header has 2"), std::string::npos);
  EXPECT_EQ(missing.problems[1].line, 5u);
  EXPECT_NE(missing.problems[1].message.find("is empty"), std::string::npos);

  expect_rejected("0,0\n1,1\n", Format::kCsv, "bad_csv", std::nullopt, {"header"});
  expect_rejected("x_m;y_m\n0;0\n", Format::kCsv, "bad_csv", std::nullopt, {"commas"});
  expect_rejected("x_m,y_m,lon_deg,lat_deg\n", Format::kCsv, "bad_csv", std::nullopt, {"not both"});
}

TEST(TrajectoryRejections, ManyProblemsAreCappedAndCounted) {
  std::string csv = "x_m,y_m\n";
  for (int i = 0; i < 100; ++i) csv += "x,0\n";
  const ImportResult result = import_trajectory(csv, Format::kCsv, {});
  EXPECT_EQ(result.problems.size(), kMaxProblems);
  EXPECT_EQ(result.omitted_problems, 100 - kMaxProblems);
  EXPECT_EQ(result.problems.back().line, 21u);
}

TEST(TrajectoryRejections, BadOptionsAndBadHints) {
  ImportOptions options;
  options.max_extent_m = -1.0;
  expect_rejected(R"({"points": [[0, 0], [1, 1]]})", Format::kJsonPoints, "bad_options",
                  std::nullopt, {"max_extent_m"}, options);
  const ImportResult hint = import_trajectory("x_m,y_m\n0,0\n1,0\n", Format::kCsv, {}, "bad\nname");
  ASSERT_FALSE(hint.ok());
  EXPECT_EQ(hint.problems.front().code, "bad_value");
  EXPECT_NE(hint.problems.front().message.find("control character"), std::string::npos);
}

}  // namespace
}  // namespace hitch::trajectory

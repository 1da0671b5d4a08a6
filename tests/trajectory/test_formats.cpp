// Every upload format, round trips of the default figure-8, hints, previews and detect_format.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "hitch/control/path/figure_eight.hpp"
#include "hitch/trajectory/import.hpp"
#include "hitch/vio/geodesy.hpp"
#include "trajectory_test_support.hpp"

namespace hitch::trajectory {
namespace {

using testing::dump;
using testing::figure_eight_points;
using testing::num;
using testing::points_json;

/// GeoJSON coordinates of field points converted to WGS84 (with an altitude), the ring closed
/// by repeating the first position if repeat_first.
std::string geojson_coordinates(const std::vector<Eigen::Vector2d>& points, bool repeat_first) {
  const vio::FieldFrame frame(vio::kDefaultFieldOrigin);
  std::string coordinates = "[";
  const std::size_t n = points.size() + (repeat_first ? 1 : 0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = points[i % points.size()];
    const auto geo = frame.to_geodetic(vio::EastNorth{p.x(), p.y()});
    if (i > 0) coordinates += ",";
    coordinates += '[';
    coordinates += num(geo->longitude_deg);
    coordinates += ',';
    coordinates += num(geo->latitude_deg);
    coordinates += ",60.0]";
  }
  return coordinates + "]";
}

std::string geojson_feature(const std::vector<Eigen::Vector2d>& points, bool repeat_first) {
  return R"({"type": "Feature", "properties": {"name": "eight"}, "geometry": )"
         R"({"type": "LineString", "coordinates": )" +
         geojson_coordinates(points, repeat_first) + "}}";
}

TEST(TrajectoryFormats, FigureEightSegmentsRoundTripToTheSamePath) {
  const control::Path original = control::make_figure_eight();
  const std::string body = export_segments_json(original, "figure-8");
  const ImportResult result = import_trajectory(body, Format::kJsonSegments, ImportOptions{});
  ASSERT_TRUE(result.ok()) << dump(result);
  const Trajectory& t = *result.trajectory;
  EXPECT_EQ(t.name, "figure-8");
  EXPECT_TRUE(t.closed);
  EXPECT_EQ(t.source_format, Format::kJsonSegments);
  EXPECT_EQ(t.element_count, 4u);
  ASSERT_EQ(t.path->segments().size(), original.segments().size());
  EXPECT_NEAR(t.length_m, original.length_m(), 1e-9);
  EXPECT_NEAR(t.path->length_m(), 160.09, 1e-3);
  EXPECT_NEAR(t.max_abs_curvature_per_m, 0.1, 1e-12);
  for (int k = 0; k <= 2000; ++k) {
    const double s = original.length_m() * k / 2000.0;
    const auto a = original.at(s);
    const auto b = t.path->at(s);
    ASSERT_NEAR(a.x_m, b.x_m, 1e-9) << "s " << s;
    ASSERT_NEAR(a.y_m, b.y_m, 1e-9) << "s " << s;
    ASSERT_NEAR(a.curvature_per_m, b.curvature_per_m, 1e-9) << "s " << s;
  }
  EXPECT_EQ(t.canonical_json, body);  // the export is already canonical
}

TEST(TrajectoryFormats, JsonPointsInFieldMetres) {
  const auto points = figure_eight_points(0.5);
  const ImportResult result =
      import_trajectory(points_json(points, true), Format::kJsonPoints, ImportOptions{});
  ASSERT_TRUE(result.ok()) << dump(result);
  const Trajectory& t = *result.trajectory;
  EXPECT_TRUE(t.closed);
  EXPECT_EQ(t.element_count, points.size());
  ASSERT_EQ(t.path->segments().size(), points.size());  // closed: one edge per point
  double length_m = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    length_m += (points[(i + 1) % points.size()] - points[i]).norm();
    const auto& edge = std::get<control::LineSegment>(t.path->segments()[i]);
    EXPECT_EQ(edge.start_m, points[i]);
  }
  EXPECT_NEAR(t.length_m, length_m, 1e-9);
  EXPECT_NEAR(t.max_abs_curvature_per_m, 0.1, 2e-3);  // chords of the r = 10 m circles
}

TEST(TrajectoryFormats, GeoJsonFromWgs84FigureEightReimportsWithinAMicrometre) {
  const auto points = figure_eight_points(0.5);
  const ImportResult result =
      import_trajectory(geojson_feature(points, true), Format::kGeoJson, ImportOptions{});
  ASSERT_TRUE(result.ok()) << dump(result);
  const Trajectory& t = *result.trajectory;
  EXPECT_EQ(t.name, "eight");
  EXPECT_TRUE(t.closed) << "a ring that repeats its first position is a loop";
  ASSERT_EQ(t.element_count, points.size()) << "the repeated first position is dropped";
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& edge = std::get<control::LineSegment>(t.path->segments()[i]);
    ASSERT_NEAR((edge.start_m - points[i]).norm(), 0.0, 1e-6) << "point " << i;
  }
}

TEST(TrajectoryFormats, GeoJsonBareLineStringAndOneFeatureCollection) {
  const std::vector<Eigen::Vector2d> points{{0, 0}, {10, 0}, {20, 0}};
  const std::string feature = geojson_feature(points, false);
  const std::string geometry =
      R"({"type": "LineString", "coordinates": )" + geojson_coordinates(points, false) + "}";
  const ImportResult bare = import_trajectory(geometry, Format::kGeoJson, ImportOptions{}, "bare");
  ASSERT_TRUE(bare.ok()) << dump(bare) << geometry;
  EXPECT_EQ(bare.trajectory->name, "bare");
  EXPECT_FALSE(bare.trajectory->closed);
  EXPECT_NEAR(bare.trajectory->length_m, 20.0, 1e-6);
  const std::string collection = R"({"type": "FeatureCollection", "features": [)" + feature + "]}";
  const ImportResult one = import_trajectory(collection, Format::kGeoJson, ImportOptions{});
  ASSERT_TRUE(one.ok()) << dump(one);
  EXPECT_EQ(one.trajectory->name, "eight");
  EXPECT_EQ(one.trajectory->canonical_json.find("\"name\":\"eight\""), 1u);
}

TEST(TrajectoryFormats, GeoJsonClosedPropertyWinsOverTheRepeatedStart) {
  const auto points = figure_eight_points(2.0);
  std::string body = geojson_feature(points, true);
  body.replace(body.find("\"name\": \"eight\""), 15, "\"name\": \"lap\", \"closed\": false");
  const ImportResult result = import_trajectory(body, Format::kGeoJson, ImportOptions{});
  ASSERT_TRUE(result.ok()) << dump(result);
  EXPECT_FALSE(result.trajectory->closed);
  EXPECT_EQ(result.trajectory->element_count, points.size() + 1);  // the end point is kept
}

TEST(TrajectoryFormats, CsvFieldAndWgs84HeadersAgree) {
  const auto points = figure_eight_points(1.0);
  const vio::FieldFrame frame(vio::kDefaultFieldOrigin);
  std::string field = "# figure-8, 1 m spacing\nx_m,y_m\n";
  std::string lon_lat = "lon_deg, lat_deg\r\n";
  std::string lat_lon = "\xEF\xBB\xBFLAT_DEG,LON_DEG,speed_mps\n";  // BOM, case, extra column
  for (const auto& p : points) {
    const auto geo = frame.to_geodetic(vio::EastNorth{p.x(), p.y()});
    field += num(p.x()) + "," + num(p.y()) + "  # a comment\n";
    lon_lat += num(geo->longitude_deg) + ", " + num(geo->latitude_deg) + "\r\n";
    lat_lon += num(geo->latitude_deg) + "," + num(geo->longitude_deg) + ",1.0\n\n";
  }
  const ImportResult a = import_trajectory(field, Format::kCsv, ImportOptions{}, "eight", true);
  const ImportResult b = import_trajectory(lon_lat, Format::kCsv, ImportOptions{}, "eight", true);
  const ImportResult c = import_trajectory(lat_lon, Format::kCsv, ImportOptions{}, "eight", true);
  ASSERT_TRUE(a.ok()) << dump(a);
  ASSERT_TRUE(b.ok()) << dump(b);
  ASSERT_TRUE(c.ok()) << dump(c);
  EXPECT_EQ(a.trajectory->name, "eight");
  EXPECT_TRUE(a.trajectory->closed);
  EXPECT_EQ(a.trajectory->source_format, Format::kCsv);
  EXPECT_EQ(a.trajectory->element_count, points.size());
  EXPECT_NEAR(b.trajectory->length_m, a.trajectory->length_m, 1e-5);
  EXPECT_EQ(b.trajectory->canonical_json, c.trajectory->canonical_json);
  for (double s = 0.0; s < a.trajectory->length_m; s += 0.7) {
    const auto pa = a.trajectory->path->at(s);
    const auto pb = b.trajectory->path->at(s);
    ASSERT_NEAR(pa.x_m, pb.x_m, 1e-6);
    ASSERT_NEAR(pa.y_m, pb.y_m, 1e-6);
  }
}

TEST(TrajectoryFormats, JsonPointsInWgs84) {
  const vio::FieldFrame frame(vio::kDefaultFieldOrigin);
  const std::vector<Eigen::Vector2d> field{{0, 0}, {30, 0}, {60, 5}};
  std::string body = R"({"frame": "wgs84", "closed": false, "points": [)";
  for (std::size_t i = 0; i < field.size(); ++i) {
    const auto geo = frame.to_geodetic(vio::EastNorth{field[i].x(), field[i].y()});
    body += i > 0 ? ", [" : "[";
    body += num(geo->longitude_deg) + ", " + num(geo->latitude_deg) + "]";
  }
  body += "]}";
  const ImportResult result = import_trajectory(body, Format::kJsonPoints, ImportOptions{}, "w");
  ASSERT_TRUE(result.ok()) << dump(result);
  EXPECT_EQ(result.trajectory->name, "w");
  EXPECT_NEAR(result.trajectory->length_m, 30.0 + std::hypot(30.0, 5.0), 1e-6);
}

TEST(TrajectoryFormats, ValidUploadsHaveTheRightLengthAndCurvature) {
  // A 72-gon on a 5 m circle: every vertex has Menger curvature exactly 1/5.
  std::vector<Eigen::Vector2d> polygon;
  for (int i = 0; i < 72; ++i) {
    const double a = 2.0 * control::kPi * i / 72.0;
    polygon.emplace_back(5.0 * std::cos(a), 5.0 * std::sin(a));
  }
  const ImportResult circle =
      import_trajectory(points_json(polygon, true), Format::kJsonPoints, ImportOptions{});
  ASSERT_TRUE(circle.ok()) << dump(circle);
  EXPECT_NEAR(circle.trajectory->length_m, 72 * 2 * 5.0 * std::sin(control::kPi / 72), 1e-9);
  EXPECT_NEAR(circle.trajectory->max_abs_curvature_per_m, 0.2, 1e-9);

  // A 10 m line, a quarter turn left on a 4 m radius, then 5 m north.
  const std::string body = R"({"name": "hook", "closed": false, "segments": [
      {"type": "line", "start": [0, 0], "end": [10, 0]},
      {"type": "arc", "center": [10, 4], "radius": 4, "start_angle_deg": -90, "sweep_deg": 90},
      {"type": "line", "start": [14, 4], "end": [14, 9]}]})";
  const ImportResult hook = import_trajectory(body, Format::kJsonSegments, ImportOptions{});
  ASSERT_TRUE(hook.ok()) << dump(hook);
  EXPECT_NEAR(hook.trajectory->length_m, 15.0 + 2.0 * control::kPi, 1e-12);
  EXPECT_DOUBLE_EQ(hook.trajectory->max_abs_curvature_per_m, 0.25);
  EXPECT_NEAR(hook.trajectory->path->at(12.0).curvature_per_m, 0.25, 1e-12);
  // Exactly the tractor's limit (radius 2.0 m would be 0.5 < 0.50015) is accepted.
  const std::string tight = R"({"segments": [{"type": "arc", "center": [0, 0], "radius": 2.0,
      "start_angle_deg": 0, "sweep_deg": 360}], "closed": true})";
  const ImportResult ring = import_trajectory(tight, Format::kJsonSegments, ImportOptions{});
  ASSERT_TRUE(ring.ok()) << dump(ring);
  EXPECT_EQ(ring.trajectory->name, "unnamed");
  EXPECT_NEAR(ring.trajectory->length_m, 4.0 * control::kPi, 1e-12);
}

TEST(TrajectoryFormats, PreviewIsBoundedAndOnThePath) {
  const ImportResult eight = import_trajectory(
      export_segments_json(control::make_figure_eight(), "f8"), Format::kJsonSegments, {});
  ASSERT_TRUE(eight.ok()) << dump(eight);
  const auto& preview = eight.trajectory->preview_m;
  ASSERT_GE(preview.size(), 40u);
  ASSERT_LE(preview.size(), kMaxPreviewPoints);
  EXPECT_NEAR((preview.front() - preview.back()).norm(), 0.0, 1e-9) << "closed: repeats start";
  for (const auto& p : preview) {
    EXPECT_LT(eight.trajectory->path->project(p.x(), p.y()).distance_m, 1e-9);
  }
  const auto dense = figure_eight_points(0.002);  // 80,045 points
  const ImportResult many =
      import_trajectory(points_json(dense, true), Format::kJsonPoints, {.min_spacing_m = 0.001});
  ASSERT_TRUE(many.ok()) << dump(many);
  EXPECT_EQ(many.trajectory->element_count, dense.size());
  EXPECT_EQ(many.trajectory->preview_m.size(), kMaxPreviewPoints);
}

TEST(TrajectoryFormats, HintsFillInWhatTheBodyDoesNotSay) {
  const std::string body = R"({"name": "from body", "points": [[0, 0], [5, 0], [5, 5], [0, 5]]})";
  const ImportResult a = import_trajectory(body, Format::kJsonPoints, {}, "hint", true);
  ASSERT_TRUE(a.ok()) << dump(a);
  EXPECT_EQ(a.trajectory->name, "from body");
  EXPECT_TRUE(a.trajectory->closed) << "closed comes from the hint when the body has none";
  const ImportResult b = import_trajectory(R"({"closed": false, "points": [[0, 0], [5, 0]]})",
                                           Format::kJsonPoints, {}, "hint", true);
  ASSERT_TRUE(b.ok()) << dump(b);
  EXPECT_EQ(b.trajectory->name, "hint");
  EXPECT_FALSE(b.trajectory->closed);
}

TEST(TrajectoryFormats, DetectFormat) {
  EXPECT_EQ(detect_format("text/csv; charset=utf-8", "x_m,y_m\n"), Format::kCsv);
  EXPECT_EQ(detect_format("application/geo+json", "{}"), Format::kGeoJson);
  EXPECT_EQ(detect_format("Application/JSON", R"({"name": "a", "segments": []})"),
            Format::kJsonSegments);
  EXPECT_EQ(detect_format("application/json", R"({"closed": true, "points": [[0,0]]})"),
            Format::kJsonPoints);
  EXPECT_EQ(detect_format("application/json", R"({"type": "Feature"})"), Format::kGeoJson);
  EXPECT_EQ(detect_format("application/json", "{\"points\": [[0,"), Format::kJsonPoints);
  EXPECT_EQ(detect_format("application/json", "not json"), Format::kJsonPoints);
  EXPECT_EQ(detect_format("", "  \n{\"segments\": []}"), Format::kJsonSegments);
  EXPECT_EQ(detect_format("text/plain", "lon_deg,lat_deg\n8,52\n"), Format::kCsv);
  EXPECT_EQ(detect_format("application/xml", "<gpx/>"), std::nullopt);
  EXPECT_EQ(detect_format("application/json", std::string(100000, '[')), Format::kJsonPoints);
  for (const Format f :
       {Format::kJsonSegments, Format::kJsonPoints, Format::kCsv, Format::kGeoJson}) {
    EXPECT_EQ(format_from_name(format_name(f)), f);
  }
  EXPECT_EQ(format_from_name("kml"), std::nullopt);
}

TEST(TrajectoryFormats, OptionsForTheVehicleMatchTheTractorLimit) {
  const ImportOptions options = ImportOptions::for_vehicle({}, {});
  EXPECT_NEAR(options.max_curvature_per_m, std::tan(control::deg_to_rad(35.0)) / 1.4, 1e-15);
  EXPECT_NEAR(kTractorMaxCurvaturePerM, options.max_curvature_per_m, 1e-15);
  EXPECT_EQ(options.curvature_limit_reason, ImportOptions{}.curvature_limit_reason);
  EXPECT_NO_THROW(ImportOptions{}.validate());
  ImportOptions bad;
  bad.min_spacing_m = 0.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = ImportOptions{};
  bad.field_origin.latitude_deg = 95.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace hitch::trajectory

// The canonical JSON: the same trajectory gives the same bytes, whatever its formatting.

#include <gtest/gtest.h>

#include <string>

#include "hitch/trajectory/import.hpp"
#include "trajectory_test_support.hpp"

namespace hitch::trajectory {
namespace {

using testing::dump;

std::string canonical(std::string_view body, Format format, std::string_view name = {},
                      std::optional<bool> closed = {}) {
  const ImportResult result = import_trajectory(body, format, ImportOptions{}, name, closed);
  EXPECT_TRUE(result.ok()) << dump(result) << body;
  return result.ok() ? result.trajectory->canonical_json : std::string();
}

TEST(TrajectoryCanonical, ExactTextOfBothForms) {
  EXPECT_EQ(canonical(R"({"points": [[0, 0], [10.5, -0.0], [20, 1e-7]], "name": "a \"b\""})",
                      Format::kJsonPoints),
            R"({"name":"a \"b\"","closed":false,"points":[[0,0],[10.5,0],[20,1e-07]]})");
  EXPECT_EQ(canonical(R"({"closed": false, "segments": [
                 {"end": [10, 0], "start": [0, 0], "type": "line"},
                 {"sweep_deg": 90, "start_angle_deg": -90.0, "radius": 4.0, "center": [10, 4],
                  "type": "arc"}]})",
                      Format::kJsonSegments, "hook"),
            R"({"name":"hook","closed":false,"segments":[{"type":"line","start":[0,0],)"
            R"("end":[10,0]},{"type":"arc","center":[10,4],"radius":4,"start_angle_deg":-90,)"
            R"("sweep_deg":90}]})");
}

TEST(TrajectoryCanonical, FormattingKeyOrderAndNumberSpellingDoNotMatter) {
  const std::string a =
      canonical(R"({"name":"field 7","closed":true,"points":[[0,0],[10,0],[10,10],[0,10]]})",
                Format::kJsonPoints);
  const std::string b = canonical(R"(
    {
      "points" : [ [ 0.0 , -0 ], [ 1e1, 0E0 ], [10.000, 1.0e+1], [0, 100e-1] ],
      "closed" : true,
      "frame"  : "field",
      "name"   : "field 7"
    })",
                                  Format::kJsonPoints);
  EXPECT_EQ(a, b);
  // The same ring with its first point repeated, as CSV, with the name from the parameters.
  const std::string c =
      canonical("x_m,y_m\n0,0\n10,0\n10,10\n0,10\n0,0\n", Format::kCsv, "field 7", true);
  EXPECT_EQ(a, c);
}

TEST(TrajectoryCanonical, ReimportingTheCanonicalTextIsIdempotent) {
  const std::string points =
      canonical(testing::points_json(testing::figure_eight_points(0.3), true), Format::kJsonPoints);
  EXPECT_EQ(canonical(points, Format::kJsonPoints), points);
  const std::string segments =
      canonical(export_segments_json(control::make_figure_eight(), "f8"), Format::kJsonSegments);
  EXPECT_EQ(canonical(segments, Format::kJsonSegments), segments);
  EXPECT_EQ(detect_format("application/json", points), Format::kJsonPoints);
  EXPECT_EQ(detect_format("application/json", segments), Format::kJsonSegments);
}

TEST(TrajectoryCanonical, GeodeticUploadsAreStoredInFieldMetres) {
  const std::string geo = canonical(
      R"({"type": "LineString", "coordinates": [[8.0230, 52.2820], [8.0240, 52.2820, 61.5]]})",
      Format::kGeoJson, "g");
  EXPECT_EQ(geo.find("\"points\":[[0,0],["), geo.find("\"points\""));
  EXPECT_EQ(geo.find("lon"), std::string::npos);
  EXPECT_EQ(geo.find("frame"), std::string::npos);
  EXPECT_EQ(canonical(geo, Format::kJsonPoints), geo);
}

TEST(TrajectoryCanonical, DifferentTrajectoriesDiffer) {
  const std::string base = R"({"name": "x", "points": [[0, 0], [10, 0], [10, 10], [0, 10]]})";
  const std::string a = canonical(base, Format::kJsonPoints);
  EXPECT_NE(a, canonical(R"({"name": "x", "points": [[0, 0], [10, 1e-9], [10, 10], [0, 10]]})",
                         Format::kJsonPoints));
  EXPECT_NE(a, canonical(R"({"name": "y", "points": [[0, 0], [10, 0], [10, 10], [0, 10]]})",
                         Format::kJsonPoints));
  EXPECT_NE(a, canonical(base, Format::kJsonPoints, {}, true));
}

TEST(TrajectoryCanonical, ExportRejectsBadNames) {
  const control::Path path = control::make_figure_eight();
  EXPECT_THROW((void)export_segments_json(path, ""), std::invalid_argument);
  EXPECT_THROW((void)export_segments_json(path, "a\nb"), std::invalid_argument);
  EXPECT_THROW((void)export_segments_json(path, "\xff"), std::invalid_argument);
  EXPECT_NO_THROW((void)export_segments_json(path, "Acht \xc3\xa4"));
}

}  // namespace
}  // namespace hitch::trajectory

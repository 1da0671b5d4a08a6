#include "examples.hpp"

#include "hitch/control/path/figure_eight.hpp"
#include "hitch/trajectory/export.hpp"
#include "hitch/trajectory/import.hpp"
#include "hitch/vio/geodesy.hpp"

namespace hitch::examples {

control::Path headland_example() { return control::make_headland_pattern({}); }

std::vector<ExampleFile> make_example_files() {
  const control::Path pattern = headland_example();
  const std::vector<Eigen::Vector2d> points = trajectory::sample_path(pattern, kArcSpacing_m);
  const vio::GeodeticPoint origin = vio::kDefaultFieldOrigin;
  const std::string name = kHeadlandName;
  std::vector<ExampleFile> files;
  files.push_back(
      {"headland-8x40m-segments.json", trajectory::export_segments_json(pattern, name) + "\n"});
  files.push_back(
      {"headland-8x40m-points.json", trajectory::export_points_json(points, false, name) + "\n"});
  files.push_back({"headland-8x40m-field.csv", trajectory::export_csv_field(points, name)});
  files.push_back({"headland-8x40m-wgs84.csv", trajectory::export_csv_wgs84(points, name, origin)});
  files.push_back(
      {"headland-8x40m.geojson", trajectory::export_geojson(points, false, name, origin) + "\n"});
  files.push_back(
      {"figure-eight-segments.json",
       trajectory::export_segments_json(control::make_figure_eight(), "figure-8") + "\n"});
  return files;
}

}  // namespace hitch::examples

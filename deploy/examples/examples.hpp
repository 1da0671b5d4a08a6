#pragma once
/// \file
/// The example trajectories of deploy/examples/ (README.md there): the default headland pattern
/// in every upload format, and the default figure-8. make_examples writes them; the test
/// tests/trajectory/test_examples.cpp checks that the committed files are what this produces.

#include <string>
#include <vector>

#include "hitch/control/path/headland_pattern.hpp"

namespace hitch::examples {

/// One generated file.
struct ExampleFile {
  std::string file_name;  ///< Name within deploy/examples/, e.g. "headland-8x40m-segments.json".
  std::string content;    ///< The exact bytes (JSON files end with a newline).
};

/// The name given to the headland examples (their "name" in JSON and GeoJSON, the comment line
/// in CSV).
inline constexpr const char* kHeadlandName =
    "headland pattern: 8 passes of 40 m, 3 m apart, bulb turns of radius 4 m";

/// Largest distance between the points sampled along an arc for the point formats, m (the passes
/// are given by their ends). Each arc is cut into equal steps of 0.25..0.5 m.
inline constexpr double kArcSpacing_m = 0.5;

/// The default headland pattern (control::HeadlandPatternOptions{}): 8 passes of 40 m, 3 m
/// apart, bulb turns of radius 4 m, from the field origin heading east, working north.
[[nodiscard]] control::Path headland_example();

/// Every example file, in a fixed order: headland-8x40m-segments.json, -points.json,
/// -field.csv, -wgs84.csv, headland-8x40m.geojson, figure-eight-segments.json. WGS84 files are
/// about vio::kDefaultFieldOrigin.
[[nodiscard]] std::vector<ExampleFile> make_example_files();

}  // namespace hitch::examples

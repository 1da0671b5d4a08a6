// The example trajectories of deploy/examples/: the committed files are what the generator
// produces today, and every headland file gives the same path, accepted and open.

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "examples.hpp"
#include "hitch/trajectory/import.hpp"
#include "trajectory_test_support.hpp"

namespace hitch::trajectory {
namespace {

using testing::dump;

std::string read_file(const std::string& name) {
  std::ifstream in(std::string(HITCH_EXAMPLES_DIR) + "/" + name, std::ios::binary);
  EXPECT_TRUE(in.good()) << "cannot read deploy/examples/" << name;
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The upload format of an example by its file name (as a client would send it).
Format format_of(const std::string& name) {
  const bool csv = name.ends_with(".csv");
  const bool geojson = name.ends_with(".geojson");
  const std::string content = read_file(name);
  const auto format = detect_format(
      csv ? "text/csv" : (geojson ? "application/geo+json" : "application/json"), content);
  EXPECT_TRUE(format.has_value()) << name;
  return format.value_or(Format::kJsonPoints);
}

/// Largest distance from points of `from` (every 0.1 m of arc length) to the path `to`.
double farthest_m(const control::Path& from, const control::Path& to) {
  double worst = 0.0;
  for (double s = 0.0; s <= from.length_m(); s += 0.1) {
    const auto p = from.at(s);
    worst = std::max(worst, to.project(p.x_m, p.y_m).distance_m);
  }
  return worst;
}

TEST(TrajectoryExamples, CommittedFilesAreWhatTheGeneratorProduces) {
  const std::vector<examples::ExampleFile> files = examples::make_example_files();
  ASSERT_EQ(files.size(), 6u);
  for (const examples::ExampleFile& file : files) {
    EXPECT_TRUE(read_file(file.file_name) == file.content)
        << "deploy/examples/" << file.file_name
        << " differs from the generator's output: run make_examples deploy/examples (see "
           "deploy/examples/README.md)";
  }
}

TEST(TrajectoryExamples, EveryHeadlandFileGivesTheSamePath) {
  const control::Path reference = examples::headland_example();
  const control::HeadlandPatternOptions options;
  const double expected_length_m =
      static_cast<double>(options.passes) * options.pass_length_m +
      static_cast<double>(options.passes - 1) * options.turn_length_m();
  ASSERT_NEAR(reference.length_m(), expected_length_m, 1e-9);
  const std::vector<std::string> names{"headland-8x40m-segments.json", "headland-8x40m-points.json",
                                       "headland-8x40m-field.csv", "headland-8x40m-wgs84.csv",
                                       "headland-8x40m.geojson"};
  const std::vector<Format> formats{Format::kJsonSegments, Format::kJsonPoints, Format::kCsv,
                                    Format::kCsv, Format::kGeoJson};
  std::vector<std::shared_ptr<const control::Path>> paths;
  for (std::size_t i = 0; i < names.size(); ++i) {
    SCOPED_TRACE(names[i]);
    const Format format = format_of(names[i]);
    EXPECT_EQ(format, formats[i]);
    // CSV says nothing about closedness or name: open unless told, named by the request.
    const ImportResult r =
        import_trajectory(read_file(names[i]), format, ImportOptions{}, examples::kHeadlandName);
    ASSERT_TRUE(r.ok()) << dump(r);
    const Trajectory& t = *r.trajectory;
    EXPECT_FALSE(t.closed);
    EXPECT_EQ(t.name, examples::kHeadlandName);
    EXPECT_NEAR(t.length_m, expected_length_m, 0.005 * expected_length_m);
    // The segments exactly 1/r; the sampled points within 2 % of it.
    EXPECT_NEAR(t.max_abs_curvature_per_m, 1.0 / options.turn_radius_m,
                format == Format::kJsonSegments ? 1e-12 : 0.005);
    EXPECT_LT(farthest_m(*t.path, reference), 0.02);
    EXPECT_LT(farthest_m(reference, *t.path), 0.02);
    paths.push_back(t.path);
  }
  // And with each other: the point files are the same points.
  for (std::size_t i = 2; i < paths.size(); ++i) {
    EXPECT_LT(farthest_m(*paths[i], *paths[1]), 1e-6) << names[i];
  }
}

TEST(TrajectoryExamples, FigureEightIsTheDefaultReference) {
  const ImportResult r = import_trajectory(read_file("figure-eight-segments.json"),
                                           Format::kJsonSegments, ImportOptions{});
  ASSERT_TRUE(r.ok()) << dump(r);
  EXPECT_TRUE(r.trajectory->closed);
  EXPECT_EQ(r.trajectory->name, "figure-8");
  EXPECT_NEAR(r.trajectory->length_m, control::make_figure_eight().length_m(), 1e-9);
}

}  // namespace
}  // namespace hitch::trajectory

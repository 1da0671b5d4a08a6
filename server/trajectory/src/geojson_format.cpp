// GeoJSON (RFC 7946): one LineString in WGS84 [lon, lat(, alt)] positions.

#include <algorithm>
#include <array>
#include <string>

#include "bounded_json.hpp"
#include "formats.hpp"
#include "json_values.hpp"

namespace hitch::trajectory::detail {
namespace {

using nlohmann::json;

constexpr std::array<std::string_view, 6> kOtherGeometries = {
    "Point", "MultiPoint", "MultiLineString", "Polygon", "MultiPolygon", "GeometryCollection"};

/// Rejects a "crs" member (GeoJSON 2008) that names anything but WGS84 longitude/latitude.
void check_crs(const json& object, ProblemList& problems) {
  const auto it = object.find("crs");
  if (it == object.end() || it->is_null()) return;
  const json* name = nullptr;
  if (it->is_object()) {
    const auto properties = it->find("properties");
    if (properties != it->end() && properties->is_object()) {
      const auto found = properties->find("name");
      if (found != properties->end()) name = &*found;
    }
  }
  static const std::array<std::string_view, 4> kWgs84 = {"urn:ogc:def:crs:OGC:1.3:CRS84",
                                                         "urn:ogc:def:crs:OGC::CRS84", "EPSG:4326",
                                                         "urn:ogc:def:crs:EPSG::4326"};
  if (name != nullptr && name->is_string() &&
      std::find(kWgs84.begin(), kWgs84.end(), name->get_ref<const std::string&>()) !=
          kWgs84.end()) {
    return;
  }
  problems.add("unsupported_geometry",
               "\"crs\" names a coordinate reference system other than WGS84 "
               "(urn:ogc:def:crs:OGC:1.3:CRS84); give WGS84 longitude/latitude without \"crs\"");
}

/// The geometry object itself if it is a LineString; otherwise a problem and nullptr.
const json* line_string_geometry(const json& geometry, ProblemList& problems) {
  const auto type_it = geometry.find("type");
  if (type_it == geometry.end()) {
    problems.add("missing_field", "the geometry has no \"type\"");
    return nullptr;
  }
  const auto type = read_string(*type_it, "geometry type", problems);
  if (!type) return nullptr;
  if (*type == "LineString") return &geometry;
  if (std::find(kOtherGeometries.begin(), kOtherGeometries.end(), *type) !=
      kOtherGeometries.end()) {
    std::string message = "the geometry is a " + *type + "; only a LineString is accepted";
    if (*type == "Polygon" || *type == "MultiPolygon") {
      message += " (a polygon is an area, such as a field boundary, not a path to follow)";
    } else if (*type == "MultiLineString") {
      message += " (upload each line as its own trajectory)";
    }
    problems.add("unsupported_geometry", std::move(message));
    return nullptr;
  }
  problems.add("bad_value",
               "the geometry type is \"" + type->substr(0, 40) + "\"; expected a LineString");
  return nullptr;
}

/// The LineString of a Feature; its properties (if an object) into `properties`.
const json* feature_line_string(const json& feature, const json*& properties,
                                ProblemList& problems) {
  const auto props = feature.find("properties");
  if (props != feature.end() && !props->is_null()) {
    if (!props->is_object()) {
      problems.add("bad_value",
                   "properties is " + describe_json_type(*props) + "; expected an object or null");
      return nullptr;
    }
    properties = &*props;
  }
  const auto geometry = feature.find("geometry");
  if (geometry == feature.end() || geometry->is_null()) {
    problems.add("unsupported_geometry", "the Feature has no geometry; give a LineString");
    return nullptr;
  }
  if (!geometry->is_object()) {
    problems.add("bad_value",
                 "geometry is " + describe_json_type(*geometry) + "; expected an object");
    return nullptr;
  }
  return line_string_geometry(*geometry, problems);
}

/// Finds the LineString in a Feature, a one-feature FeatureCollection or a bare geometry.
const json* find_line_string(const json& root, const json*& properties, ProblemList& problems) {
  const auto type_it = root.find("type");
  if (type_it == root.end()) {
    problems.add("missing_field", "the GeoJSON object has no \"type\"");
    return nullptr;
  }
  const auto type = read_string(*type_it, "type", problems);
  if (!type) return nullptr;
  check_crs(root, problems);
  if (*type == "Feature") return feature_line_string(root, properties, problems);
  if (*type != "FeatureCollection") return line_string_geometry(root, problems);
  const auto features = root.find("features");
  if (features == root.end() || !features->is_array()) {
    problems.add("bad_value", "the FeatureCollection has no \"features\" array");
    return nullptr;
  }
  if (features->size() != 1) {
    problems.add("unsupported_geometry", "the FeatureCollection has " +
                                             std::to_string(features->size()) +
                                             " features; give exactly one, with a LineString");
    return nullptr;
  }
  const json& feature = (*features)[0];
  const auto feature_type = feature.is_object() ? feature.find("type") : feature.end();
  if (!feature.is_object() || feature_type == feature.end() || *feature_type != "Feature") {
    problems.add("bad_value", "features[0] is not a GeoJSON Feature");
    return nullptr;
  }
  return feature_line_string(feature, properties, problems);
}

}  // namespace

bool read_geojson(std::string_view body, const ImportOptions& options, const vio::FieldFrame& frame,
                  ParsedTrajectory& parsed, ProblemList& problems) {
  JsonLimits limits;
  limits.max_points = options.max_points;
  limits.max_segments = options.max_segments;
  const auto root = parse_bounded_json(body, limits, problems);
  if (!root) return false;
  if (!root->is_object()) {
    problems.add("bad_value", "the body is " + describe_json_type(*root) +
                                  "; expected a GeoJSON Feature, FeatureCollection or LineString");
    return false;
  }
  const json* properties = nullptr;
  const json* line = find_line_string(*root, properties, problems);
  if (line == nullptr || !problems.empty()) return false;
  if (properties != nullptr) read_name_and_closed(*properties, "properties.", parsed, problems);

  const auto coordinates = line->find("coordinates");
  if (coordinates == line->end() || !coordinates->is_array()) {
    problems.add("bad_value", "the LineString has no \"coordinates\" array");
    return false;
  }
  parsed.points_m.reserve(coordinates->size());
  parsed.sources.reserve(coordinates->size());
  std::optional<Eigen::Vector2d> first_lon_lat;
  std::optional<Eigen::Vector2d> last_lon_lat;
  for (std::size_t i = 0; i < coordinates->size(); ++i) {
    const std::string what = "point " + std::to_string(i);
    const auto lon_lat = read_pair((*coordinates)[i], what, true, problems, i);
    if (!lon_lat) continue;
    const auto xy = geodetic_to_field(lon_lat->x(), lon_lat->y(), frame, what, problems, i);
    if (!xy || !check_field_xy(xy->x(), xy->y(), what, options, problems, i)) continue;
    if (i == 0) first_lon_lat = lon_lat;
    last_lon_lat = lon_lat;
    parsed.points_m.push_back(*xy);
    parsed.sources.push_back(PointSource{0, true, lon_lat->x(), lon_lat->y()});
  }
  // RFC 7946 rings repeat their first position exactly: that marks a loop unless said otherwise.
  parsed.closed_inferred =
      coordinates->size() >= 4 && first_lon_lat && last_lon_lat && *first_lon_lat == *last_lon_lat;
  return problems.empty();
}

}  // namespace hitch::trajectory::detail

// The two JSON formats of hitch itself: segments and points (docs/trajectories.md).

#include <cmath>
#include <string>

#include "bounded_json.hpp"
#include "formats.hpp"
#include "json_values.hpp"

namespace hitch::trajectory::detail {
namespace {

using nlohmann::json;

JsonLimits limits_of(const ImportOptions& options) {
  JsonLimits limits;
  limits.max_points = options.max_points;
  limits.max_segments = options.max_segments;
  return limits;
}

/// The parsed top-level object, or nullopt after a problem.
std::optional<json> parse_object(std::string_view body, const ImportOptions& options,
                                 std::string_view expected, ProblemList& problems) {
  auto document = parse_bounded_json(body, limits_of(options), problems);
  if (!document) return std::nullopt;
  if (!document->is_object()) {
    problems.add("bad_value", "the body is " + describe_json_type(*document) + "; expected " +
                                  std::string(expected));
    return std::nullopt;
  }
  return document;
}

/// Reads member `key` of segment `index`, reporting missing_field.
const json* member(const json& object, const char* key, const std::string& what,
                   ProblemList& problems, std::size_t index) {
  const auto it = object.find(key);
  if (it == object.end()) {
    problems.add("missing_field", what + " has no \"" + key + "\"", index);
    return nullptr;
  }
  return &*it;
}

/// A field position member ("start", "end", "center") of a segment.
std::optional<Eigen::Vector2d> read_position(const json& object, const char* key,
                                             const std::string& what, const ImportOptions& options,
                                             ProblemList& problems, std::size_t index) {
  const json* value = member(object, key, what, problems, index);
  if (value == nullptr) return std::nullopt;
  const std::string name = what + "." + key;
  const auto xy = read_pair(*value, name, false, problems, index);
  if (!xy || !check_field_xy(xy->x(), xy->y(), name, options, problems, index)) {
    return std::nullopt;
  }
  return xy;
}

/// A number member of an arc within [lo, hi].
std::optional<double> read_ranged(const json& object, const char* key, const std::string& what,
                                  double lo, double hi, const std::string& rule,
                                  ProblemList& problems, std::size_t index) {
  const json* value = member(object, key, what, problems, index);
  if (value == nullptr) return std::nullopt;
  const std::string name = what + "." + key;
  const auto number = read_number(*value, name, problems, index);
  if (!number) return std::nullopt;
  if (*number < lo || *number > hi) {
    problems.add("bad_value", name + " is " + shortest(*number) + "; " + rule, index);
    return std::nullopt;
  }
  return number;
}

bool read_segment(const json& value, std::size_t index, const ImportOptions& options,
                  ParsedTrajectory& parsed, ProblemList& problems) {
  const std::string what = "segment " + std::to_string(index);
  if (!value.is_object()) {
    problems.add("bad_value", what + " is " + describe_json_type(value) + "; expected an object",
                 index);
    return false;
  }
  const json* type = member(value, "type", what, problems, index);
  if (type == nullptr) return false;
  const auto kind = read_string(*type, what + ".type", problems, index);
  if (!kind) return false;
  SegmentSpec segment;
  if (*kind == "line") {
    const std::string line_what = what + " (line)";
    bool ok = check_keys(value, {"type", "start", "end"}, line_what, problems, index);
    const auto start = read_position(value, "start", line_what, options, problems, index);
    const auto end = read_position(value, "end", line_what, options, problems, index);
    if (!ok || !start || !end) return false;
    segment.start_m = *start;
    segment.end_m = *end;
  } else if (*kind == "arc") {
    const std::string arc_what = what + " (arc)";
    bool ok = check_keys(value, {"type", "center", "radius", "start_angle_deg", "sweep_deg"},
                         arc_what, problems, index);
    const auto center = read_position(value, "center", arc_what, options, problems, index);
    const double max_r = options.max_coordinate_abs_m;
    const auto radius =
        read_ranged(value, "radius", arc_what, 0.0, max_r,
                    "it must be > 0 m and at most " + shortest(max_r) + " m", problems, index);
    if (radius && !(*radius > 0.0)) {
      problems.add("bad_value", arc_what + ".radius is 0; it must be > 0 m", index);
      ok = false;
    }
    const auto start = read_ranged(value, "start_angle_deg", arc_what, -360.0, 360.0,
                                   "it must be within -360..360 deg", problems, index);
    const auto sweep = read_ranged(value, "sweep_deg", arc_what, -360.0, 360.0,
                                   "it must be within -360..360 deg and not 0", problems, index);
    if (sweep && *sweep == 0.0) {
      problems.add("bad_value", arc_what + ".sweep_deg is 0; an arc must turn", index);
      ok = false;
    }
    if (!ok || !center || !radius || !start || !sweep) return false;
    segment.arc = true;
    segment.center_m = *center;
    segment.radius_m = *radius;
    segment.start_angle_deg = *start;
    segment.sweep_deg = *sweep;
  } else {
    problems.add("bad_value",
                 what + ".type is \"" + kind->substr(0, 40) + "\"; expected \"line\" or \"arc\"",
                 index);
    return false;
  }
  parsed.segments.push_back(segment);
  return true;
}

/// The array member `key`, reporting missing_field / bad_value.
const json* top_array(const json& root, const char* key, const std::string& hint,
                      ProblemList& problems) {
  const auto it = root.find(key);
  if (it == root.end()) {
    problems.add("missing_field", std::string("the body has no \"") + key + "\" array" + hint);
    return nullptr;
  }
  if (!it->is_array()) {
    problems.add("bad_value", std::string("\"") + key + "\" is " + describe_json_type(*it) +
                                  "; expected an array");
    return nullptr;
  }
  return &*it;
}

}  // namespace

bool read_json_segments(std::string_view body, const ImportOptions& options,
                        ParsedTrajectory& parsed, ProblemList& problems) {
  const auto root = parse_object(body, options, "an object with \"segments\"", problems);
  if (!root) return false;
  parsed.segments_form = true;
  check_keys(*root, {"name", "closed", "frame", "segments"}, "the body", problems);
  read_name_and_closed(*root, "", parsed, problems);
  if (const auto it = root->find("frame"); it != root->end()) {
    const auto frame = read_string(*it, "frame", problems);
    if (frame && *frame != "field") {
      problems.add("bad_value", "frame is \"" + frame->substr(0, 40) +
                                    "\"; segments are given in field metres (\"field\") only");
    }
  }
  const json* segments = top_array(*root, "segments", "", problems);
  if (segments == nullptr) return false;
  parsed.segments.reserve(segments->size());
  for (std::size_t i = 0; i < segments->size(); ++i) {
    read_segment((*segments)[i], i, options, parsed, problems);
  }
  return problems.empty();
}

bool read_json_points(std::string_view body, const ImportOptions& options,
                      const vio::FieldFrame& frame, ParsedTrajectory& parsed,
                      ProblemList& problems) {
  const auto root = parse_object(body, options, "an object with \"points\"", problems);
  if (!root) return false;
  check_keys(*root, {"name", "closed", "frame", "points"}, "the body", problems);
  read_name_and_closed(*root, "", parsed, problems);
  bool geodetic = false;
  if (const auto it = root->find("frame"); it != root->end()) {
    const auto name = read_string(*it, "frame", problems);
    if (name && *name == "wgs84") {
      geodetic = true;
    } else if (name && *name != "field") {
      problems.add("bad_value",
                   "frame is \"" + name->substr(0, 40) + "\"; expected \"field\" or \"wgs84\"");
    }
  }
  const json* points =
      top_array(*root, "points", " (or give \"segments\", or upload GeoJSON or CSV)", problems);
  if (points == nullptr) return false;
  parsed.points_m.reserve(points->size());
  parsed.sources.reserve(points->size());
  for (std::size_t i = 0; i < points->size(); ++i) {
    const std::string what = "point " + std::to_string(i);
    const auto pair = read_pair((*points)[i], what, geodetic, problems, i);
    if (!pair) continue;
    PointSource source;
    std::optional<Eigen::Vector2d> xy = pair;
    if (geodetic) {
      source.geodetic = true;
      source.longitude_deg = pair->x();
      source.latitude_deg = pair->y();
      xy = geodetic_to_field(pair->x(), pair->y(), frame, what, problems, i);
    }
    if (!xy || !check_field_xy(xy->x(), xy->y(), what, options, problems, i)) continue;
    parsed.points_m.push_back(*xy);
    parsed.sources.push_back(source);
  }
  return problems.empty();
}

}  // namespace hitch::trajectory::detail

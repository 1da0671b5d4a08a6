#include "canonical.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <variant>

#include "hitch/trajectory/import.hpp"

namespace hitch::trajectory {
namespace detail {
namespace {

void append_header(std::string& out, std::string_view name, bool closed) {
  out += "{\"name\":";
  out += nlohmann::json(std::string(name))
             .dump(-1, ' ', /*ensure_ascii=*/false, nlohmann::json::error_handler_t::replace);
  out += closed ? ",\"closed\":true" : ",\"closed\":false";
}

void append_pair(std::string& out, const Eigen::Vector2d& p) {
  out += '[';
  append_shortest(out, p.x());
  out += ',';
  append_shortest(out, p.y());
  out += ']';
}

}  // namespace

std::string canonical_points(std::string_view name, bool closed,
                             const std::vector<Eigen::Vector2d>& points_m) {
  std::string out;
  out.reserve(64 + 44 * points_m.size());
  append_header(out, name, closed);
  out += ",\"points\":[";
  for (std::size_t i = 0; i < points_m.size(); ++i) {
    if (i > 0) out += ',';
    append_pair(out, points_m[i]);
  }
  out += "]}";
  return out;
}

std::string canonical_segments(std::string_view name, bool closed,
                               const std::vector<SegmentSpec>& segments) {
  std::string out;
  out.reserve(64 + 120 * segments.size());
  append_header(out, name, closed);
  out += ",\"segments\":[";
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const SegmentSpec& s = segments[i];
    if (i > 0) out += ',';
    if (s.arc) {
      out += "{\"type\":\"arc\",\"center\":";
      append_pair(out, s.center_m);
      out += ",\"radius\":";
      append_shortest(out, s.radius_m);
      out += ",\"start_angle_deg\":";
      append_shortest(out, s.start_angle_deg);
      out += ",\"sweep_deg\":";
      append_shortest(out, s.sweep_deg);
      out += '}';
    } else {
      out += "{\"type\":\"line\",\"start\":";
      append_pair(out, s.start_m);
      out += ",\"end\":";
      append_pair(out, s.end_m);
      out += '}';
    }
  }
  out += "]}";
  return out;
}

}  // namespace detail

std::string export_segments_json(const control::Path& path, std::string_view name) {
  detail::ProblemList problems;
  if (!detail::check_name(name, "name", problems)) {
    ImportResult result;
    problems.move_into(result);
    throw std::invalid_argument("export_segments_json: " + result.problems.front().message);
  }
  std::vector<detail::SegmentSpec> segments;
  segments.reserve(path.segments().size());
  for (const control::PathSegment& segment : path.segments()) {
    detail::SegmentSpec spec;
    if (const auto* line = std::get_if<control::LineSegment>(&segment)) {
      spec.start_m = line->start_m;
      spec.end_m = line->end_m;
    } else {
      const auto& arc = std::get<control::ArcSegment>(segment);
      spec.arc = true;
      spec.center_m = arc.center_m;
      spec.radius_m = arc.radius_m;
      spec.start_angle_deg = control::rad_to_deg(arc.start_angle_rad);
      // Imports accept -360..360 deg; remainder() is exact.
      if (std::abs(spec.start_angle_deg) > 360.0) {
        spec.start_angle_deg = std::remainder(spec.start_angle_deg, 360.0);
      }
      spec.sweep_deg = control::rad_to_deg(arc.sweep_rad);
    }
    segments.push_back(spec);
  }
  return detail::canonical_segments(name, path.closed(), segments);
}

}  // namespace hitch::trajectory

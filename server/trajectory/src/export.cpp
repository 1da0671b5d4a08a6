// The point exporters (export.hpp): sampling a path, and JSON points, CSV and GeoJSON text.

#include "hitch/trajectory/export.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <variant>

#include "canonical.hpp"
#include "hitch/trajectory/import.hpp"

namespace hitch::trajectory {
namespace {

void require_name(std::string_view name, std::string_view function) {
  detail::ProblemList problems;
  if (detail::check_name(name, "name", problems)) return;
  ImportResult result;
  problems.move_into(result);
  throw std::invalid_argument(std::string(function) + ": " + result.problems.front().message);
}

void require_finite(const std::vector<Eigen::Vector2d>& points_m, std::string_view function) {
  for (std::size_t i = 0; i < points_m.size(); ++i) {
    if (!points_m[i].allFinite()) {
      throw std::invalid_argument(std::string(function) + ": point " + std::to_string(i) +
                                  " is not finite");
    }
  }
}

/// [lon, lat] of every point about `origin`.
std::vector<vio::GeodeticPoint> to_wgs84(const std::vector<Eigen::Vector2d>& points_m,
                                         const vio::GeodeticPoint& origin,
                                         std::string_view function) {
  const vio::FieldFrame frame(origin);  // throws std::invalid_argument for a bad origin
  std::vector<vio::GeodeticPoint> out;
  out.reserve(points_m.size());
  for (std::size_t i = 0; i < points_m.size(); ++i) {
    const auto geo = frame.to_geodetic(vio::EastNorth{points_m[i].x(), points_m[i].y()});
    if (!geo) {
      throw std::invalid_argument(std::string(function) + ": point " + std::to_string(i) +
                                  " cannot be converted to WGS84 (more than 1000 km away)");
    }
    out.push_back(*geo);
  }
  return out;
}

std::string comment_line(std::string_view name) { return "# " + std::string(name) + "\n"; }

}  // namespace

std::vector<Eigen::Vector2d> sample_path(const control::Path& path, double max_arc_spacing_m) {
  if (!std::isfinite(max_arc_spacing_m) || !(max_arc_spacing_m > 0.0)) {
    throw std::invalid_argument("sample_path: max_arc_spacing_m must be finite and > 0");
  }
  std::vector<Eigen::Vector2d> points;
  for (const control::PathSegment& segment : path.segments()) {
    if (const auto* line = std::get_if<control::LineSegment>(&segment)) {
      points.push_back(line->start_m);
      continue;
    }
    const auto& arc = std::get<control::ArcSegment>(segment);
    const double length_m = arc.radius_m * std::abs(arc.sweep_rad);
    const auto steps = static_cast<std::size_t>(std::ceil(length_m / max_arc_spacing_m));
    for (std::size_t k = 0; k < steps; ++k) {
      const double a =
          arc.start_angle_rad + arc.sweep_rad * static_cast<double>(k) / static_cast<double>(steps);
      points.push_back(arc.center_m + arc.radius_m * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
  }
  if (!path.closed()) {
    const control::PathSegment& last = path.segments().back();
    if (const auto* line = std::get_if<control::LineSegment>(&last)) {
      points.push_back(line->end_m);
    } else {
      const auto& arc = std::get<control::ArcSegment>(last);
      const double a = arc.start_angle_rad + arc.sweep_rad;
      points.push_back(arc.center_m + arc.radius_m * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
  }
  return points;
}

std::string export_points_json(const std::vector<Eigen::Vector2d>& points_m, bool closed,
                               std::string_view name) {
  require_name(name, "export_points_json");
  require_finite(points_m, "export_points_json");
  return detail::canonical_points(name, closed, points_m);
}

std::string export_csv_field(const std::vector<Eigen::Vector2d>& points_m, std::string_view name) {
  require_name(name, "export_csv_field");
  require_finite(points_m, "export_csv_field");
  std::string out = comment_line(name) + "x_m,y_m\n";
  for (const Eigen::Vector2d& p : points_m) {
    detail::append_shortest(out, p.x());
    out += ',';
    detail::append_shortest(out, p.y());
    out += '\n';
  }
  return out;
}

std::string export_csv_wgs84(const std::vector<Eigen::Vector2d>& points_m, std::string_view name,
                             const vio::GeodeticPoint& origin) {
  require_name(name, "export_csv_wgs84");
  require_finite(points_m, "export_csv_wgs84");
  std::string out = comment_line(name) + "lon_deg,lat_deg\n";
  for (const vio::GeodeticPoint& g : to_wgs84(points_m, origin, "export_csv_wgs84")) {
    detail::append_shortest(out, g.longitude_deg);
    out += ',';
    detail::append_shortest(out, g.latitude_deg);
    out += '\n';
  }
  return out;
}

std::string export_geojson(const std::vector<Eigen::Vector2d>& points_m, bool closed,
                           std::string_view name, const vio::GeodeticPoint& origin) {
  require_name(name, "export_geojson");
  require_finite(points_m, "export_geojson");
  std::vector<vio::GeodeticPoint> positions = to_wgs84(points_m, origin, "export_geojson");
  if (closed && !positions.empty()) positions.push_back(positions.front());
  std::string out = R"({"type":"Feature","properties":{"name":)";
  out += nlohmann::json(std::string(name))
             .dump(-1, ' ', /*ensure_ascii=*/false, nlohmann::json::error_handler_t::replace);
  out += closed ? R"(,"closed":true})" : R"(,"closed":false})";
  out += R"(,"geometry":{"type":"LineString","coordinates":[)";
  for (std::size_t i = 0; i < positions.size(); ++i) {
    if (i > 0) out += ',';
    out += '[';
    detail::append_shortest(out, positions[i].longitude_deg);
    out += ',';
    detail::append_shortest(out, positions[i].latitude_deg);
    out += ']';
  }
  out += "]}}";
  return out;
}

}  // namespace hitch::trajectory

#pragma once
/// \file
/// Writing a path in the point upload formats (docs/trajectories.md): the inverse of the
/// importer for point trajectories. export_segments_json (import.hpp) writes segments.
///
/// Every number is written in its shortest round-trip form, so that importing a file gives back
/// the same field coordinates (within 1e-9 m through WGS84, vio::FieldFrame's round trip).

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "hitch/control/path/path.hpp"
#include "hitch/vio/geodesy.hpp"

namespace hitch::trajectory {

/// Points of a path for a point upload, field metres: the start of every segment, each arc
/// divided into ceil(length / max_arc_spacing_m) equal steps, and the end of the last segment
/// for an open path (a closed path does not repeat its start). Lines are given by their ends
/// only. The points are computed from the segments themselves, so they lie on the path.
/// Throws std::invalid_argument unless max_arc_spacing_m is finite and > 0.
[[nodiscard]] std::vector<Eigen::Vector2d> sample_path(const control::Path& path,
                                                       double max_arc_spacing_m);

/// The kJsonPoints text of a polyline in field metres, in the canonical form
/// ({"name":..,"closed":..,"points":[[x,y],...]}): importing it gives back these points and a
/// canonical_json identical to this text. Throws std::invalid_argument for a name that
/// check_name refuses (control characters, not UTF-8, empty or longer than kMaxNameBytes) or a
/// point that is not finite.
[[nodiscard]] std::string export_points_json(const std::vector<Eigen::Vector2d>& points_m,
                                             bool closed, std::string_view name);

/// CSV in field metres: a comment line "# <name>", the header "x_m,y_m", one point a line, "\n"
/// line ends. CSV carries no closedness: give it with the upload (closed_hint). Throws as
/// export_points_json.
[[nodiscard]] std::string export_csv_field(const std::vector<Eigen::Vector2d>& points_m,
                                           std::string_view name);

/// CSV in WGS84: "# <name>", the header "lon_deg,lat_deg", one point a line, converted about
/// `origin` with vio::FieldFrame. Throws as export_points_json, and for an origin that
/// vio::FieldFrame refuses or a point it cannot convert (more than 1000 km away).
[[nodiscard]] std::string export_csv_wgs84(const std::vector<Eigen::Vector2d>& points_m,
                                           std::string_view name, const vio::GeodeticPoint& origin);

/// GeoJSON (RFC 7946): a Feature with properties {"name", "closed"} and a LineString geometry
/// of [lon, lat] positions about `origin`; a closed polyline repeats its first position at the
/// end, as a ring does. Throws as export_csv_wgs84.
[[nodiscard]] std::string export_geojson(const std::vector<Eigen::Vector2d>& points_m, bool closed,
                                         std::string_view name, const vio::GeodeticPoint& origin);

}  // namespace hitch::trajectory

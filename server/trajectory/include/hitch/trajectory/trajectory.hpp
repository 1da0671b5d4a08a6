#pragma once
/// \file
/// What an import produces: an accepted Trajectory, or the Problems that rejected it.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hitch/control/path/path.hpp"

namespace hitch::trajectory {

/// The upload formats (docs/trajectories.md).
enum class Format : std::uint8_t {
  kJsonSegments,  ///< {"name", "closed", "segments": [line | arc, ...]} in field metres.
  kJsonPoints,    ///< {"name", "closed", "frame"?, "points": [[x, y], ...]}.
  kCsv,           ///< Header x_m,y_m | lon_deg,lat_deg | lat_deg,lon_deg; one point a line.
  kGeoJson,       ///< A LineString (bare, in a Feature, or a one-feature FeatureCollection).
};

/// Stable lower-case name: "json_segments", "json_points", "csv", "geojson".
[[nodiscard]] std::string_view format_name(Format format) noexcept;
/// Inverse of format_name (exact match); nullopt for anything else.
[[nodiscard]] std::optional<Format> format_from_name(std::string_view name) noexcept;

/// One reason for rejecting an upload.
struct Problem {
  /// Stable machine-readable code: bad_options, bad_json, bad_csv, bad_value, missing_field,
  /// unknown_field, not_finite, unsupported_geometry, too_few_points, too_many_points,
  /// too_few_segments, too_many_segments, too_large, too_close, out_of_field, discontinuous,
  /// kink, curvature_too_high, internal (docs/trajectories.md lists what each means).
  std::string code;
  /// Human-readable, naming the point/segment/line and the numbers involved, e.g.
  /// "segment 1 (arc), radius 1.50 m: curvature 0.667 1/m exceeds 0.500 1/m (radius 1.50 m <
  /// 2.00 m, the tractor steers at most 35 deg at 1.4 m wheelbase)".
  std::string message;
  /// The point or segment concerned, 0-based in the upload's own order, if any.
  std::optional<std::size_t> index;
  /// The line of the body concerned, 1-based, if known (CSV rows; JSON syntax errors).
  std::optional<std::size_t> line;
};

/// An accepted upload, ready to be stored and activated. Immutable once built.
struct Trajectory {
  std::string name;                            ///< From the body, else the name hint.
  bool closed = false;                         ///< True: a loop (arc length wraps).
  Format source_format = Format::kJsonPoints;  ///< The format it was uploaded in.
  /// The path the controllers follow, in field metres (shared with the runtime).
  std::shared_ptr<const control::Path> path;
  /// A polyline through the path for display, field metres, <= kMaxPreviewPoints points;
  /// a closed path's preview repeats its first point at the end.
  std::vector<Eigen::Vector2d> preview_m;
  /// The normalised definition in field metres: a compact JSON text that is itself a valid
  /// kJsonSegments or kJsonPoints upload, with fixed key order and shortest round-trip numbers,
  /// so that the same trajectory always gives the same bytes (and hash). See
  /// docs/trajectories.md, "Canonical form".
  std::string canonical_json;
  double length_m = 0.0;  ///< path->length_m(), m.
  /// Largest curvature the path needs, 1/m: of its arcs, and of its vertices and joints by the
  /// vertex rule (docs/trajectories.md, "Vertices").
  double max_abs_curvature_per_m = 0.0;
  std::size_t element_count = 0;  ///< Points (after dropping a repeated start) or segments.
};

/// The outcome of import_trajectory: exactly one of trajectory and problems is set/non-empty.
struct ImportResult {
  std::optional<Trajectory> trajectory;  ///< Set when the upload was accepted.
  std::vector<Problem> problems;         ///< At most kMaxProblems, most fundamental first.
  std::size_t omitted_problems = 0;      ///< Further problems found but not listed.

  [[nodiscard]] bool ok() const noexcept { return trajectory.has_value(); }
};

}  // namespace hitch::trajectory

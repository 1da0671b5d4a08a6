#pragma once
/// \file
/// Limits applied to every uploaded trajectory (docs/trajectories.md, "Limits and why").

#include <cstddef>
#include <string>

#include "hitch/control/types.hpp"
#include "hitch/vio/geodesy.hpp"

namespace hitch::trajectory {

/// tan(35 deg) / 1.4 m = 0.50015 1/m (radius 2.0 m): the tightest curvature the tractor can
/// steer (the paper's bound |delta_t| <= 35 deg and wheelbase L_t = 1.4 m). Equal to
/// ImportOptions::for_vehicle({}, {}).max_curvature_per_m.
inline constexpr double kTractorMaxCurvaturePerM = 0.5001482415783641;

/// Segments must join within this distance, m (the tolerance of control::Path::from_segments).
inline constexpr double kSegmentJoinTolerance_m = 1e-6;

/// Largest accepted JSON nesting depth (objects and arrays). GeoJSON needs 6.
inline constexpr std::size_t kMaxJsonDepth = 32;

/// Most problems one import reports; the rest are only counted (ImportResult::omitted_problems).
inline constexpr std::size_t kMaxProblems = 20;

/// Most points of Trajectory::preview_m.
inline constexpr std::size_t kMaxPreviewPoints = 2000;

/// Longest accepted trajectory name, bytes of UTF-8.
inline constexpr std::size_t kMaxNameBytes = 200;

/// Limits of an import. Positions are field metres east/north of field_origin.
struct ImportOptions {
  /// WGS84 origin of the field frame: WGS84 uploads are converted about it (vio::FieldFrame).
  vio::GeodeticPoint field_origin = vio::kDefaultFieldOrigin;
  /// Least distance between consecutive points, and least length of a segment, m. Duplicated
  /// GNSS fixes give zero-length edges, and points closer than this are mostly noise.
  double min_spacing_m = 0.05;
  /// Most points of a point trajectory (JSON points, CSV, GeoJSON).
  std::size_t max_points = 100000;
  /// Most segments of a segment trajectory.
  std::size_t max_segments = 10000;
  /// Largest |curvature| accepted anywhere on the path, 1/m (default: the tractor's limit): of
  /// arcs, 1 / radius; of polyline vertices and segment joints, the curvature that rounding or
  /// following them takes (docs/trajectories.md, "Vertices"): for a turn theta between legs
  /// cut to the shorter length l, at most 1 / (l / (2 tan(theta / 2)) + min(shape_tolerance_m,
  /// (l / 2) tan(theta / 4))), less where a fitted circle follows the points.
  double max_curvature_per_m = kTractorMaxCurvaturePerM;
  /// How far the points of a polyline may lie from the straight legs or the fitted circle that
  /// judge a vertex, m, and how far outside its legs the rounding of a vertex may pass. Well
  /// above the rounding of WGS84 coordinates to 1e-7 deg (+-0.006 m) and the noise of RTK
  /// positions (0.01-0.02 m), and well below how closely the vehicle follows a path, so that
  /// the verdict depends on neither. 0 judges every vertex by its own two edges.
  double shape_tolerance_m = 0.05;
  /// Why max_curvature_per_m is what it is; quoted in curvature_too_high messages.
  std::string curvature_limit_reason = "the tractor steers at most 35 deg at 1.4 m wheelbase";
  /// Largest angle between the end tangent of one segment and the start tangent of the next,
  /// deg: a corner between segments has unbounded curvature (problem "kink").
  double max_joint_angle_deg = 1.0;
  /// Every point of the path (arcs included) must lie within this distance of the field
  /// origin, m (problem "out_of_field").
  double max_extent_m = 5000.0;
  /// Largest |number| accepted as a field coordinate or radius, m, checked before any geometry
  /// so that no product of coordinates overflows (problem "bad_value"). >= max_extent_m.
  double max_coordinate_abs_m = 1.0e6;

  /// The options for a vehicle: max_curvature_per_m = tan(steering.tractor_max_rad) /
  /// geometry.tractor_wheelbase_m and the matching curvature_limit_reason.
  /// Throws std::invalid_argument unless 0 < tractor_max_rad < pi/2 and the wheelbase is > 0.
  static ImportOptions for_vehicle(const control::VehicleGeometry& geometry,
                                   const control::SteeringLimits& steering);

  /// Throws std::invalid_argument naming the field unless: the origin is accepted by
  /// vio::FieldFrame; min_spacing_m, max_curvature_per_m, max_extent_m and max_coordinate_abs_m
  /// are finite and > 0; max_coordinate_abs_m >= max_extent_m; 0 <= shape_tolerance_m <= 0.5;
  /// 0 < max_joint_angle_deg < 180;
  /// 2 <= max_points <= 10^7; 1 <= max_segments <= 10^6.
  void validate() const;
};

}  // namespace hitch::trajectory

#pragma once
/// \file
/// Reference paths made of lines and circular arcs, in the local east/north frame: positions in
/// metres, angles in radians counter-clockwise from east, arc length s in metres measured from the
/// start of the first segment. Curvature is signed: + turns left.

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <variant>
#include <vector>

#include "hitch/control/types.hpp"

namespace hitch::control {

/// A straight segment from start_m to end_m (metres). Its length must be > 0.
struct LineSegment {
  Eigen::Vector2d start_m = Eigen::Vector2d::Zero();  ///< First point, m.
  Eigen::Vector2d end_m = Eigen::Vector2d::Zero();    ///< Last point, m.
};

/// A circular arc. Points are center_m + radius_m * (cos phi, sin phi) for phi from
/// start_angle_rad to start_angle_rad + sweep_rad. Length radius_m * |sweep_rad|.
struct ArcSegment {
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();  ///< Circle centre, m.
  double radius_m = 1.0;                               ///< Circle radius, m, > 0.
  double start_angle_rad = 0.0;  ///< Polar angle of the first point about the centre, rad.
  double sweep_rad = 0.0;        ///< Signed swept angle, rad: + counter-clockwise (left turn),
                                 ///< - clockwise. 0 < |sweep_rad| <= 2 pi.
};

/// One piece of a path.
using PathSegment = std::variant<LineSegment, ArcSegment>;

/// A point of a path.
struct PathPoint {
  double s_m = 0.0;              ///< Arc length of the point, m, in [0, length].
  double x_m = 0.0;              ///< East position, m.
  double y_m = 0.0;              ///< North position, m.
  double tangent_rad = 0.0;      ///< Direction of travel, rad, wrapped to (-pi, pi].
  double curvature_per_m = 0.0;  ///< Signed curvature, 1/m: + left turn, 0 on lines.
};

/// The foot of a query point on a path.
struct PathProjection {
  double s_m = 0.0;         ///< Arc length of the foot, m, in [0, length) on closed paths.
  double distance_m = 0.0;  ///< Euclidean distance from the query point to the foot, m, >= 0.
  /// Signed offset, m, of the query point along the path's left normal at the foot (+ = left
  /// of the path). Equals +-distance_m unless the foot is an end point of an open path.
  double lateral_m = 0.0;
  PathPoint point;  ///< The foot itself.
};

/// An immutable, validated path: a sequence of continuous lines and arcs, open or closed.
/// Build it with from_segments(), from_polyline(), PathBuilder or make_figure_eight().
/// All query methods are const, allocation-free and noexcept; a Path may be shared by threads.
class Path {
 public:
  /// Validates: >= 1 segment, all numbers finite, line length > 0, radius > 0,
  /// 0 < |sweep| <= 2 pi, segments continuous (the end of one within 1e-6 m of the start of the
  /// next; for closed paths also last -> first). Lines have zero curvature, arcs
  /// sign(sweep) / radius. Throws std::invalid_argument naming the segment index and the reason.
  static Path from_segments(std::vector<PathSegment> segments, bool closed);

  /// Polyline through points_m (metres). Needs >= 2 points (>= 3 for closed), all finite, each
  /// at least min_spacing_m (m, > 0) from the previous one; otherwise std::invalid_argument
  /// naming the point index. A closed polyline may repeat its first point at the end (as GeoJSON
  /// rings do); that repeated point is dropped. Position is piecewise linear and the tangent is
  /// the segment direction. The curvature at a vertex is the signed Menger curvature of the vertex
  /// and its two neighbours, 2 cross(b - a, c - a) / (|b - a| |c - b| |c - a|), linearly
  /// interpolated along each segment; the end vertices of an open polyline take the value of
  /// their neighbouring vertex (0 for a two-point line).
  static Path from_polyline(const std::vector<Eigen::Vector2d>& points_m, bool closed,
                            double min_spacing_m = 0.01);

  /// Total arc length, m, > 0.
  [[nodiscard]] double length_m() const noexcept { return length_m_; }
  /// True if the last segment ends at the start of the first one (arc length wraps).
  [[nodiscard]] bool closed() const noexcept { return closed_; }

  /// Point at arc length s_m (m). Wraps modulo length for closed paths, clamps to
  /// [0, length] for open ones; a non-finite s_m is treated as 0. O(log segments).
  [[nodiscard]] PathPoint at(double s_m) const noexcept;

  /// Point at arc length s_m (m), with the ends of an open path continued straight: beyond the
  /// end (s_m > length) the point lies on the end's tangent line, s_m - length metres past the
  /// end point, with the end's tangent and zero curvature (before the start likewise, on the
  /// start's tangent line); point.s_m is s_m itself, unclamped. Closed paths: as at(). A
  /// non-finite s_m is treated as 0. The horizon reference places its points with it, so that
  /// near the end of an open path they run on along the last heading instead of piling up on
  /// the end point (a pile-up asks the NMPC to stay at one point while moving at v, which it
  /// can only do by circling around it). O(log segments).
  [[nodiscard]] PathPoint at_extended(double s_m) const noexcept;

  /// Arc length s_m (m) mapped into the path's domain: modulo length into [0, length) for closed
  /// paths, clamped to [0, length] for open ones. Non-finite input gives 0.
  [[nodiscard]] double wrap_s(double s_m) const noexcept;

  /// Global nearest point to (x_m, y_m) (metres), over every segment: O(segments). Use it for
  /// initialisation; ties go to the lowest arc length.
  [[nodiscard]] PathProjection project(double x_m, double y_m) const noexcept;

  /// Nearest point to (x_m, y_m) (metres) among the points whose tangent is within 90 deg of
  /// yaw_rad (rad, the body's heading: cos(tangent - yaw_rad) >= 0), over the whole path:
  /// O(segments), allocation-free. This is how a body (re)acquires the path: next to two passes
  /// of a field pattern, or near the figure-8's crossing, it projects onto the one it drives
  /// along, never onto a pass or a far end that runs the other way (the plain project() picks
  /// whichever is nearest). On an arc the admissible points form at most two sub-arcs (a half
  /// circle of tangents intersected with the sweep), searched like project_near's windows. Ties
  /// go to the lowest arc length. nullopt when no point of the path is within 90 deg of yaw_rad
  /// (e.g. a straight path and a vehicle facing the other way) or yaw_rad is not finite.
  [[nodiscard]] std::optional<PathProjection> project_heading_aware(double x_m, double y_m,
                                                                    double yaw_rad) const noexcept;

  /// Nearest point to (x_m, y_m) restricted to arc lengths in
  /// [s_hint_m - window_back_m, s_hint_m + window_ahead_m] (metres; negative windows count as 0).
  /// The window wraps on closed paths (a window of at least the lap length is a global search)
  /// and is clipped to [0, length] on open ones. Only segments overlapping the window are visited:
  /// O(log segments + segments in the window). This is what keeps a body on its own branch at the
  /// figure-8's self-crossing. A non-finite hint falls back to project().
  [[nodiscard]] PathProjection project_near(double x_m, double y_m, double s_hint_m,
                                            double window_back_m,
                                            double window_ahead_m) const noexcept;

  /// The segments, in order. Polyline paths hold one LineSegment per polyline edge.
  [[nodiscard]] const std::vector<PathSegment>& segments() const noexcept { return segments_; }

  /// Arc length at which segment `index` starts, m. Precondition: index < segments().size().
  [[nodiscard]] double segment_start_s_m(std::size_t index) const noexcept {
    return info_[index].s_start_m;
  }

 private:
  /// Per-segment data derived once at construction.
  struct SegmentInfo {
    double s_start_m = 0.0;                  ///< Arc length at the segment start, m.
    double length_m = 0.0;                   ///< Segment length, m.
    double curvature_start_per_m = 0.0;      ///< Signed curvature at the start, 1/m.
    double curvature_end_per_m = 0.0;        ///< Signed curvature at the end, 1/m.
    Eigen::Vector2d direction = {1.0, 0.0};  ///< Unit direction (lines only).
    double tangent_rad = 0.0;                ///< Direction angle (lines only), rad.
  };

  Path(std::vector<PathSegment> segments, std::vector<SegmentInfo> info, bool closed);

  /// Best candidate of a projection search.
  struct Candidate {
    double distance_sq_m2 = 0.0;  ///< Squared distance to the query point, m^2.
    std::size_t index = 0;        ///< Segment index.
    double u_m = 0.0;             ///< Arc length within the segment, m.
    bool found = false;           ///< False until a first candidate was seen.
  };

  std::size_t segment_index(double s_m) const noexcept;
  PathPoint evaluate(std::size_t index, double u_m) const noexcept;
  void project_segment(std::size_t index, const Eigen::Vector2d& p, double u_lo_m, double u_hi_m,
                       Candidate& best) const noexcept;
  void project_range(const Eigen::Vector2d& p, double s_lo_m, double s_hi_m,
                     Candidate& best) const noexcept;
  PathProjection finish(const Eigen::Vector2d& p, const Candidate& best) const noexcept;

  std::vector<PathSegment> segments_;
  std::vector<SegmentInfo> info_;
  double length_m_ = 0.0;
  bool closed_ = false;
};

/// Turtle-style path builder, starting from a pose (position m, heading rad):
///   Path p = PathBuilder(Pose2{0, 0, 0}).line(10.0).arc(5.0, kPi / 2).line(3.0).build(false);
/// Each call appends a segment tangent to the current heading. Not for the control step.
class PathBuilder {
 public:
  /// Starts at `start` (x_m, y_m in metres, yaw_rad heading).
  explicit PathBuilder(const Pose2& start) : pose_(start) {}

  /// Appends a straight of length_m (m, finite, > 0) along the current heading.
  /// Throws std::invalid_argument otherwise.
  PathBuilder& line(double length_m);

  /// Appends an arc of radius_m (m, finite, > 0) turning by sweep_rad (rad, signed: + left,
  /// 0 < |sweep_rad| <= 2 pi). Throws std::invalid_argument otherwise.
  PathBuilder& arc(double radius_m, double sweep_rad);

  /// The pose at the end of the last appended segment (heading not wrapped).
  [[nodiscard]] const Pose2& pose() const noexcept { return pose_; }

  /// Builds the path through Path::from_segments (so closed paths must end within 1e-6 m of the
  /// start). Throws std::invalid_argument as from_segments does.
  [[nodiscard]] Path build(bool closed) const;

 private:
  Pose2 pose_;
  std::vector<PathSegment> segments_;
};

}  // namespace hitch::control

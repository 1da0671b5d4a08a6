#include "hitch/control/path/path.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace hitch::control {
namespace {

constexpr double kTwoPi = 2.0 * kPi;
constexpr double kContinuityTolerance_m = 1e-6;
constexpr double kSweepTolerance_rad = 1e-9;

/// Wraps an angle to (-pi, pi].
double wrap_angle(double angle_rad) noexcept {
  double wrapped = std::remainder(angle_rad, kTwoPi);
  if (wrapped <= -kPi) wrapped += kTwoPi;
  return wrapped;
}

bool finite(const Eigen::Vector2d& v) noexcept {
  return std::isfinite(v.x()) && std::isfinite(v.y());
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) noexcept {
  return a.x() * b.y() - a.y() * b.x();
}

double arc_sign(const ArcSegment& arc) noexcept { return arc.sweep_rad > 0.0 ? 1.0 : -1.0; }

Eigen::Vector2d arc_point(const ArcSegment& arc, double angle_rad) noexcept {
  return arc.center_m + arc.radius_m * Eigen::Vector2d(std::cos(angle_rad), std::sin(angle_rad));
}

Eigen::Vector2d start_point(const PathSegment& segment) noexcept {
  if (const auto* line = std::get_if<LineSegment>(&segment)) return line->start_m;
  const auto& arc = std::get<ArcSegment>(segment);
  return arc_point(arc, arc.start_angle_rad);
}

Eigen::Vector2d end_point(const PathSegment& segment) noexcept {
  if (const auto* line = std::get_if<LineSegment>(&segment)) return line->end_m;
  const auto& arc = std::get<ArcSegment>(segment);
  return arc_point(arc, arc.start_angle_rad + arc.sweep_rad);
}

std::string segment_name(std::size_t index) { return "segment " + std::to_string(index); }

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw std::invalid_argument(where + ": " + what);
}

/// Checks one segment's own numbers; throws naming the segment index.
void validate_segment(const PathSegment& segment, std::size_t index) {
  const std::string where = "Path::from_segments";
  if (const auto* line = std::get_if<LineSegment>(&segment)) {
    if (!finite(line->start_m) || !finite(line->end_m)) {
      fail(where, segment_name(index) + " (line) has a non-finite coordinate");
    }
    if (!((line->end_m - line->start_m).norm() > 0.0)) {
      fail(where, segment_name(index) + " (line) has zero length");
    }
    return;
  }
  const auto& arc = std::get<ArcSegment>(segment);
  if (!finite(arc.center_m) || !std::isfinite(arc.radius_m) ||
      !std::isfinite(arc.start_angle_rad) || !std::isfinite(arc.sweep_rad)) {
    fail(where, segment_name(index) + " (arc) has a non-finite number");
  }
  if (!(arc.radius_m > 0.0)) {
    fail(where, segment_name(index) + " (arc) radius_m must be > 0 (got " +
                    std::to_string(arc.radius_m) + ")");
  }
  if (arc.sweep_rad == 0.0) fail(where, segment_name(index) + " (arc) has zero sweep_rad");
  if (std::abs(arc.sweep_rad) > kTwoPi + kSweepTolerance_rad) {
    fail(where, segment_name(index) + " (arc) |sweep_rad| exceeds 2 pi (got " +
                    std::to_string(arc.sweep_rad) + ")");
  }
}

/// Signed Menger curvature of a, b, c (1/m): + when a -> b -> c turns left. 0 if degenerate.
double menger_curvature(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                        const Eigen::Vector2d& c) noexcept {
  const double denominator = (b - a).norm() * (c - b).norm() * (c - a).norm();
  if (!(denominator > 0.0)) return 0.0;
  return 2.0 * cross(b - a, c - a) / denominator;
}

}  // namespace

Path::Path(std::vector<PathSegment> segments, std::vector<SegmentInfo> info, bool closed)
    : segments_(std::move(segments)), info_(std::move(info)), closed_(closed) {
  double s_m = 0.0;
  for (std::size_t i = 0; i < segments_.size(); ++i) {
    SegmentInfo& seg = info_[i];
    seg.s_start_m = s_m;
    if (const auto* line = std::get_if<LineSegment>(&segments_[i])) {
      const Eigen::Vector2d delta = line->end_m - line->start_m;
      seg.length_m = delta.norm();
      seg.direction = delta / seg.length_m;
      seg.tangent_rad = std::atan2(delta.y(), delta.x());
    } else {
      const auto& arc = std::get<ArcSegment>(segments_[i]);
      seg.length_m = arc.radius_m * std::abs(arc.sweep_rad);
    }
    s_m += seg.length_m;
  }
  length_m_ = s_m;
}

Path Path::from_segments(std::vector<PathSegment> segments, bool closed) {
  if (segments.empty()) fail("Path::from_segments", "needs at least one segment (got 0)");
  std::vector<SegmentInfo> info(segments.size());
  for (std::size_t i = 0; i < segments.size(); ++i) {
    validate_segment(segments[i], i);
    if (const auto* arc = std::get_if<ArcSegment>(&segments[i])) {
      info[i].curvature_start_per_m = arc_sign(*arc) / arc->radius_m;
      info[i].curvature_end_per_m = info[i].curvature_start_per_m;
    }
  }
  const std::size_t n = segments.size();
  const std::size_t joints = closed ? n : n - 1;
  for (std::size_t i = 0; i < joints; ++i) {
    const std::size_t next = (i + 1) % n;
    const double gap_m = (start_point(segments[next]) - end_point(segments[i])).norm();
    if (!(gap_m <= kContinuityTolerance_m)) {
      fail("Path::from_segments", segment_name(next) + " starts " + std::to_string(gap_m) +
                                      " m from the end of " + segment_name(i) +
                                      (next == 0 ? " (closing the loop)" : "") +
                                      "; the tolerance is 1e-6 m");
    }
  }
  return Path(std::move(segments), std::move(info), closed);
}

Path Path::from_polyline(const std::vector<Eigen::Vector2d>& points_m, bool closed,
                         double min_spacing_m) {
  const std::string where = "Path::from_polyline";
  if (!std::isfinite(min_spacing_m) || !(min_spacing_m > 0.0)) {
    fail(where, "min_spacing_m must be finite and > 0 (got " + std::to_string(min_spacing_m) + ")");
  }
  if (points_m.size() < 2) {
    fail(where, "needs at least 2 points (got " + std::to_string(points_m.size()) + ")");
  }
  for (std::size_t i = 0; i < points_m.size(); ++i) {
    if (!finite(points_m[i])) fail(where, "point " + std::to_string(i) + " is not finite");
  }
  for (std::size_t i = 1; i < points_m.size(); ++i) {
    const double spacing_m = (points_m[i] - points_m[i - 1]).norm();
    if (spacing_m < min_spacing_m) {
      fail(where, "point " + std::to_string(i) + " is " + std::to_string(spacing_m) +
                      " m from point " + std::to_string(i - 1) + " (min_spacing_m " +
                      std::to_string(min_spacing_m) + ")");
    }
  }
  std::size_t m = points_m.size();
  if (closed && (points_m[m - 1] - points_m[0]).norm() < min_spacing_m) --m;  // repeated start
  if (closed && m < 3) {
    fail(where,
         "a closed polyline needs at least 3 distinct points (got " + std::to_string(m) + ")");
  }

  std::vector<double> curvature(m, 0.0);
  for (std::size_t i = 0; i < m; ++i) {
    if (!closed && (i == 0 || i + 1 == m)) continue;
    const std::size_t prev = (i + m - 1) % m;
    const std::size_t next = (i + 1) % m;
    curvature[i] = menger_curvature(points_m[prev], points_m[i], points_m[next]);
  }
  if (!closed && m >= 3) {
    curvature[0] = curvature[1];
    curvature[m - 1] = curvature[m - 2];
  }

  const std::size_t n = closed ? m : m - 1;
  std::vector<PathSegment> segments;
  std::vector<SegmentInfo> info(n);
  segments.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t next = (i + 1) % m;
    segments.emplace_back(LineSegment{points_m[i], points_m[next]});
    info[i].curvature_start_per_m = curvature[i];
    info[i].curvature_end_per_m = curvature[next];
  }
  return Path(std::move(segments), std::move(info), closed);
}

double Path::wrap_s(double s_m) const noexcept {
  if (!std::isfinite(s_m)) return 0.0;
  if (!closed_) return std::clamp(s_m, 0.0, length_m_);
  double wrapped = std::fmod(s_m, length_m_);
  if (wrapped < 0.0) wrapped += length_m_;
  if (wrapped >= length_m_) wrapped = 0.0;  // -tiny + length rounds up to length
  return wrapped;
}

std::size_t Path::segment_index(double s_m) const noexcept {
  const auto it =
      std::upper_bound(info_.begin(), info_.end(), s_m,
                       [](double s, const SegmentInfo& seg) { return s < seg.s_start_m; });
  if (it == info_.begin()) return 0;
  return static_cast<std::size_t>(it - info_.begin()) - 1;
}

PathPoint Path::evaluate(std::size_t index, double u_m) const noexcept {
  const SegmentInfo& seg = info_[index];
  PathPoint point;
  point.s_m = seg.s_start_m + u_m;
  if (const auto* line = std::get_if<LineSegment>(&segments_[index])) {
    const Eigen::Vector2d position = line->start_m + u_m * seg.direction;
    point.x_m = position.x();
    point.y_m = position.y();
    point.tangent_rad = seg.tangent_rad;
    point.curvature_per_m =
        seg.curvature_start_per_m +
        (seg.curvature_end_per_m - seg.curvature_start_per_m) * (u_m / seg.length_m);
    return point;
  }
  const auto& arc = std::get<ArcSegment>(segments_[index]);
  const double sign = arc_sign(arc);
  const double angle_rad = arc.start_angle_rad + sign * u_m / arc.radius_m;
  const Eigen::Vector2d position = arc_point(arc, angle_rad);
  point.x_m = position.x();
  point.y_m = position.y();
  point.tangent_rad = wrap_angle(angle_rad + sign * 0.5 * kPi);
  point.curvature_per_m = seg.curvature_start_per_m;
  return point;
}

PathPoint Path::at(double s_m) const noexcept {
  const double s = wrap_s(s_m);
  const std::size_t index = segment_index(s);
  const double u_m = std::clamp(s - info_[index].s_start_m, 0.0, info_[index].length_m);
  PathPoint point = evaluate(index, u_m);
  point.s_m = s;
  return point;
}

PathPoint Path::at_extended(double s_m) const noexcept {
  if (closed_ || !std::isfinite(s_m) || (s_m >= 0.0 && s_m <= length_m_)) return at(s_m);
  const bool past_end = s_m > length_m_;
  PathPoint point = at(past_end ? length_m_ : 0.0);
  const double beyond_m = past_end ? s_m - length_m_ : s_m;  // > 0 past the end, < 0 before
  point.x_m += beyond_m * std::cos(point.tangent_rad);
  point.y_m += beyond_m * std::sin(point.tangent_rad);
  point.s_m = s_m;
  point.curvature_per_m = 0.0;
  return point;
}

void Path::project_segment(std::size_t index, const Eigen::Vector2d& p, double u_lo_m,
                           double u_hi_m, Candidate& best) const noexcept {
  const auto consider = [&](const Eigen::Vector2d& foot, double u_m) {
    const double d2 = (p - foot).squaredNorm();
    if (!best.found || d2 < best.distance_sq_m2) best = Candidate{d2, index, u_m, true};
  };
  if (const auto* line = std::get_if<LineSegment>(&segments_[index])) {
    const Eigen::Vector2d& direction = info_[index].direction;
    const double u_m = std::clamp((p - line->start_m).dot(direction), u_lo_m, u_hi_m);
    consider(line->start_m + u_m * direction, u_m);
    return;
  }
  const auto& arc = std::get<ArcSegment>(segments_[index]);
  const double sign = arc_sign(arc);
  const auto foot_at = [&](double u_m) {
    return arc_point(arc, arc.start_angle_rad + sign * u_m / arc.radius_m);
  };
  // Endpoints first and the interior foot in between, so that ties go to the lowest s.
  consider(foot_at(u_lo_m), u_lo_m);
  const Eigen::Vector2d rel = p - arc.center_m;
  double delta_rad = std::fmod(sign * (std::atan2(rel.y(), rel.x()) - arc.start_angle_rad), kTwoPi);
  if (delta_rad < 0.0) delta_rad += kTwoPi;
  const double u_interior_m = delta_rad * arc.radius_m;
  if (u_interior_m > u_lo_m && u_interior_m < u_hi_m) consider(foot_at(u_interior_m), u_interior_m);
  if (u_hi_m > u_lo_m) consider(foot_at(u_hi_m), u_hi_m);
}

void Path::project_range(const Eigen::Vector2d& p, double s_lo_m, double s_hi_m,
                         Candidate& best) const noexcept {
  for (std::size_t i = segment_index(s_lo_m); i < info_.size(); ++i) {
    const SegmentInfo& seg = info_[i];
    if (seg.s_start_m > s_hi_m) break;
    const double u_lo_m = std::max(s_lo_m - seg.s_start_m, 0.0);
    const double u_hi_m = std::min(s_hi_m - seg.s_start_m, seg.length_m);
    if (u_lo_m <= u_hi_m) project_segment(i, p, u_lo_m, u_hi_m, best);
  }
}

PathProjection Path::finish(const Eigen::Vector2d& p, const Candidate& best) const noexcept {
  PathProjection projection;
  projection.point = evaluate(best.index, best.u_m);
  const bool at_open_end =
      !closed_ && ((best.index == 0 && best.u_m <= 0.0) ||
                   (best.index + 1 == info_.size() && best.u_m >= info_[best.index].length_m));
  projection.point.s_m = wrap_s(projection.point.s_m);
  projection.s_m = projection.point.s_m;
  const Eigen::Vector2d offset = p - Eigen::Vector2d(projection.point.x_m, projection.point.y_m);
  projection.distance_m = offset.norm();
  const Eigen::Vector2d tangent(std::cos(projection.point.tangent_rad),
                                std::sin(projection.point.tangent_rad));
  const double side_m = cross(tangent, offset);
  projection.lateral_m = at_open_end ? side_m : std::copysign(projection.distance_m, side_m);
  return projection;
}

PathProjection Path::project(double x_m, double y_m) const noexcept {
  const Eigen::Vector2d p(x_m, y_m);
  Candidate best;
  project_range(p, 0.0, length_m_, best);
  return finish(p, best);
}

std::optional<PathProjection> Path::project_heading_aware(double x_m, double y_m,
                                                          double yaw_rad) const noexcept {
  if (!std::isfinite(yaw_rad) || !std::isfinite(x_m) || !std::isfinite(y_m)) return std::nullopt;
  const Eigen::Vector2d p(x_m, y_m);
  Candidate best;
  for (std::size_t i = 0; i < segments_.size(); ++i) {
    const SegmentInfo& seg = info_[i];
    const auto* arc = std::get_if<ArcSegment>(&segments_[i]);
    if (arc == nullptr) {
      if (std::cos(seg.tangent_rad - yaw_rad) >= 0.0)
        project_segment(i, p, 0.0, seg.length_m, best);
      continue;
    }
    // With theta = u / r in [0, |sweep|] the tangent is start_angle + sign (theta + pi / 2); it
    // equals yaw_rad at theta_c = sign (yaw - start_angle) - pi / 2 (mod 2 pi), and is within
    // 90 deg of it for theta in [theta_c - pi / 2, theta_c + pi / 2] (mod 2 pi). Three copies of
    // that interval cover every theta of a sweep of at most 2 pi.
    const double sign = arc_sign(*arc);
    double theta_c = std::fmod(sign * (yaw_rad - arc->start_angle_rad) - 0.5 * kPi, kTwoPi);
    if (theta_c < 0.0) theta_c += kTwoPi;
    const double sweep = std::abs(arc->sweep_rad);
    for (int k = -1; k <= 1; ++k) {
      const double lo = std::max(0.0, theta_c + kTwoPi * k - 0.5 * kPi);
      const double hi = std::min(sweep, theta_c + kTwoPi * k + 0.5 * kPi);
      if (lo <= hi) {
        project_segment(i, p, lo * arc->radius_m, std::min(hi * arc->radius_m, seg.length_m), best);
      }
    }
  }
  if (!best.found) return std::nullopt;
  return finish(p, best);
}

PathProjection Path::project_near(double x_m, double y_m, double s_hint_m, double window_back_m,
                                  double window_ahead_m) const noexcept {
  if (!std::isfinite(s_hint_m)) return project(x_m, y_m);
  const Eigen::Vector2d p(x_m, y_m);
  const double back_m = std::max(0.0, window_back_m);  // NaN -> 0
  const double ahead_m = std::max(0.0, window_ahead_m);
  Candidate best;
  if (closed_) {
    if (back_m + ahead_m >= length_m_) return project(x_m, y_m);
    const double hint_m = wrap_s(s_hint_m);
    const double lo_m = hint_m - back_m;
    const double hi_m = hint_m + ahead_m;
    if (lo_m < 0.0) {
      project_range(p, lo_m + length_m_, length_m_, best);
      project_range(p, 0.0, hi_m, best);
    } else if (hi_m > length_m_) {
      project_range(p, lo_m, length_m_, best);
      project_range(p, 0.0, hi_m - length_m_, best);
    } else {
      project_range(p, lo_m, hi_m, best);
    }
  } else {
    const double hint_m = std::clamp(s_hint_m, 0.0, length_m_);
    project_range(p, std::max(0.0, hint_m - back_m), std::min(length_m_, hint_m + ahead_m), best);
  }
  return finish(p, best);
}

PathBuilder& PathBuilder::line(double length_m) {
  if (!std::isfinite(length_m) || !(length_m > 0.0)) {
    fail("PathBuilder::line",
         "length_m must be finite and > 0 (got " + std::to_string(length_m) + ")");
  }
  const Eigen::Vector2d start(pose_.x_m, pose_.y_m);
  const Eigen::Vector2d end =
      start + length_m * Eigen::Vector2d(std::cos(pose_.yaw_rad), std::sin(pose_.yaw_rad));
  segments_.emplace_back(LineSegment{start, end});
  pose_.x_m = end.x();
  pose_.y_m = end.y();
  return *this;
}

PathBuilder& PathBuilder::arc(double radius_m, double sweep_rad) {
  if (!std::isfinite(radius_m) || !(radius_m > 0.0)) {
    fail("PathBuilder::arc",
         "radius_m must be finite and > 0 (got " + std::to_string(radius_m) + ")");
  }
  if (!std::isfinite(sweep_rad) || sweep_rad == 0.0 ||
      std::abs(sweep_rad) > kTwoPi + kSweepTolerance_rad) {
    fail("PathBuilder::arc", "sweep_rad must be finite with 0 < |sweep_rad| <= 2 pi (got " +
                                 std::to_string(sweep_rad) + ")");
  }
  const double sign = sweep_rad > 0.0 ? 1.0 : -1.0;
  const Eigen::Vector2d left_normal(-std::sin(pose_.yaw_rad), std::cos(pose_.yaw_rad));
  ArcSegment arc;
  arc.center_m = Eigen::Vector2d(pose_.x_m, pose_.y_m) + sign * radius_m * left_normal;
  arc.radius_m = radius_m;
  arc.start_angle_rad = pose_.yaw_rad - sign * 0.5 * kPi;
  arc.sweep_rad = sweep_rad;
  const Eigen::Vector2d end = arc_point(arc, arc.start_angle_rad + sweep_rad);
  segments_.emplace_back(arc);
  pose_.x_m = end.x();
  pose_.y_m = end.y();
  pose_.yaw_rad += sweep_rad;
  return *this;
}

Path PathBuilder::build(bool closed) const { return Path::from_segments(segments_, closed); }

}  // namespace hitch::control

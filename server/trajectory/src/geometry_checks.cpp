#include "geometry_checks.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "vertex_turns.hpp"

namespace hitch::trajectory::detail {
namespace {

constexpr double kPi = control::kPi;

double rad(double deg) noexcept { return deg * kPi / 180.0; }
double deg(double rad) noexcept { return rad * 180.0 / kPi; }

/// Wraps an angle to (-pi, pi].
double wrap(double angle_rad) noexcept {
  double wrapped = std::remainder(angle_rad, 2.0 * kPi);
  if (wrapped <= -kPi) wrapped += 2.0 * kPi;
  return wrapped;
}

std::string distance_text(double distance_m) {
  return distance_m >= 10000.0 ? fixed(distance_m / 1000.0, 1) + " km"
                               : fixed(distance_m, 1) + " m";
}

std::string curvature_text(double curvature_per_m, const ImportOptions& options) {
  const double limit = options.max_curvature_per_m;
  const auto [curvature, max_curvature] = fixed_pair(curvature_per_m, limit, 3);
  const auto [radius, min_radius] = fixed_pair(1.0 / curvature_per_m, 1.0 / limit, 2);
  std::string text = "curvature " + curvature + " 1/m exceeds " + max_curvature + " 1/m (radius " +
                     radius + " m < " + min_radius + " m";
  if (!options.curvature_limit_reason.empty()) text += ", " + options.curvature_limit_reason;
  return text + ")";
}

Eigen::Vector2d on_arc(const SegmentSpec& arc, double angle_deg) noexcept {
  const double a = rad(angle_deg);
  return arc.center_m + arc.radius_m * Eigen::Vector2d(std::cos(a), std::sin(a));
}
Eigen::Vector2d start_of(const SegmentSpec& s) noexcept {
  return s.arc ? on_arc(s, s.start_angle_deg) : s.start_m;
}
Eigen::Vector2d end_of(const SegmentSpec& s) noexcept {
  return s.arc ? on_arc(s, s.start_angle_deg + s.sweep_deg) : s.end_m;
}
/// Tangent direction (rad) at the start (at_end false) or end of a segment.
double heading_of(const SegmentSpec& s, bool at_end) noexcept {
  if (!s.arc) return std::atan2(s.end_m.y() - s.start_m.y(), s.end_m.x() - s.start_m.x());
  const double sign = s.sweep_deg > 0.0 ? 1.0 : -1.0;
  return rad(s.start_angle_deg + (at_end ? s.sweep_deg : 0.0)) + sign * 0.5 * kPi;
}

/// The point of an arc farthest from the field origin.
Eigen::Vector2d farthest_on_arc(const SegmentSpec& arc) noexcept {
  const Eigen::Vector2d& c = arc.center_m;
  const double sign = arc.sweep_deg > 0.0 ? 1.0 : -1.0;
  const double away_rad = c.norm() > 0.0 ? std::atan2(c.y(), c.x()) : rad(arc.start_angle_deg);
  double delta = std::fmod(sign * (away_rad - rad(arc.start_angle_deg)), 2.0 * kPi);
  if (delta < 0.0) delta += 2.0 * kPi;
  if (delta <= std::abs(rad(arc.sweep_deg))) return on_arc(arc, deg(away_rad));
  const Eigen::Vector2d a = start_of(arc);
  const Eigen::Vector2d b = end_of(arc);
  return a.norm() >= b.norm() ? a : b;
}

void check_extent(const Eigen::Vector2d& p, const std::string& what, std::size_t index,
                  const ImportOptions& options, ProblemList& problems) {
  const double distance_m = p.norm();
  if (distance_m <= options.max_extent_m) return;
  problems.add("out_of_field",
               what + " is " + distance_text(distance_m) + " from the field origin; the limit is " +
                   fixed(options.max_extent_m, 0) + " m (max_extent_m)",
               index);
}

struct Offender {
  VertexTurn turn;
  std::size_t index = 0;  ///< The point.
};

/// The worst first: by curvature, then by index.
void sort_worst_first(std::vector<Offender>& offenders) {
  std::sort(offenders.begin(), offenders.end(), [](const Offender& a, const Offender& b) {
    if (a.turn.curvature_per_m != b.turn.curvature_per_m) {
      return a.turn.curvature_per_m > b.turn.curvature_per_m;
    }
    return a.index < b.index;
  });
}

std::string leg_text(double leg_m, bool capped) {
  return (capped ? "at least " : "") + fixed(leg_m, 2) + " m";
}

/// "turns 90.0 deg left between legs of 40.00 m and 3.00 m; rounding it within half of the
/// shorter leg needs a radius of 1.55 m, less than 2.00 m (curvature 0.645 1/m exceeds 0.500 1/m;
/// the tractor steers at most 35 deg at 1.4 m wheelbase)"
std::string vertex_text(const VertexTurn& turn, const ImportOptions& options) {
  const double turn_deg = deg(turn.turn_rad);
  const double limit = options.max_curvature_per_m;
  const auto [radius, min_radius] = fixed_pair(turn.radius_m, 1.0 / limit, 2);
  const auto [curvature, max_curvature] = fixed_pair(turn.curvature_per_m, limit, 3);
  std::string text =
      "turns " + fixed(std::abs(turn_deg), 1) + " deg " + (turn_deg > 0.0 ? "left" : "right");
  if (std::abs(turn_deg) > 120.0) text += " (it turns back: a hairpin or a reversal)";
  text += " between legs of " + leg_text(turn.back_leg_m, turn.back_capped) + " and " +
          leg_text(turn.ahead_leg_m, turn.ahead_capped) +
          (turn.fitted ? "; following the circle that its points follow needs a radius of "
                       : "; rounding it within half of the shorter leg needs a radius of ") +
          radius + " m, less than " + min_radius + " m (curvature " + curvature + " 1/m exceeds " +
          max_curvature + " 1/m";
  if (!options.curvature_limit_reason.empty()) text += "; " + options.curvature_limit_reason;
  return text + ")";
}

}  // namespace

bool check_points(ParsedTrajectory& parsed, bool closed, const ImportOptions& options,
                  ProblemList& problems, double& max_abs_curvature_per_m) {
  auto& p = parsed.points_m;
  if (closed && p.size() >= 2 && (p.back() - p.front()).norm() < options.min_spacing_m) {
    p.pop_back();  // a ring repeating its start
    parsed.sources.pop_back();
  }
  const std::size_t n = p.size();
  const std::size_t needed = closed ? 3 : 2;
  if (n < needed) {
    problems.add("too_few_points", std::string(closed ? "a closed" : "an open") +
                                       " trajectory needs at least " + std::to_string(needed) +
                                       " distinct points; the upload has " + std::to_string(n));
    return false;
  }
  if (n > options.max_points) {
    problems.add("too_many_points", "the upload has " + std::to_string(n) +
                                        " points; the limit is " +
                                        std::to_string(options.max_points) + " (max_points)");
    return false;
  }
  for (std::size_t i = 0; i < n; ++i) {
    check_extent(p[i], describe_point(parsed, i), i, options, problems);
  }
  // Edge i joins point i to point i + 1 (the last edge of a loop joins n - 1 to 0).
  const std::size_t edges = closed ? n : n - 1;
  std::vector<bool> short_edge(edges, false);
  bool any_short = false;
  for (std::size_t e = 0; e < edges; ++e) {
    const std::size_t next = (e + 1) % n;
    const double spacing_m = (p[next] - p[e]).norm();
    if (spacing_m >= options.min_spacing_m) continue;
    short_edge[e] = any_short = true;
    const auto [spacing, min_spacing] = fixed_pair(spacing_m, options.min_spacing_m, 3);
    const std::string rule =
        "; consecutive points must be at least " + min_spacing + " m apart (min_spacing_m)";
    if (next == 0) {
      problems.add("too_close",
                   describe_point(parsed, e) + " is " + spacing +
                       " m from point 0, where the loop closes" + rule,
                   e);
    } else if (spacing_m == 0.0) {
      problems.add("too_close",
                   describe_point(parsed, next) + " repeats point " + std::to_string(e) + rule,
                   next);
    } else {
      problems.add("too_close",
                   describe_point(parsed, next) + " is " + spacing + " m from point " +
                       std::to_string(e) + rule,
                   next);
    }
  }
  std::vector<Offender> offenders;
  max_abs_curvature_per_m = 0.0;
  const Polyline line(p, closed);
  for (std::size_t i = closed ? 0 : 1; i < (closed ? n : n - 1); ++i) {
    const std::size_t prev = (i + n - 1) % n;
    if (any_short && (short_edge[prev] || short_edge[i])) continue;  // reported as too_close
    // The exact value matters only for offenders and for the maximum.
    const VertexTurn turn =
        vertex_turn(line, i, options.shape_tolerance_m,
                    std::min(max_abs_curvature_per_m, options.max_curvature_per_m));
    max_abs_curvature_per_m = std::max(max_abs_curvature_per_m, turn.curvature_per_m);
    if (turn.curvature_per_m > options.max_curvature_per_m) offenders.push_back({turn, i});
  }
  sort_worst_first(offenders);
  for (const Offender& o : offenders) {
    problems.add("curvature_too_high",
                 describe_point(parsed, o.index) + ": " + vertex_text(o.turn, options), o.index);
  }
  return problems.empty();
}

bool check_segments(const ParsedTrajectory& parsed, bool closed, const ImportOptions& options,
                    ProblemList& problems, double& max_abs_curvature_per_m) {
  const auto& s = parsed.segments;
  const std::size_t n = s.size();
  if (n == 0) {
    problems.add("too_few_segments", "the upload has no segments; give at least one");
    return false;
  }
  if (n > options.max_segments) {
    problems.add("too_many_segments", "the upload has " + std::to_string(n) +
                                          " segments; the limit is " +
                                          std::to_string(options.max_segments) + " (max_segments)");
    return false;
  }
  const auto name = [&](std::size_t i) {
    return "segment " + std::to_string(i) + (s[i].arc ? " (arc)" : " (line)");
  };
  const auto point_text = [](const Eigen::Vector2d& q) {
    return "(x " + fixed(q.x(), 3) + ", y " + fixed(q.y(), 3) + ")";
  };
  const auto too_short = [&](std::size_t i, double length_m) {
    const auto [length, min_length] = fixed_pair(length_m, options.min_spacing_m, 3);
    problems.add("too_close",
                 name(i) + " is " + length + " m long; segments must be at least " + min_length +
                     " m (min_spacing_m)",
                 i);
  };
  const auto length_of = [&](std::size_t i) {
    return s[i].arc ? s[i].radius_m * std::abs(rad(s[i].sweep_deg))
                    : (s[i].end_m - s[i].start_m).norm();
  };
  max_abs_curvature_per_m = 0.0;
  struct SegmentOffender {
    double curvature_per_m = 0.0;
    std::size_t index = 0;
    std::string message;
  };
  std::vector<SegmentOffender> offenders;
  for (std::size_t i = 0; i < n; ++i) {
    const SegmentSpec& seg = s[i];
    if (seg.arc) {
      const Eigen::Vector2d far = farthest_on_arc(seg);
      check_extent(far, name(i) + " at " + point_text(far), i, options, problems);
      const double length_m = length_of(i);
      if (length_m < options.min_spacing_m) {
        too_short(i, length_m);
      }
      const double curvature = 1.0 / seg.radius_m;
      max_abs_curvature_per_m = std::max(max_abs_curvature_per_m, curvature);
      if (curvature > options.max_curvature_per_m) {
        offenders.push_back({curvature, i,
                             name(i) + ", radius " + fixed(seg.radius_m, 2) +
                                 " m: " + curvature_text(curvature, options)});
      }
    } else {
      check_extent(seg.start_m, name(i) + " start " + point_text(seg.start_m), i, options,
                   problems);
      check_extent(seg.end_m, name(i) + " end " + point_text(seg.end_m), i, options, problems);
      const double length_m = length_of(i);
      if (length_m < options.min_spacing_m) {
        too_short(i, length_m);
      }
    }
  }
  const std::size_t joints = closed ? n : n - 1;
  for (std::size_t i = 0; i < joints; ++i) {
    const std::size_t next = (i + 1) % n;
    const Eigen::Vector2d end = end_of(s[i]);
    const Eigen::Vector2d start = start_of(s[next]);
    const double gap_m = (start - end).norm();
    const std::string loop = next == 0 ? " (closing the loop)" : "";
    if (!(gap_m <= kSegmentJoinTolerance_m)) {
      problems.add("discontinuous",
                   name(next) + " starts at " + point_text(start) + ", " + shortest(gap_m) +
                       " m from the end of " + name(i) + " at " + point_text(end) + loop +
                       "; segments must join within 1e-6 m",
                   next);
      continue;
    }
    const double angle_deg = deg(wrap(heading_of(s[next], false) - heading_of(s[i], true)));
    if (std::abs(angle_deg) > options.max_joint_angle_deg) {
      problems.add("kink",
                   name(next) + " starts at " + fixed(std::abs(angle_deg), 2) +
                       " deg to the direction in which " + name(i) + " ends" + loop +
                       "; segments must join tangentially (within " +
                       fixed(options.max_joint_angle_deg, 2) +
                       " deg, max_joint_angle_deg): a corner has unbounded curvature",
                   next);
      continue;
    }
    // A joint within max_joint_angle_deg is still a corner: the vertex rule, with the two
    // segments as its legs.
    const VertexTurn turn =
        corner_turn(rad(angle_deg), length_of(i), length_of(next), options.shape_tolerance_m);
    max_abs_curvature_per_m = std::max(max_abs_curvature_per_m, turn.curvature_per_m);
    if (turn.curvature_per_m > options.max_curvature_per_m) {
      offenders.push_back({turn.curvature_per_m, next,
                           "the joint of " + name(i) + " and " + name(next) + loop + " " +
                               vertex_text(turn, options)});
    }
  }
  std::sort(offenders.begin(), offenders.end(), [](const auto& a, const auto& b) {
    if (a.curvature_per_m != b.curvature_per_m) return a.curvature_per_m > b.curvature_per_m;
    return a.index < b.index;
  });
  for (SegmentOffender& o : offenders) {
    problems.add("curvature_too_high", std::move(o.message), o.index);
  }
  return problems.empty();
}

std::vector<control::PathSegment> to_path_segments(const std::vector<SegmentSpec>& segments) {
  std::vector<control::PathSegment> out;
  out.reserve(segments.size());
  for (const SegmentSpec& s : segments) {
    if (s.arc) {
      control::ArcSegment arc;
      arc.center_m = s.center_m;
      arc.radius_m = s.radius_m;
      arc.start_angle_rad = rad(s.start_angle_deg);
      arc.sweep_rad = rad(s.sweep_deg);
      out.emplace_back(arc);
    } else {
      out.emplace_back(control::LineSegment{s.start_m, s.end_m});
    }
  }
  return out;
}

}  // namespace hitch::trajectory::detail

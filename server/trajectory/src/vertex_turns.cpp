#include "vertex_turns.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "polyline_walk.hpp"
#include "shape_fit.hpp"

namespace hitch::trajectory::detail {
namespace {

/// The point `distance_m` along the polyline from the vertex (within the walked leg).
Eigen::Vector2d point_along(const Walk& walk, double distance_m) noexcept {
  double along_m = 0.0;
  for (std::size_t k = 1; k <= walk.max_steps(); ++k) {
    const Eigen::Vector2d& from = walk.at(k - 1);
    const Eigen::Vector2d& to = walk.at(k);
    const double edge_m = walk.edge_m(k);
    if (along_m + edge_m >= distance_m) {
      const double f = edge_m > 0.0 ? std::clamp((distance_m - along_m) / edge_m, 0.0, 1.0) : 1.0;
      return from + f * (to - from);
    }
    along_m += edge_m;
  }
  return walk.at(walk.max_steps());
}

void set_radius(VertexTurn& turn, double radius_m) noexcept {
  turn.radius_m = radius_m;
  turn.curvature_per_m = radius_m > 0.0 ? 1.0 / radius_m : std::numeric_limits<double>::infinity();
}

/// R_round = l / (2 tan(theta / 2)) + min(tau, (l / 2) tan(theta / 4)) (vertex_turns.hpp).
void finish(VertexTurn& turn, double leg_m, double tolerance_m) noexcept {
  const double half = 0.5 * std::abs(turn.turn_rad);
  double radius_m = std::numeric_limits<double>::infinity();
  if (half > 0.0 && leg_m > 0.0) {
    const double rounding_m = 0.5 * leg_m / std::tan(half);
    radius_m = rounding_m + std::min(tolerance_m, 0.5 * leg_m * std::tan(0.5 * half));
  }
  set_radius(turn, radius_m);
}

}  // namespace

Leg walk_leg(const Walk& walk, double tolerance_m) noexcept {
  ChordCone cone(tolerance_m);
  const Eigen::Vector2d& b = walk.at(0);
  double along_m = 0.0;
  for (std::size_t k = 1; k <= walk.max_steps(); ++k) {
    if (!cone.admit(walk.at(k) - b)) return Leg{along_m, false, k - 1};
    const double edge_m = walk.edge_m(k);
    if (along_m + edge_m >= kMaxLegLength_m) return Leg{kMaxLegLength_m, true, k > 1 ? k - 1 : 1};
    along_m += edge_m;
    if (cone.stopped()) return Leg{along_m, false, k};
  }
  return Leg{along_m, walk.point_capped(), walk.max_steps()};
}

Polyline::Polyline(const std::vector<Eigen::Vector2d>& points_m, bool closed)
    : points_(points_m), closed_(closed) {
  const std::size_t n = points_.size();
  edges_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    edges_[i] = i + 1 < n ? (points_[i + 1] - points_[i]).norm()
                          : (closed ? (points_[0] - points_[i]).norm() : 0.0);
  }
}

VertexTurn vertex_turn(const Polyline& line, std::size_t index, double tolerance_m,
                       double fit_above_per_m) noexcept {
  const Walk behind(line, index, -1);
  const Walk ahead(line, index, +1);
  const Leg back = walk_leg(behind, tolerance_m);
  const Leg front = walk_leg(ahead, tolerance_m);
  VertexTurn turn;
  turn.back_leg_m = back.length_m;
  turn.ahead_leg_m = front.length_m;
  turn.back_capped = back.capped;
  turn.ahead_capped = front.capped;
  // Both legs cut to the same length along the polyline: the shorter one ends at a point of the
  // polyline (or at the length cap), the longer one is cut on an edge.
  const double along_m = std::min(back.length_m, front.length_m);
  const Eigen::Vector2d& b = line.points()[index];
  const Eigen::Vector2d a =
      back.length_m == along_m && !back.capped ? behind.at(back.end) : point_along(behind, along_m);
  const Eigen::Vector2d c = front.length_m == along_m && !front.capped
                                ? ahead.at(front.end)
                                : point_along(ahead, along_m);
  const Eigen::Vector2d ab = b - a;
  const Eigen::Vector2d bc = c - b;
  turn.turn_rad = std::atan2(cross(ab, bc), ab.dot(bc));
  finish(turn, std::min(ab.norm(), bc.norm()), tolerance_m);
  // The circle fitted to the legs, where it is larger (checked against the points only then),
  // and only where it can matter.
  // (A relative margin of 1e-9 spares the fit where R_round equals the maximum but for rounding.)
  if (turn.curvature_per_m > fit_above_per_m * (1.0 + 1e-9) &&
      turn.radius_m < std::numeric_limits<double>::infinity()) {
    const double fitted_m = fitted_radius_m(behind, ahead, turn.radius_m, tolerance_m);
    if (fitted_m > turn.radius_m) {
      set_radius(turn, fitted_m);
      turn.fitted = true;
    }
  }
  return turn;
}

VertexTurn corner_turn(double turn_rad, double back_leg_m, double ahead_leg_m,
                       double tolerance_m) noexcept {
  VertexTurn turn;
  turn.turn_rad = turn_rad;
  turn.back_capped = back_leg_m >= kMaxLegLength_m;
  turn.ahead_capped = ahead_leg_m >= kMaxLegLength_m;
  turn.back_leg_m = std::min(back_leg_m, kMaxLegLength_m);
  turn.ahead_leg_m = std::min(ahead_leg_m, kMaxLegLength_m);
  finish(turn, std::min(turn.back_leg_m, turn.ahead_leg_m), tolerance_m);
  return turn;
}

}  // namespace hitch::trajectory::detail

#pragma once
// Private: walking a polyline away from a vertex, and its legs: how far it stays within a
// tolerance of a straight chord from the vertex (vertex_turns.hpp explains what they are for).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "vertex_turns.hpp"

namespace hitch::trajectory::detail {

inline double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) noexcept {
  return a.x() * b.y() - a.y() * b.x();
}

/// Walks the polyline from vertex `index` in direction `step` (+1 ahead, -1 behind), at most
/// kMaxLegPoints points, and for a loop at most half of it (so that the two legs of a vertex
/// never overlap).
class Walk {
 public:
  Walk(const Polyline& line, std::size_t index, int step) noexcept
      : p_(line.points()), edge_(line.edges()), index_(index), ahead_(step > 0) {
    const std::size_t n = p_.size();
    const std::size_t available = line.closed() ? (n - 1) / 2 : (ahead_ ? n - 1 - index_ : index_);
    max_steps_ = std::min(kMaxLegPoints, available);
    point_capped_ = kMaxLegPoints < available;
  }

  [[nodiscard]] std::size_t max_steps() const noexcept { return max_steps_; }
  /// True if max_steps() is kMaxLegPoints, not the end of the polyline.
  [[nodiscard]] bool point_capped() const noexcept { return point_capped_; }

  /// The point `k` steps away (k <= max_steps() < the number of points); at(0) is the vertex.
  [[nodiscard]] const Eigen::Vector2d& at(std::size_t k) const noexcept { return p_[slot(k)]; }

  /// The length of the edge between the points k - 1 and k steps away (1 <= k <= max_steps()).
  [[nodiscard]] double edge_m(std::size_t k) const noexcept {
    return edge_[ahead_ ? slot(k - 1) : slot(k)];
  }

 private:
  [[nodiscard]] std::size_t slot(std::size_t k) const noexcept {
    const std::size_t n = p_.size();
    if (ahead_) return index_ + k < n ? index_ + k : index_ + k - n;
    return index_ >= k ? index_ - k : index_ + n - k;
  }

  const std::vector<Eigen::Vector2d>& p_;
  const std::vector<double>& edge_;
  std::size_t index_;
  bool ahead_;
  std::size_t max_steps_ = 0;
  bool point_capped_ = false;
};

/// One leg of a vertex.
struct Leg {
  double length_m = 0.0;  ///< Along the polyline from the vertex, <= kMaxLegLength_m.
  bool capped = false;    ///< Stopped by kMaxLegLength_m or kMaxLegPoints, not by the shape.
  std::size_t end = 1;    ///< Steps to the last point of the polyline within the leg, >= 1.
};

/// The chords from a vertex b along which every point passed lies within a tolerance tau.
///
/// The chord from b to the k-th point q_k is valid when every point passed lies within tau of
/// the segment b q_k: its direction lies in the cone of each point q_m passed (the directions
/// from b whose line passes within tau of q_m: half-angle asin(tau / |q_m - b|)), and no point
/// passed is more than tau further from b than q_k (the polyline does not turn back). The cones
/// are intersected as they come, so each step is O(1). Edges are straight, so their points are
/// within tau of the chord when their ends are.
class ChordCone {
 public:
  explicit ChordCone(double tolerance_m) noexcept : tol_(tolerance_m) {}

  /// Whether the chord to the next point, at d from b, is valid; if so, adds that point's cone.
  /// Once false, stays false (stopped()).
  bool admit(const Eigen::Vector2d& d) noexcept {
    if (stopped_) return false;
    const double r_sq = d.squaredNorm();
    if (bounded_ && (cross(lo_, d) < 0.0 || cross(d, hi_) < 0.0)) {
      stopped_ = true;
      return false;
    }
    if (r_sq >= farthest_sq_) {
      farthest_sq_ = r_sq;
    } else if (std::sqrt(r_sq) + tol_ < std::sqrt(farthest_sq_)) {
      stopped_ = true;  // turned back by more than tau
      return false;
    }
    const double tol_sq = tol_ * tol_;
    if (r_sq <= tol_sq) return true;  // within tau of b: no constraint
    // d turned by -+asin(tau / r) and scaled by r: d w +- perp(d) tau, w = sqrt(r^2 - tau^2).
    const double w = std::sqrt(r_sq - tol_sq);
    const Eigen::Vector2d lo{d.x() * w + d.y() * tol_, d.y() * w - d.x() * tol_};
    const Eigen::Vector2d hi{d.x() * w - d.y() * tol_, d.y() * w + d.x() * tol_};
    if (!bounded_) {
      lo_ = lo;
      hi_ = hi;
      bounded_ = true;
    } else {
      if (cross(lo_, lo) > 0.0) lo_ = lo;
      if (cross(hi, hi_) > 0.0) hi_ = hi;
      // No chord further on can be valid; this one still is.
      if (cross(lo_, hi_) < 0.0) stopped_ = true;
    }
    return true;
  }

  [[nodiscard]] bool stopped() const noexcept { return stopped_; }

 private:
  double tol_;
  double farthest_sq_ = 0.0;      // squared distance of the farthest point passed
  bool bounded_ = false;          // a cone has been set
  bool stopped_ = false;          // no further chord is valid
  Eigen::Vector2d lo_{1.0, 0.0};  // clockwise bound of the valid directions (not unit)
  Eigen::Vector2d hi_{1.0, 0.0};  // counter-clockwise bound
};

/// The leg of `walk` at tolerance_m.
Leg walk_leg(const Walk& walk, double tolerance_m) noexcept;

}  // namespace hitch::trajectory::detail

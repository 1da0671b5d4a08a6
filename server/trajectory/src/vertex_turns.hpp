#pragma once
// Private: the curvature a vehicle must drive at the vertices of a polyline, the rule of
// docs/trajectories.md ("Limits and why", "Vertices").
//
// A vehicle cannot follow a corner; it rounds it. Round a vertex b that turns by theta between
// two straight legs with a circle of radius R tangent to both: the circle touches each leg
// t = R tan(theta / 2) from b. If each vertex may use at most half of each leg (so that the
// neighbouring vertices can be rounded too), t <= l / 2 with l the shorter leg, and the least
// radius is R0 = l / (2 tan(theta / 2)).
//
// Legs are not single edges: walking away from b along the polyline, a leg goes as far as every
// point passed stays within shape_tolerance_m (tau) of the straight chord from b (at most
// kMaxLegLength_m and kMaxLegPoints points). Points on a straight line make one leg however
// densely they are sampled; on a sampled arc the legs end where the arc leaves the chord by tau.
// For the rounding, both legs are cut to the shorter length l along the polyline (points a and
// c), and theta is the turn from a -> b to b -> c: the same distance either side, whatever the
// spacing of the points.
//
// The rounding circle may also pass up to tau outside the legs (they are only known within
// tau). Tangent to the legs' lines moved out by delta, its tangent points lie delta tan(theta/2)
// further from b, so R = R0 + delta. delta = (l / 2) tan(theta / 4) is the circle through a, b
// and c, for which the legs are chords; more is never needed:
//
//   R_round = l / (2 tan(theta / 2)) + min(tau, (l / 2) tan(theta / 4)).
//
// For points on a circle of radius r this is r when |ab| = |bc| = l: with x = theta / 2,
// l / (2 tan(x)) + (l / 2) tan(x / 2) = l / (2 sin(x)), and l = 2 r sin(x). For a corner between
// straight legs it is R0 + tau. A reversal (theta = 180 deg) gives R = min(tau, l / 2).
//
// Three points fix a curvature only as well as their coordinates: 6 mm of rounding (1e-7 deg)
// on legs of 1 m moves theta by up to 0.02 rad, 8 % of a 4 m turn. So circles are also fitted
// to all the points of the legs (shape_fit.hpp: Taubin's fit, to the legs at 0.25, 1 and 4 tau
// each way), and the flattest of them that every point and edge of its legs follows within tau
// gives R_fit (0 if none does). It is exact for points on a circle however they are spaced, and
// averages the rounding over all the points. A corner of 45 deg or more is followed by no
// circle within tau once its legs are as long as its verdict needs, so R_fit leaves corners to
// R_round; both are circles the vehicle may drive, so
//
//   R = max(R_round, R_fit),   curvature = 1 / R.
//
// The rule depends on the geometry only: rounding the coordinates moves each point by far less
// than tau, which moves the end of a leg along a straight or an arc by a point at most, and
// changes neither which circles follow the points nor, beyond the rounding, their radii.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace hitch::trajectory::detail {

/// Legs count up to this length, m: a longer leg is taken as this long. A turn of theta is then
/// accepted at most when tan(theta / 2) <= kMaxLegLength_m * max_curvature / 2 (157 deg for the
/// tractor), and judging a vertex looks at most this far along the path.
inline constexpr double kMaxLegLength_m = 20.0;

/// Legs count at most this many points (6.4 m at the default min_spacing_m of 0.05 m, the full
/// kMaxLegLength_m from 0.16 m spacing): the bound on the work per vertex.
inline constexpr std::size_t kMaxLegPoints = 128;

/// What the rule finds at one vertex.
struct VertexTurn {
  double turn_rad = 0.0;         ///< theta, signed (+ left), between the chords a->b and b->c.
  double back_leg_m = 0.0;       ///< Leg behind the vertex, m, along the polyline (<= the cap).
  double ahead_leg_m = 0.0;      ///< Leg ahead of the vertex, m.
  bool back_capped = false;      ///< The leg behind reached kMaxLegLength_m or kMaxLegPoints.
  bool ahead_capped = false;     ///< Likewise ahead.
  double radius_m = 0.0;         ///< R above, m; +infinity for a straight vertex.
  double curvature_per_m = 0.0;  ///< 1 / R, >= 0.
  bool fitted = false;           ///< R is R_fit (a circle the points follow), not R_round.
};

/// A polyline to judge: its points (field metres; consecutive points distinct; a loop if
/// closed, the last point not repeating the first) and the lengths of its edges. Refers to the
/// points: they must outlive it.
class Polyline {
 public:
  Polyline(const std::vector<Eigen::Vector2d>& points_m, bool closed);

  [[nodiscard]] const std::vector<Eigen::Vector2d>& points() const noexcept { return points_; }
  /// edges()[i] = |points[i + 1] - points[i]| (for a loop, the last joins the last point to the
  /// first; for an open polyline it is 0).
  [[nodiscard]] const std::vector<double>& edges() const noexcept { return edges_; }
  [[nodiscard]] bool closed() const noexcept { return closed_; }

 private:
  const std::vector<Eigen::Vector2d>& points_;
  std::vector<double> edges_;
  bool closed_;
};

/// The rule at vertex `index` of `line`. An open polyline's end vertices have one leg only and
/// are not judged: index must be an interior vertex there. tolerance_m >= 0. The circle fit
/// (R_fit, which can only lower the curvature) is tried only where R_round's curvature exceeds
/// fit_above_per_m: a caller that needs the exact value of a vertex only when it could exceed
/// a limit or a maximum found so far passes that, and saves the fit elsewhere.
/// Allocation-free; O(kMaxLegPoints).
VertexTurn vertex_turn(const Polyline& line, std::size_t index, double tolerance_m,
                       double fit_above_per_m = 0.0) noexcept;

/// The rule for a turn of turn_rad (signed) between legs of back_leg_m and ahead_leg_m that are
/// known to be straight: R = R_round (a joint between two segments, their lengths as legs, each
/// capped at kMaxLegLength_m).
VertexTurn corner_turn(double turn_rad, double back_leg_m, double ahead_leg_m,
                       double tolerance_m) noexcept;

}  // namespace hitch::trajectory::detail

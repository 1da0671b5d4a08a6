#pragma once
/// \file
/// The default reference: the paper's space-based 8-shaped path (two straights and two circles of
/// curvature 0.1 1/m).

#include "hitch/control/path/path.hpp"

namespace hitch::control {

/// Geometry of the figure-8. Defaults: r = 10 m (the paper's curvature 0.1 1/m), c = 22 m, lap
/// about 160.1 m.
struct FigureEightOptions {
  double radius_m = 10.0;         ///< r: radius of both circles, m.
  double center_offset_m = 22.0;  ///< c: circles centred at (-c, 0) and (c, 0), m.

  /// Throws std::invalid_argument naming the field unless both are finite and
  /// center_offset_m > radius_m > 0 (the internal tangents then exist and cross at the origin).
  void validate() const;
};

/// The figure-8: circles of radius r centred at (-c, 0) and (c, 0), joined by the two internal
/// tangent lines, which cross at the origin at +-alpha from the x axis, alpha = asin(r / c).
/// Closed loop, segment order and arc lengths (straight length l = 2 sqrt(c^2 - r^2),
/// circle length a = r (pi + 2 alpha)):
///   0. line 1, s in [0, l): from the left circle's lower-right tangent point
///      (-c cos^2 alpha, -c cos alpha sin alpha), heading (cos alpha, sin alpha), through the
///      origin at s = l / 2 to the right circle's upper-left tangent point;
///   1. right circle, clockwise (curvature -1/r), sweep -(pi + 2 alpha), s in [l, l + a);
///   2. line 2, heading (-cos alpha, sin alpha), through the origin at s = 1.5 l + a, to the left
///      circle's upper-right tangent point;
///   3. left circle, counter-clockwise (curvature +1/r), sweep +(pi + 2 alpha), back to the start.
/// Lap length 2 l + 2 a (160.09 m for the defaults). Validates `options` (std::invalid_argument).
Path make_figure_eight(const FigureEightOptions& options = {});

}  // namespace hitch::control

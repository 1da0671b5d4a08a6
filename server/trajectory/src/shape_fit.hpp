#pragma once
// Private: R_fit of the vertex rule (vertex_turns.hpp): the flattest of the circles fitted to
// the points of a vertex's legs that the polyline follows within the tolerance there.

#include "polyline_walk.hpp"

namespace hitch::trajectory::detail {

/// R_fit at the vertex walk.at(0) of `behind` and `ahead`: the largest radius among the circles
/// fitted to the points of a pair of legs that the polyline follows within tolerance_m there
/// (+infinity for points that show no curvature and lie within tolerance_m of a line); 0 if
/// none is above at_least_m.
///
/// The pairs: the legs at 0.25, 1 and 4 times tolerance_m on each side (shorter legs fit arcs
/// that end close to the vertex or turn the other way; longer ones average more points), from
/// the end of one leg through the vertex to the end of the other. Allocation-free; O(points of
/// the longest legs) for the fits, and that again for each candidate checked.
double fitted_radius_m(const Walk& behind, const Walk& ahead, double at_least_m,
                       double tolerance_m) noexcept;

}  // namespace hitch::trajectory::detail

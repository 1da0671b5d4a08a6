#pragma once
// Private: the geometry stage of an import (sizes, field extent, spacing, continuity, kinks,
// curvature), run on a parsed trajectory whose numbers are already known to be finite.

#include <vector>

#include "hitch/control/path/path.hpp"
#include "problems.hpp"

namespace hitch::trajectory::detail {

/// A polyline vertex turning by more than this is rejected whatever its Menger curvature: past
/// 90 deg the circle through a vertex and its neighbours no longer describes the path (a hairpin
/// a -> b -> c with c between a and b has a huge circumradius, i.e. a small Menger curvature).
inline constexpr double kMaxVertexTurnDeg = 90.0;

/// Points: drops a closed polyline's repeated start (the last point within min_spacing_m of
/// the first), then checks the count, out_of_field, too_close (consecutive points, and the
/// closing edge of a loop) and the curvature at every vertex (both ends of an open polyline
/// excepted; every vertex of a loop): the signed Menger curvature of Path::from_polyline and the
/// turn angle (kMaxVertexTurnDeg). Sets max_abs_curvature_per_m (over checked vertices).
bool check_points(ParsedTrajectory& parsed, bool closed, const ImportOptions& options,
                  ProblemList& problems, double& max_abs_curvature_per_m);

/// Segments: checks the count, out_of_field (the farthest point of each arc), too_close
/// (segments shorter than min_spacing_m), curvature (1 / radius of arcs), discontinuous (joints
/// further apart than kSegmentJoinTolerance_m, the loop's closing joint included) and kink.
bool check_segments(const ParsedTrajectory& parsed, bool closed, const ImportOptions& options,
                    ProblemList& problems, double& max_abs_curvature_per_m);

/// The control::Path segments of parsed segments (degrees to radians).
std::vector<control::PathSegment> to_path_segments(const std::vector<SegmentSpec>& segments);

}  // namespace hitch::trajectory::detail

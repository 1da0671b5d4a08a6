#pragma once
// Private: the geometry stage of an import (sizes, field extent, spacing, continuity, kinks,
// curvature), run on a parsed trajectory whose numbers are already known to be finite.

#include <vector>

#include "hitch/control/path/path.hpp"
#include "problems.hpp"

namespace hitch::trajectory::detail {

/// Points: drops a closed polyline's repeated start (the last point within min_spacing_m of
/// the first), then checks the count, out_of_field, too_close (consecutive points, and the
/// closing edge of a loop) and the curvature the vehicle must drive at every vertex (both ends of
/// an open polyline excepted; every vertex of a loop), by the rule of vertex_turns.hpp. Sets
/// max_abs_curvature_per_m: the largest of those curvatures (over checked vertices).
bool check_points(ParsedTrajectory& parsed, bool closed, const ImportOptions& options,
                  ProblemList& problems, double& max_abs_curvature_per_m);

/// Segments: checks the count, out_of_field (the farthest point of each arc), too_close
/// (segments shorter than min_spacing_m), curvature (1 / radius of arcs), discontinuous (joints
/// further apart than kSegmentJoinTolerance_m, the loop's closing joint included), kink, and
/// the curvature of the joints within max_joint_angle_deg by the vertex rule (vertex_turns.hpp,
/// the two segments as legs). Sets max_abs_curvature_per_m: the largest of those curvatures.
bool check_segments(const ParsedTrajectory& parsed, bool closed, const ImportOptions& options,
                    ProblemList& problems, double& max_abs_curvature_per_m);

/// The control::Path segments of parsed segments (degrees to radians).
std::vector<control::PathSegment> to_path_segments(const std::vector<SegmentSpec>& segments);

}  // namespace hitch::trajectory::detail

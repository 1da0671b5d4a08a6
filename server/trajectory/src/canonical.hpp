#pragma once
// Private: the canonical JSON text of a trajectory (docs/trajectories.md, "Canonical form").

#include <string>
#include <string_view>
#include <vector>

#include "problems.hpp"

namespace hitch::trajectory::detail {

/// {"name":...,"closed":...,"points":[[x,y],...]}: compact, keys in this order, numbers in
/// their shortest round-trip form (-0 as 0). `name` must be valid UTF-8.
std::string canonical_points(std::string_view name, bool closed,
                             const std::vector<Eigen::Vector2d>& points_m);

/// {"name":...,"closed":...,"segments":[{"type":"line","start":[x,y],"end":[x,y]},
/// {"type":"arc","center":[x,y],"radius":r,"start_angle_deg":a,"sweep_deg":s}]}, likewise.
std::string canonical_segments(std::string_view name, bool closed,
                               const std::vector<SegmentSpec>& segments);

}  // namespace hitch::trajectory::detail

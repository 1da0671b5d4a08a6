#pragma once
/// \file
/// The path figures of the runtime (runtime::PathFigures: where a body is relative to the path
/// and the limits that applied) as the API, the live stream, the run store and the log show
/// them: one JSON shape and one wording, so that a refusal, an off-path fault and the end of a
/// path read the same everywhere. Angles in degrees (the limits are configured in degrees).

#include <nlohmann/json.hpp>
#include <string>

#include "hitch/runtime/path_monitor.hpp"

namespace hitch::app {

/// {"body", "cross_track_m", "heading_error_deg", "s_m", "remaining_m" (null on a closed path),
/// "duration_s", "max_cross_track_m", "max_heading_deg"}; null for body kNone.
[[nodiscard]] nlohmann::json path_figures_json(const runtime::PathFigures& figures);

/// {"done_m", "remaining_m", "time_to_go_s"} (null where not known: a closed path has no end).
[[nodiscard]] nlohmann::json progress_json(const runtime::PathProgress& progress);

/// "the trailer is 8.02 m from the path (limit 0.50 m), heading error 3.1 deg (limit 20 deg)":
/// an acquisition refusal.
[[nodiscard]] std::string describe_acquisition(const runtime::PathFigures& figures);

/// "trailer 1.23 m from the path (limit 1.00 m), heading error 4.1 deg (limit 45 deg), for
/// 0.50 s": an off-path fault.
[[nodiscard]] std::string describe_off_path(const runtime::PathFigures& figures);

/// "the tractor reached the end of the path at 236.7 m (0.04 m left)": a path completion.
[[nodiscard]] std::string describe_path_end(const runtime::PathFigures& figures);

}  // namespace hitch::app

#pragma once
/// \file
/// Where the vehicle is relative to the path it follows, every sample, from the ESTIMATE (the
/// loop knows no truth; docs/safety.md, "The path"):
///
///   acquisition   an engagement needs both bodies within the acquisition window: distance to
///                 the path <= acquisition_max_cross_track_m and |heading error| <=
///                 acquisition_max_heading_rad, at their heading-aware projections;
///   off path      while engaged, either body farther than supervisor.max_cross_track_m from
///                 the path, or with |heading error| > supervisor.max_heading_error_rad, for at
///                 least supervisor.off_path_confirm_s (fault::kOffPath);
///   end           on an open path, the tractor's projection within path_end_tolerance_m of
///                 the end (or past it), the tractor itself within supervisor.max_cross_track_m
///                 of the path (a vehicle far away that merely projects onto the end point is
///                 not at it): guidance hands the steering back (path_complete);
///   progress      arc length done from the path's start, remaining, time to go.
///
/// The errors of a body are those at the projection its reference tracker found this sample:
/// heading-aware and global while not engaged (the trackers re-acquire every sample), windowed
/// around the last one while engaged. Distance: Euclidean to the foot, i.e. the cross-track
/// error alongside the path (beyond the ends of an open path, the distance to the end point).
/// Heading error: estimated yaw minus the path tangent at the foot, wrapped to (-pi, pi].
/// Pure and allocation-free: no clock (the loop passes the sample time), no I/O.

#include <cstdint>
#include <limits>
#include <string_view>

#include "hitch/control/path/path.hpp"
#include "hitch/control/types.hpp"
#include "hitch/runtime/options.hpp"

namespace hitch::runtime {

/// A body of the vehicle (kNone: no figures).
enum class Body : std::uint8_t { kNone, kTractor, kTrailer };
/// "none", "tractor", "trailer".
[[nodiscard]] std::string_view to_string(Body body) noexcept;

/// The figures of an acquisition refusal, an off-path fault or a path completion: where one
/// body is relative to the path and the limits that applied. Trivially copyable (it travels in
/// events and telemetry records).
struct PathFigures {
  Body body = Body::kNone;         ///< kNone: no figures.
  double cross_track_m = 0.0;      ///< Distance of the body from the path, m.
  double heading_error_rad = 0.0;  ///< Estimated yaw - path tangent, rad, in (-pi, pi].
  double s_m = 0.0;                ///< Arc length of the body's projection, m.
  /// Arc length left to the end of an open path, m (NaN on a closed path).
  double remaining_m = std::numeric_limits<double>::quiet_NaN();
  double duration_s = 0.0;  ///< Off path: how long the limits have been exceeded, s.
  /// The limits that applied, m and rad (NaN for the end of a path: none applies).
  double max_cross_track_m = 0.0;
  double max_heading_rad = 0.0;
};

/// One body's position relative to the path this sample.
struct BodyPathError {
  double cross_track_m = 0.0;      ///< Distance to the path at the projection, m.
  double heading_error_rad = 0.0;  ///< Estimated yaw - tangent at the projection, (-pi, pi].
  double s_m = 0.0;                ///< Arc length of the projection, m.
};

/// Progress of the tractor along the path.
struct PathProgress {
  double done_m = 0.0;  ///< Arc length of the tractor's projection from the path's start, m.
  /// Arc length to the end, m; NaN on a closed path (it has no end).
  double remaining_m = std::numeric_limits<double>::quiet_NaN();
  /// remaining / (mu v) at the estimated speed slip mu and the nominal speed v, s; NaN on a
  /// closed path or without a positive speed estimate.
  double time_to_go_s = std::numeric_limits<double>::quiet_NaN();
};

/// What the monitor concludes from one sample.
struct PathVerdict {
  bool valid = false;  ///< Computed from this sample's estimate (false: no estimate).
  BodyPathError tractor;
  BodyPathError trailer;
  /// Both bodies are within the acquisition window (an engagement may be granted).
  bool acquired = false;
  /// When not acquired: the first body outside the window (tractor first). Its figures are
  /// those at its projection, unless the nearest point of the whole path is nearer (a body
  /// facing the wrong way): then those at the nearest point, which show the heading error.
  PathFigures acquisition;
  /// Engaged, and outside the off-path limits for at least the confirmation time.
  bool off_path = false;
  /// While the limits are exceeded: the worst body (largest ratio of an error to its limit)
  /// and for how long; body kNone otherwise.
  PathFigures off_path_figures;
  /// The tractor is at (or past) the end of an open path, and near it.
  bool at_end = false;
  PathFigures end_figures;  ///< The tractor's figures (for path_complete).
  PathProgress progress;
};

class PathMonitor {
 public:
  /// Takes the limits of `options` (validated by RuntimeOptions::validate).
  explicit PathMonitor(const RuntimeOptions& options) noexcept;

  /// One sample at now_ns (CLOCK_MONOTONIC): `x` is the estimate, `tractor` / `trailer` the
  /// projections of the reference trackers this sample, `mu` the estimated speed slip, and
  /// `engaged` whether guidance steers (the supervisor's state before this sample's decision).
  /// No allocation, no throw; O(segments) only when not acquired (the nearest-point figures).
  const PathVerdict& update(const control::Path& path, const control::State& x,
                            const control::PathProjection& tractor,
                            const control::PathProjection& trailer, double mu, bool engaged,
                            std::int64_t now_ns) noexcept;
  /// No estimate this sample: the verdict is invalid (not acquired, not at the end); an
  /// off-path episode in progress keeps its start time.
  const PathVerdict& invalidate() noexcept;
  /// Forgets an off-path episode (e.g. after a path switch).
  void reset() noexcept;
  [[nodiscard]] const PathVerdict& verdict() const noexcept { return verdict_; }

 private:
  double acquisition_max_m_;
  double acquisition_max_rad_;
  double end_tolerance_m_;
  double max_cross_track_m_;
  double max_heading_rad_;
  double confirm_s_;
  double speed_mps_;
  bool over_ = false;  ///< An off-path episode is in progress.
  std::int64_t over_since_ns_ = 0;
  PathVerdict verdict_;
};

}  // namespace hitch::runtime

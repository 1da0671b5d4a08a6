#include "hitch/runtime/path_monitor.hpp"

#include <algorithm>
#include <cmath>

namespace hitch::runtime {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// An angle wrapped to (-pi, pi].
double wrap_angle(double angle_rad) noexcept {
  double wrapped = std::remainder(angle_rad, 2.0 * control::kPi);
  if (wrapped <= -control::kPi) wrapped += 2.0 * control::kPi;
  return wrapped;
}

BodyPathError error_at(const control::PathProjection& p, double yaw_rad) noexcept {
  return {p.distance_m, wrap_angle(yaw_rad - p.point.tangent_rad), p.s_m};
}

double remaining_m(const control::Path& path, double s_m) noexcept {
  return path.closed() ? kNaN : std::max(0.0, path.length_m() - s_m);
}

PathFigures figures(Body body, const BodyPathError& e, const control::Path& path,
                    double max_cross_track_m, double max_heading_rad) noexcept {
  PathFigures f;
  f.body = body;
  f.cross_track_m = e.cross_track_m;
  f.heading_error_rad = e.heading_error_rad;
  f.s_m = e.s_m;
  f.remaining_m = remaining_m(path, e.s_m);
  f.max_cross_track_m = max_cross_track_m;
  f.max_heading_rad = max_heading_rad;
  return f;
}

/// The larger of the two errors relative to their limits (> 1: outside).
double worst_ratio(const BodyPathError& e, double max_m, double max_rad) noexcept {
  return std::max(e.cross_track_m / max_m, std::abs(e.heading_error_rad) / max_rad);
}

/// Inside the limits (a NaN error counts as outside).
bool within(const BodyPathError& e, double max_m, double max_rad) noexcept {
  return e.cross_track_m <= max_m && std::abs(e.heading_error_rad) <= max_rad;
}

}  // namespace

std::string_view to_string(Body body) noexcept {
  switch (body) {
    case Body::kNone: return "none";
    case Body::kTractor: return "tractor";
    case Body::kTrailer: return "trailer";
  }
  return "unknown";
}

PathMonitor::PathMonitor(const RuntimeOptions& o) noexcept
    : acquisition_max_m_(o.acquisition_max_cross_track_m),
      acquisition_max_rad_(o.acquisition_max_heading_rad),
      end_tolerance_m_(o.path_end_tolerance_m),
      max_cross_track_m_(o.supervisor.max_cross_track_m),
      max_heading_rad_(o.supervisor.max_heading_error_rad),
      confirm_s_(o.supervisor.off_path_confirm_s),
      speed_mps_(o.speed_mps) {}

void PathMonitor::reset() noexcept {
  over_ = false;
  over_since_ns_ = 0;
}

const PathVerdict& PathMonitor::invalidate() noexcept {
  verdict_ = PathVerdict{};
  return verdict_;
}

const PathVerdict& PathMonitor::update(const control::Path& path, const control::State& x,
                                       const control::PathProjection& tractor,
                                       const control::PathProjection& trailer, double mu,
                                       bool engaged, std::int64_t now_ns) noexcept {
  PathVerdict& v = verdict_;
  v = PathVerdict{};
  v.valid = true;
  v.tractor = error_at(tractor, x(control::kPsiT));
  v.trailer = error_at(trailer, x(control::kPsiI));

  // Acquisition. Figures for a refusal: at the projection, or at the nearest point of the
  // path when that is nearer (the body faces away from its nearest stretch of path).
  const bool tractor_in = within(v.tractor, acquisition_max_m_, acquisition_max_rad_);
  const bool trailer_in = within(v.trailer, acquisition_max_m_, acquisition_max_rad_);
  v.acquired = tractor_in && trailer_in;
  if (!v.acquired) {
    const bool is_tractor = !tractor_in;
    const Body body = is_tractor ? Body::kTractor : Body::kTrailer;
    BodyPathError e = is_tractor ? v.tractor : v.trailer;
    const int xi = is_tractor ? control::kXt : control::kXi;
    const control::PathProjection nearest = path.project(x(xi), x(xi + 1));
    if (nearest.distance_m < e.cross_track_m - 1e-6) e = error_at(nearest, x(xi + 2));
    v.acquisition = figures(body, e, path, acquisition_max_m_, acquisition_max_rad_);
  }

  // Off path, while engaged: confirmed after confirm_s of samples outside the limits.
  const double tractor_ratio = worst_ratio(v.tractor, max_cross_track_m_, max_heading_rad_);
  const double trailer_ratio = worst_ratio(v.trailer, max_cross_track_m_, max_heading_rad_);
  const bool outside = !within(v.tractor, max_cross_track_m_, max_heading_rad_) ||
                       !within(v.trailer, max_cross_track_m_, max_heading_rad_);
  if (!engaged || !outside) {
    reset();
  } else {
    if (!over_) {
      over_ = true;
      over_since_ns_ = now_ns;
    }
    const bool tractor_worse = !(trailer_ratio > tractor_ratio);  // NaN: the tractor
    v.off_path_figures =
        figures(tractor_worse ? Body::kTractor : Body::kTrailer,
                tractor_worse ? v.tractor : v.trailer, path, max_cross_track_m_, max_heading_rad_);
    v.off_path_figures.duration_s = static_cast<double>(now_ns - over_since_ns_) * 1e-9;
    v.off_path = v.off_path_figures.duration_s >= confirm_s_ - 1e-9;
  }

  // End of an open path, and the progress.
  v.progress.done_m = tractor.s_m;
  v.progress.remaining_m = remaining_m(path, tractor.s_m);
  const double speed_mps = mu * speed_mps_;
  if (std::isfinite(v.progress.remaining_m) && std::isfinite(speed_mps) && speed_mps > 1e-3) {
    v.progress.time_to_go_s = v.progress.remaining_m / speed_mps;
  }
  // At the end: not merely projected onto it from afar (that is not being on the path).
  v.at_end = !path.closed() && v.progress.remaining_m <= end_tolerance_m_ &&
             v.tractor.cross_track_m <= max_cross_track_m_;
  v.end_figures = figures(Body::kTractor, v.tractor, path, kNaN, kNaN);  // no limit applies
  return v;
}

}  // namespace hitch::runtime

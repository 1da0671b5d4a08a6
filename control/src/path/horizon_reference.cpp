#include "hitch/control/path/horizon_reference.hpp"

#include <cassert>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace hitch::control {
namespace {

constexpr double kTwoPi = 2.0 * kPi;

/// Wraps an angle difference to [-pi, pi].
double wrap_angle(double angle_rad) noexcept { return std::remainder(angle_rad, kTwoPi); }

template <typename T>
[[noreturn]] void fail_field(const char* field, const char* requirement, T value) {
  throw std::invalid_argument(std::string("HorizonReferenceOptions.") + field + " must be " +
                              requirement + " (got " + std::to_string(value) + ")");
}

}  // namespace

void HorizonReferenceOptions::validate() const {
  if (horizon_steps < 1) fail_field("horizon_steps", ">= 1", horizon_steps);
  if (!std::isfinite(dt_s) || !(dt_s > 0.0)) fail_field("dt_s", "finite and > 0", dt_s);
  if (!std::isfinite(speed_mps) || !(speed_mps > 0.0)) {
    fail_field("speed_mps", "finite and > 0", speed_mps);
  }
  if (!std::isfinite(window_back_m) || !(window_back_m >= 0.0)) {
    fail_field("window_back_m", "finite and >= 0", window_back_m);
  }
  if (!std::isfinite(window_ahead_m) || !(window_ahead_m > 0.0)) {
    fail_field("window_ahead_m", "finite and > 0", window_ahead_m);
  }
}

HorizonReference::HorizonReference(int horizon_steps) {
  if (horizon_steps < 1) {
    throw std::invalid_argument("HorizonReference: horizon_steps must be >= 1 (got " +
                                std::to_string(horizon_steps) + ")");
  }
  pose.setZero(3, horizon_steps + 1);
  curvature_per_m.setZero(horizon_steps + 1);
}

BodyReferenceTracker::BodyReferenceTracker(std::shared_ptr<const Path> path,
                                           const HorizonReferenceOptions& options)
    : path_(std::move(path)), options_(options) {
  if (!path_) throw std::invalid_argument("BodyReferenceTracker: path must not be null");
  options_.validate();
}

void BodyReferenceTracker::reset() noexcept {
  initialised_ = false;
  last_s_m_ = 0.0;
  progress_m_ = 0.0;
}

void BodyReferenceTracker::reset_at(double s_m) noexcept {
  initialised_ = true;
  last_s_m_ = path_->wrap_s(s_m);
  progress_m_ = 0.0;
}

void BodyReferenceTracker::update(double x_m, double y_m, double yaw_hint_rad,
                                  HorizonReference& out) noexcept {
  update(x_m, y_m, yaw_hint_rad, options_.speed_mps * options_.dt_s, out);
}

void BodyReferenceTracker::update(double x_m, double y_m, double yaw_hint_rad, double spacing_m,
                                  HorizonReference& out) noexcept {
  const Path& path = *path_;
  const int n = options_.horizon_steps;
  assert(out.pose.cols() == n + 1 && out.curvature_per_m.size() == n + 1);

  PathProjection projection;
  if (!initialised_) {
    // (Re)acquisition: the nearest point the body is driving along, never one that runs the
    // other way; the plain nearest point only when no point of the path faces its heading.
    const std::optional<PathProjection> ahead = path.project_heading_aware(x_m, y_m, yaw_hint_rad);
    projection = ahead ? *ahead : path.project(x_m, y_m);
    progress_m_ = 0.0;
  } else {
    projection =
        path.project_near(x_m, y_m, last_s_m_, options_.window_back_m, options_.window_ahead_m);
    double delta_m = projection.s_m - last_s_m_;
    if (path.closed()) delta_m = std::remainder(delta_m, path.length_m());  // across s = 0
    progress_m_ += delta_m;
  }
  initialised_ = true;
  last_s_m_ = projection.s_m;
  out.projection = projection;
  out.progress_m = progress_m_;

  if (!(std::isfinite(spacing_m) && spacing_m > 0.0))
    spacing_m = options_.speed_mps * options_.dt_s;
  double previous_tangent_rad = 0.0;
  double yaw_rad = 0.0;
  for (int k = 0; k <= n; ++k) {
    const PathPoint point = path.at_extended(projection.s_m + spacing_m * k);
    if (k == 0) {
      yaw_rad = point.tangent_rad;
      if (std::isfinite(yaw_hint_rad)) {
        yaw_rad += kTwoPi * std::round((yaw_hint_rad - point.tangent_rad) / kTwoPi);
      }
    } else {
      yaw_rad += wrap_angle(point.tangent_rad - previous_tangent_rad);
    }
    previous_tangent_rad = point.tangent_rad;
    out.pose(0, k) = point.x_m;
    out.pose(1, k) = point.y_m;
    out.pose(2, k) = yaw_rad;
    out.curvature_per_m(k) = point.curvature_per_m;
  }
}

}  // namespace hitch::control

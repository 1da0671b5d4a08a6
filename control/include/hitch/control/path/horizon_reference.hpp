#pragma once
/// \file
/// Space-based horizon reference for one body (tractor or trailer): the body projects its own
/// position onto the path, searching a window around its last arc length (the figure-8 crosses
/// itself), and the horizon points are spaced v * Ts along the path from there. Yaw references are
/// the path tangent.

#include <Eigen/Core>
#include <memory>

#include "hitch/control/path/path.hpp"

namespace hitch::control {

/// Configuration of a BodyReferenceTracker. Validate once at startup.
struct HorizonReferenceOptions {
  int horizon_steps = 30;       ///< N: the reference has N + 1 points (k = 0..N), >= 1.
  double dt_s = 0.1;            ///< Ts: sampling time of the horizon, s, > 0.
  double speed_mps = 1.0;       ///< v: commanded speed, m/s, > 0. Point spacing is v * Ts.
  double window_back_m = 2.0;   ///< Search window behind the last arc length, m, >= 0.
  double window_ahead_m = 6.0;  ///< Search window ahead of the last arc length, m, > 0. Must
                                ///< exceed the distance the body travels between two updates.

  /// Throws std::invalid_argument naming the field unless every field is finite and in range.
  void validate() const;
};

/// Reference for one body over the horizon: columns k = 0..N. Storage is allocated once in the
/// constructor; BodyReferenceTracker::update() only overwrites it.
struct HorizonReference {
  /// Allocates N + 1 columns. Throws std::invalid_argument if horizon_steps < 1.
  explicit HorizonReference(int horizon_steps);

  /// Reference poses along the path: rows x_m (m), y_m (m), yaw_rad (rad, unwrapped,
  /// continuous along k). Column k is at arc length projection.s_m + k v Ts.
  Eigen::Matrix<double, 3, Eigen::Dynamic> pose;
  Eigen::VectorXd curvature_per_m;  ///< Signed path curvature at each point, 1/m (N + 1).
  PathProjection projection;        ///< Projection of the body's current position.
  /// Unwrapped arc length travelled since the last reset, m (counts laps on closed paths;
  /// negative when the body moved backwards). 0 at the first update after reset() or
  /// reset_at(s_m): after reset_at(s_m) it is the distance travelled from s_m.
  double progress_m = 0.0;
};

/// Space-based reference of one body. Each update projects the body onto the path
/// within [last s - window_back_m, last s + window_ahead_m] (on the first call after reset(), a
/// global heading-aware projection: Path::project_heading_aware with yaw_hint_rad, or the plain
/// nearest point when nothing faces that heading), then places N + 1 points spaced speed_mps *
/// dt_s along the path starting at the projection (wrapping on closed paths; past the end of an
/// open path they continue straight along its last tangent, Path::at_extended). Yaw references
/// are the path tangent, unwrapped so that the first is within pi of yaw_hint_rad and the rest
/// are continuous along the horizon. One tracker per body; not thread-safe.
class BodyReferenceTracker {
 public:
  /// Validates options (std::invalid_argument naming the field) and rejects a null path.
  BodyReferenceTracker(std::shared_ptr<const Path> path, const HorizonReferenceOptions& options);

  /// The next update() projects globally, heading-aware (use at start-up, after a relocation,
  /// or every sample while the body is not being guided, to keep re-acquiring the path).
  void reset() noexcept;
  /// The next update() searches the window around s_m (m, wrapped or clamped onto the path),
  /// and progress_m counts from s_m.
  void reset_at(double s_m) noexcept;

  /// Computes the reference for a body at (x_m, y_m) (m) with current yaw yaw_hint_rad (rad).
  /// Runs every control step: no allocation, no throw, no I/O. Precondition: `out` was built with
  /// options().horizon_steps (checked by assert in debug builds).
  void update(double x_m, double y_m, double yaw_hint_rad, HorizonReference& out) noexcept;
  /// The same with the points spaced spacing_m (m) apart instead of speed_mps * dt_s: the
  /// distance the body is expected to cover per sample, e.g. mu_hat v Ts with the estimated
  /// longitudinal slip, so that the horizon's references are where the vehicle can be at each
  /// step (with v Ts they run ahead by (1 - mu) v Ts per step and pull the vehicle inwards on
  /// curves). A non-finite or non-positive spacing_m uses speed_mps * dt_s.
  void update(double x_m, double y_m, double yaw_hint_rad, double spacing_m,
              HorizonReference& out) noexcept;

  /// The validated options.
  [[nodiscard]] const HorizonReferenceOptions& options() const noexcept { return options_; }
  /// The path being tracked.
  [[nodiscard]] const Path& path() const noexcept { return *path_; }
  /// Arc length of the last projection (or the reset_at() value), m; meaningful if initialised().
  [[nodiscard]] double last_s_m() const noexcept { return last_s_m_; }
  /// False after construction or reset() until the next update().
  [[nodiscard]] bool initialised() const noexcept { return initialised_; }

 private:
  std::shared_ptr<const Path> path_;
  HorizonReferenceOptions options_;
  bool initialised_ = false;
  double last_s_m_ = 0.0;
  double progress_m_ = 0.0;
};

}  // namespace hitch::control

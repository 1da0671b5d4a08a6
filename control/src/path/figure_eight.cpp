#include "hitch/control/path/figure_eight.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace hitch::control {

void FigureEightOptions::validate() const {
  if (!std::isfinite(radius_m) || !(radius_m > 0.0)) {
    throw std::invalid_argument("FigureEightOptions.radius_m must be finite and > 0 (got " +
                                std::to_string(radius_m) + ")");
  }
  if (!std::isfinite(center_offset_m) || !(center_offset_m > radius_m)) {
    throw std::invalid_argument(
        "FigureEightOptions.center_offset_m must be finite and > radius_m (got " +
        std::to_string(center_offset_m) + ", radius_m " + std::to_string(radius_m) + ")");
  }
}

Path make_figure_eight(const FigureEightOptions& options) {
  options.validate();
  const double r = options.radius_m;
  const double c = options.center_offset_m;
  const double alpha = std::asin(r / c);
  const double ca = std::cos(alpha);
  const double sa = std::sin(alpha);
  const double sweep_rad = kPi + 2.0 * alpha;

  // Tangent points, named by circle and position on it.
  const Eigen::Vector2d left_lower_right(-c * ca * ca, -c * ca * sa);
  const Eigen::Vector2d right_upper_left(c * ca * ca, c * ca * sa);
  const Eigen::Vector2d right_lower_left(c * ca * ca, -c * ca * sa);
  const Eigen::Vector2d left_upper_right(-c * ca * ca, c * ca * sa);

  ArcSegment right_circle;
  right_circle.center_m = Eigen::Vector2d(c, 0.0);
  right_circle.radius_m = r;
  right_circle.start_angle_rad = 0.5 * kPi + alpha;  // at right_upper_left
  right_circle.sweep_rad = -sweep_rad;               // clockwise, ends at right_lower_left

  ArcSegment left_circle;
  left_circle.center_m = Eigen::Vector2d(-c, 0.0);
  left_circle.radius_m = r;
  left_circle.start_angle_rad = 0.5 * kPi - alpha;  // at left_upper_right
  left_circle.sweep_rad = sweep_rad;                // counter-clockwise, ends at left_lower_right

  std::vector<PathSegment> segments{LineSegment{left_lower_right, right_upper_left}, right_circle,
                                    LineSegment{right_lower_left, left_upper_right}, left_circle};
  return Path::from_segments(std::move(segments), /*closed=*/true);
}

}  // namespace hitch::control

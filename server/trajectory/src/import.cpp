// import_trajectory: parse (formats.hpp), resolve name and closedness, check the geometry
// (geometry_checks.hpp), build the Path, the preview and the canonical JSON.

#include "hitch/trajectory/import.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <new>
#include <stdexcept>
#include <utility>

#include "canonical.hpp"
#include "formats.hpp"
#include "geometry_checks.hpp"

namespace hitch::trajectory {
namespace {

[[noreturn]] void invalid(const std::string& field, const std::string& rule) {
  throw std::invalid_argument("ImportOptions." + field + " " + rule);
}

bool finite_positive(double value) noexcept { return std::isfinite(value) && value > 0.0; }

/// Every vertex of a polyline, or lines and arcs sampled every <= 5 deg, falling back to
/// kMaxPreviewPoints points evenly spaced in arc length.
std::vector<Eigen::Vector2d> make_preview(const control::Path& path,
                                          const std::vector<Eigen::Vector2d>& polyline) {
  std::vector<Eigen::Vector2d> preview;
  if (!polyline.empty()) {
    if (polyline.size() + (path.closed() ? 1 : 0) <= kMaxPreviewPoints) {
      preview = polyline;
      if (path.closed()) preview.push_back(polyline.front());
      return preview;
    }
  } else {
    for (std::size_t i = 0; i < path.segments().size(); ++i) {
      const double s0 = path.segment_start_s_m(i);
      const double s1 =
          i + 1 < path.segments().size() ? path.segment_start_s_m(i + 1) : path.length_m();
      std::size_t steps = 1;
      if (const auto* arc = std::get_if<control::ArcSegment>(&path.segments()[i])) {
        steps = static_cast<std::size_t>(std::ceil(std::abs(arc->sweep_rad) / (control::kPi / 36)));
      }
      for (std::size_t k = 0; k < steps && preview.size() <= kMaxPreviewPoints; ++k) {
        const auto p =
            path.at(s0 + (s1 - s0) * static_cast<double>(k) / static_cast<double>(steps));
        preview.emplace_back(p.x_m, p.y_m);
      }
    }
    const auto end = path.at(path.closed() ? 0.0 : path.length_m());
    preview.emplace_back(end.x_m, end.y_m);
    if (preview.size() <= kMaxPreviewPoints) return preview;
    preview.clear();
  }
  const std::size_t count = kMaxPreviewPoints;
  preview.reserve(count);
  for (std::size_t k = 0; k < count; ++k) {
    const double s = path.length_m() * static_cast<double>(k) / static_cast<double>(count - 1);
    const auto p = path.at(k + 1 == count && path.closed() ? 0.0 : s);
    preview.emplace_back(p.x_m, p.y_m);
  }
  return preview;
}

bool parse(std::string_view body, Format format, const ImportOptions& options,
           const vio::FieldFrame& frame, detail::ParsedTrajectory& parsed,
           detail::ProblemList& problems) {
  switch (format) {
    case Format::kJsonSegments: return detail::read_json_segments(body, options, parsed, problems);
    case Format::kJsonPoints:
      return detail::read_json_points(body, options, frame, parsed, problems);
    case Format::kCsv: return detail::read_csv(body, options, frame, parsed, problems);
    case Format::kGeoJson: return detail::read_geojson(body, options, frame, parsed, problems);
  }
  problems.add("bad_options", "unknown format");
  return false;
}

/// Everything of import_trajectory that may throw.
void import_or_throw(std::string_view body, Format format, const ImportOptions& options,
                     std::string_view name_hint, std::optional<bool> closed_hint,
                     ImportResult& result, detail::ProblemList& problems) {
  try {
    options.validate();
  } catch (const std::invalid_argument& e) {
    problems.add("bad_options", e.what());
    return;
  }
  const vio::FieldFrame frame(options.field_origin);
  detail::ParsedTrajectory parsed;
  if (!parse(body, format, options, frame, parsed, problems)) return;

  std::string name = "unnamed";
  if (parsed.name) {
    name = std::move(*parsed.name);
  } else if (!name_hint.empty()) {
    if (!detail::check_name(name_hint, "the name parameter", problems)) return;
    name = std::string(name_hint);
  }
  const bool closed = parsed.closed.value_or(closed_hint.value_or(parsed.closed_inferred));

  double max_abs_curvature_per_m = 0.0;
  std::shared_ptr<const control::Path> path;
  std::string canonical;
  if (parsed.segments_form) {
    if (!detail::check_segments(parsed, closed, options, problems, max_abs_curvature_per_m)) {
      return;
    }
    path = std::make_shared<const control::Path>(
        control::Path::from_segments(detail::to_path_segments(parsed.segments), closed));
    canonical = detail::canonical_segments(name, closed, parsed.segments);
  } else {
    if (!detail::check_points(parsed, closed, options, problems, max_abs_curvature_per_m)) return;
    path = std::make_shared<const control::Path>(
        control::Path::from_polyline(parsed.points_m, closed, options.min_spacing_m));
    canonical = detail::canonical_points(name, closed, parsed.points_m);
  }
  Trajectory trajectory;
  trajectory.name = std::move(name);
  trajectory.closed = closed;
  trajectory.source_format = format;
  trajectory.preview_m = make_preview(*path, parsed.points_m);
  trajectory.canonical_json = std::move(canonical);
  trajectory.length_m = path->length_m();
  trajectory.max_abs_curvature_per_m = max_abs_curvature_per_m;
  trajectory.element_count = parsed.segments_form ? parsed.segments.size() : parsed.points_m.size();
  trajectory.path = std::move(path);
  result.trajectory = std::move(trajectory);
}

}  // namespace

ImportOptions ImportOptions::for_vehicle(const control::VehicleGeometry& geometry,
                                         const control::SteeringLimits& steering) {
  const double steer_rad = steering.tractor_max_rad;
  if (!std::isfinite(steer_rad) || !(steer_rad > 0.0) || !(steer_rad < 0.5 * control::kPi)) {
    throw std::invalid_argument("ImportOptions::for_vehicle: tractor_max_rad must be in (0, pi/2)");
  }
  if (!finite_positive(geometry.tractor_wheelbase_m)) {
    throw std::invalid_argument("ImportOptions::for_vehicle: tractor_wheelbase_m must be > 0");
  }
  ImportOptions options;
  options.max_curvature_per_m = std::tan(steer_rad) / geometry.tractor_wheelbase_m;
  options.curvature_limit_reason = "the tractor steers at most " +
                                   detail::fixed(control::rad_to_deg(steer_rad), 0) + " deg at " +
                                   detail::fixed(geometry.tractor_wheelbase_m, 1) + " m wheelbase";
  return options;
}

void ImportOptions::validate() const {
  (void)vio::FieldFrame(field_origin);  // throws std::invalid_argument naming the rule
  if (!finite_positive(min_spacing_m)) invalid("min_spacing_m", "must be finite and > 0");
  if (!finite_positive(max_curvature_per_m)) {
    invalid("max_curvature_per_m", "must be finite and > 0");
  }
  if (!finite_positive(max_extent_m)) invalid("max_extent_m", "must be finite and > 0");
  if (!std::isfinite(shape_tolerance_m) || shape_tolerance_m < 0.0 || shape_tolerance_m > 0.5) {
    invalid("shape_tolerance_m", "must be within 0..0.5 m");
  }
  if (!finite_positive(max_coordinate_abs_m) || max_coordinate_abs_m < max_extent_m) {
    invalid("max_coordinate_abs_m", "must be finite and >= max_extent_m");
  }
  if (!std::isfinite(max_joint_angle_deg) || !(max_joint_angle_deg > 0.0) ||
      max_joint_angle_deg >= 180.0) {
    invalid("max_joint_angle_deg", "must be within (0, 180)");
  }
  if (max_points < 2 || max_points > 10000000) invalid("max_points", "must be within 2..10^7");
  if (max_segments < 1 || max_segments > 1000000) {
    invalid("max_segments", "must be within 1..10^6");
  }
}

ImportResult import_trajectory(std::string_view body, Format format, const ImportOptions& options,
                               std::string_view name_hint,
                               std::optional<bool> closed_hint) noexcept {
  ImportResult result;
  try {
    detail::ProblemList problems;
    try {
      import_or_throw(body, format, options, name_hint, closed_hint, result, problems);
    } catch (const std::bad_alloc&) {
      result.trajectory.reset();
      problems.add("too_large", "out of memory while importing the upload");
    } catch (const std::exception& e) {
      result.trajectory.reset();
      problems.add("internal", std::string("the import failed unexpectedly: ") + e.what());
    }
    if (!problems.empty()) {
      result.trajectory.reset();
      problems.move_into(result);
    }
  } catch (...) {  // out of memory while reporting: keep whatever fits
    result.trajectory.reset();
  }
  return result;
}

}  // namespace hitch::trajectory

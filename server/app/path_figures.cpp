#include "path_figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "json_values.hpp"

namespace hitch::app {

namespace {

double degrees(double rad) { return rad * 180.0 / control::kPi; }

/// The text snprintf wrote into `buffer` (the figures are short; a longer text is cut).
std::string written(const char* buffer, int n, std::size_t size) {
  if (n < 0) return {};
  return std::string(buffer, std::min(static_cast<std::size_t>(n), size - 1));
}

std::string errors(const runtime::PathFigures& f) {
  char buffer[160];
  const int n = std::snprintf(buffer, sizeof buffer,
                              "%.2f m from the path (limit %.2f m), heading error %.1f deg "
                              "(limit %.0f deg)",
                              f.cross_track_m, f.max_cross_track_m, degrees(f.heading_error_rad),
                              degrees(f.max_heading_rad));
  return written(buffer, n, sizeof buffer);
}

}  // namespace

nlohmann::json path_figures_json(const runtime::PathFigures& f) {
  if (f.body == runtime::Body::kNone) return nullptr;
  return {{"body", runtime::to_string(f.body)},
          {"cross_track_m", finite_or_null(f.cross_track_m)},
          {"heading_error_deg", finite_or_null(degrees(f.heading_error_rad))},
          {"s_m", finite_or_null(f.s_m)},
          {"remaining_m", finite_or_null(f.remaining_m)},
          {"duration_s", finite_or_null(f.duration_s)},
          {"max_cross_track_m", finite_or_null(f.max_cross_track_m)},
          {"max_heading_deg", finite_or_null(degrees(f.max_heading_rad))}};
}

nlohmann::json progress_json(const runtime::PathProgress& p) {
  return {{"done_m", finite_or_null(p.done_m)},
          {"remaining_m", finite_or_null(p.remaining_m)},
          {"time_to_go_s", finite_or_null(p.time_to_go_s)}};
}

std::string describe_acquisition(const runtime::PathFigures& f) {
  if (f.body == runtime::Body::kNone) return "the vehicle is not on the path";
  return "the " + std::string(runtime::to_string(f.body)) + " is " + errors(f);
}

std::string describe_off_path(const runtime::PathFigures& f) {
  if (f.body == runtime::Body::kNone) return "off the path";
  char buffer[32];
  const int n = std::snprintf(buffer, sizeof buffer, ", for %.2f s", f.duration_s);
  return std::string(runtime::to_string(f.body)) + " " + errors(f) +
         written(buffer, n, sizeof buffer);
}

std::string describe_path_end(const runtime::PathFigures& f) {
  if (f.body == runtime::Body::kNone) return "the end of the path";
  const double left_m = std::isfinite(f.remaining_m) ? f.remaining_m : 0.0;
  char buffer[96];
  const int n = std::snprintf(buffer, sizeof buffer,
                              "the tractor reached the end of the path at %.1f m (%.2f m left)",
                              f.s_m, left_m);
  return written(buffer, n, sizeof buffer);
}

}  // namespace hitch::app

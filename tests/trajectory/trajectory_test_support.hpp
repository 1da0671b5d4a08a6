#pragma once
// Helpers of the trajectory import tests: sampled figure-8s, body builders, problem lookup.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdio>
#include <string>
#include <vector>

#include "hitch/control/path/figure_eight.hpp"
#include "hitch/trajectory/import.hpp"

namespace hitch::trajectory::testing {

/// Points of the default figure-8 every `spacing_m` of arc length (a closed loop, start not
/// repeated).
inline std::vector<Eigen::Vector2d> figure_eight_points(double spacing_m) {
  const control::Path path = control::make_figure_eight();
  const auto n = static_cast<std::size_t>(path.length_m() / spacing_m);
  std::vector<Eigen::Vector2d> points;
  for (std::size_t i = 0; i < n; ++i) {
    const auto p = path.at(path.length_m() * static_cast<double>(i) / static_cast<double>(n));
    points.emplace_back(p.x_m, p.y_m);
  }
  return points;
}

/// "%.17g": enough digits to read back the same double.
inline std::string num(double value) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

/// {"name": name, "closed": closed, "points": [[x, y], ...]} with 17 significant digits.
inline std::string points_json(const std::vector<Eigen::Vector2d>& points, bool closed,
                               const std::string& name = "test") {
  std::string body =
      "{\"name\": \"" + name + "\", \"closed\": " + (closed ? "true" : "false") + ", \"points\": [";
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (i > 0) body += ", ";
    body += '[';
    body += num(points[i].x());
    body += ", ";
    body += num(points[i].y());
    body += ']';
  }
  return body + "]}";
}

/// The first problem with `code`, or nullptr.
inline const Problem* find_problem(const ImportResult& result, const std::string& code) {
  for (const Problem& problem : result.problems) {
    if (problem.code == code) return &problem;
  }
  return nullptr;
}

/// All problem codes and messages, for failure output.
inline std::string dump(const ImportResult& result) {
  std::string text;
  for (const Problem& p : result.problems) {
    text += "[" + p.code + "] " + p.message;
    if (p.index) text += " {index " + std::to_string(*p.index) + "}";
    if (p.line) text += " {line " + std::to_string(*p.line) + "}";
    text += "\n";
  }
  return text;
}

}  // namespace hitch::trajectory::testing

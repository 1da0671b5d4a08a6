#pragma once
// Helpers of the trajectory import tests: sampled figure-8s, body builders, problem lookup.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "hitch/control/path/figure_eight.hpp"
#include "hitch/trajectory/import.hpp"
#include "hitch/vio/geodesy.hpp"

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

/// The ways of uploading a polyline, each with the resolution such files usually have.
enum class Upload {
  kJsonField,      ///< JSON points, field metres, 17 significant digits.
  kCsvFieldMm,     ///< CSV x_m,y_m with 3 decimals (1 mm).
  kCsvWgs84,       ///< CSV lon_deg,lat_deg with 7 decimals (1e-7 deg: 7 mm east, 11 mm north).
  kJsonWgs84,      ///< JSON points, "frame": "wgs84", 7 decimals.
  kGeoJson,        ///< GeoJSON Feature with a LineString, 7 decimals (RFC 7946 files, ogr2ogr).
  kGeoJsonDouble,  ///< GeoJSON with 17 significant digits.
};

inline const std::vector<Upload>& all_uploads() {
  static const std::vector<Upload> uploads{Upload::kJsonField, Upload::kCsvFieldMm,
                                           Upload::kCsvWgs84,  Upload::kJsonWgs84,
                                           Upload::kGeoJson,   Upload::kGeoJsonDouble};
  return uploads;
}

inline const char* upload_name(Upload upload) {
  switch (upload) {
    case Upload::kJsonField: return "JSON points (field m)";
    case Upload::kCsvFieldMm: return "CSV x_m,y_m (1 mm)";
    case Upload::kCsvWgs84: return "CSV lon,lat (1e-7 deg)";
    case Upload::kJsonWgs84: return "JSON points wgs84 (1e-7 deg)";
    case Upload::kGeoJson: return "GeoJSON LineString (1e-7 deg)";
    case Upload::kGeoJsonDouble: return "GeoJSON LineString (double)";
  }
  return "?";
}

inline Format format_of(Upload upload) {
  switch (upload) {
    case Upload::kJsonField:
    case Upload::kJsonWgs84: return Format::kJsonPoints;
    case Upload::kCsvFieldMm:
    case Upload::kCsvWgs84: return Format::kCsv;
    case Upload::kGeoJson:
    case Upload::kGeoJsonDouble: return Format::kGeoJson;
  }
  return Format::kJsonPoints;
}

inline std::string fixed_text(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

/// The upload text of a polyline (field metres) as `upload`. If `jitter` is given, every WGS84
/// coordinate (or, in field metres, every coordinate) is first moved by a uniform random amount
/// of up to half a unit of the format's last digit, as a different tool or a different rounding
/// could have written it.
inline std::string upload_text(const std::vector<Eigen::Vector2d>& points, bool closed,
                               Upload upload, std::mt19937* jitter = nullptr) {
  const vio::FieldFrame frame(vio::kDefaultFieldOrigin);
  const auto move = [&](double value, double unit) {
    if (jitter == nullptr) return value;
    return value + std::uniform_real_distribution<double>(-0.5 * unit, 0.5 * unit)(*jitter);
  };
  const bool geodetic = upload != Upload::kJsonField && upload != Upload::kCsvFieldMm;
  std::vector<std::pair<std::string, std::string>> rows;  // (x or lon, y or lat)
  for (const Eigen::Vector2d& p : points) {
    if (!geodetic) {
      if (upload == Upload::kCsvFieldMm) {
        rows.emplace_back(fixed_text(move(p.x(), 1e-3), 3), fixed_text(move(p.y(), 1e-3), 3));
      } else {
        rows.emplace_back(num(move(p.x(), 1e-9)), num(move(p.y(), 1e-9)));
      }
      continue;
    }
    const auto geo = frame.to_geodetic(vio::EastNorth{p.x(), p.y()});
    if (upload == Upload::kGeoJsonDouble) {
      rows.emplace_back(num(move(geo->longitude_deg, 1e-14)), num(move(geo->latitude_deg, 1e-14)));
    } else {
      rows.emplace_back(fixed_text(move(geo->longitude_deg, 1e-7), 7),
                        fixed_text(move(geo->latitude_deg, 1e-7), 7));
    }
  }
  std::string body;
  switch (upload) {
    case Upload::kCsvFieldMm:
    case Upload::kCsvWgs84:
      body = upload == Upload::kCsvFieldMm ? "x_m,y_m\n" : "lon_deg,lat_deg\n";
      for (const auto& [a, b] : rows) body += a + "," + b + "\n";
      return body;
    case Upload::kJsonField:
    case Upload::kJsonWgs84:
      body = std::string("{\"closed\": ") + (closed ? "true" : "false") +
             (upload == Upload::kJsonWgs84 ? ", \"frame\": \"wgs84\"" : "") + ", \"points\": [";
      break;
    case Upload::kGeoJson:
    case Upload::kGeoJsonDouble:
      body = std::string(R"({"type": "Feature", "properties": {"closed": )") +
             (closed ? "true" : "false") +
             R"(}, "geometry": {"type": "LineString", "coordinates": [)";
      break;
  }
  for (std::size_t i = 0; i < rows.size(); ++i) {
    body += (i > 0 ? ", [" : "[") + rows[i].first + ", " + rows[i].second + "]";
  }
  return body + (format_of(upload) == Format::kGeoJson ? "]}}" : "]}");
}

/// Imports a polyline uploaded as `upload` (closedness from the body; CSV from the hint).
inline ImportResult import_as(const std::vector<Eigen::Vector2d>& points, bool closed,
                              Upload upload, std::mt19937* jitter = nullptr,
                              const ImportOptions& options = {}) {
  return import_trajectory(upload_text(points, closed, upload, jitter), format_of(upload), options,
                           "test", closed);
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

// CSV: a header naming the columns, then one point a line (docs/trajectories.md).

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <string>
#include <vector>

#include "formats.hpp"

namespace hitch::trajectory::detail {
namespace {

constexpr std::string_view kAcceptedHeaders = "x_m,y_m or lon_deg,lat_deg or lat_deg,lon_deg";

std::string_view trim(std::string_view text) noexcept {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t");
  return text.substr(first, last - first + 1);
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t begin = 0;
  while (true) {
    const auto comma = line.find(',', begin);
    fields.push_back(trim(line.substr(begin, comma - begin)));
    if (comma == std::string_view::npos) break;
    begin = comma + 1;
  }
  return fields;
}

std::string quoted(std::string_view text) {
  std::string shown(text.substr(0, 40));
  for (char& c : shown) {
    if (static_cast<unsigned char>(c) < 0x20) c = '?';
  }
  return "\"" + shown + (text.size() > 40 ? "...\"" : "\"");
}

enum class ParseStatus { kOk, kNotNumber, kOutOfRange, kNotFinite };

/// A whole field as a double (an optional leading '+'), locale-independent.
ParseStatus parse_double(std::string_view text, double& value) noexcept {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return ParseStatus::kNotNumber;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  if (result.ptr != text.data() + text.size()) return ParseStatus::kNotNumber;
  if (result.ec == std::errc::result_out_of_range) return ParseStatus::kOutOfRange;
  if (result.ec != std::errc()) return ParseStatus::kNotNumber;
  return std::isfinite(value) ? ParseStatus::kOk : ParseStatus::kNotFinite;
}

/// The column layout from the header line.
struct Columns {
  std::size_t count = 0;
  std::size_t first = 0;   ///< x_m or lon_deg.
  std::size_t second = 0;  ///< y_m or lat_deg.
  bool geodetic = false;
  std::string first_name;
  std::string second_name;
};

std::optional<Columns> read_header(std::string_view line, std::size_t line_number,
                                   ProblemList& problems) {
  const auto fields = split(line);
  std::vector<std::string> names;
  for (const auto field : fields) {
    std::string name(field);
    std::transform(name.begin(), name.end(), name.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    const bool known = name == "x_m" || name == "y_m" || name == "lon_deg" || name == "lat_deg";
    if (known && std::find(names.begin(), names.end(), name) != names.end()) {
      problems.add(
          "bad_csv",
          "line " + std::to_string(line_number) + ": the header names " + quoted(name) + " twice",
          std::nullopt, line_number);
      return std::nullopt;
    }
    names.push_back(std::move(name));
  }
  const auto find = [&](std::string_view name) -> std::optional<std::size_t> {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) return std::nullopt;
    return static_cast<std::size_t>(it - names.begin());
  };
  const auto x = find("x_m");
  const auto y = find("y_m");
  const auto lon = find("lon_deg");
  const auto lat = find("lat_deg");
  Columns columns;
  columns.count = fields.size();
  const bool field = x && y;
  const bool geo = lon && lat;
  if (field == geo) {
    std::string message = "line " + std::to_string(line_number) + ": the header " + quoted(line) +
                          " must name the columns " + std::string(kAcceptedHeaders);
    if (field) message += ", not both kinds";
    if (fields.size() == 1 && line.find_first_of(";\t") != std::string_view::npos) {
      message += " (separate the columns with commas)";
    }
    double unused = 0.0;
    if (!fields.empty() && parse_double(fields[0], unused) != ParseStatus::kNotNumber) {
      message += " (the first line is the header; it is missing)";
    }
    problems.add("bad_csv", std::move(message), std::nullopt, line_number);
    return std::nullopt;
  }
  columns.geodetic = geo;
  columns.first = geo ? *lon : *x;
  columns.second = geo ? *lat : *y;
  columns.first_name = geo ? "lon_deg" : "x_m";
  columns.second_name = geo ? "lat_deg" : "y_m";
  return columns;
}

/// Reads one number column of a data row; reports bad_csv / not_finite.
std::optional<double> read_cell(std::string_view text, const std::string& column,
                                const std::string& where, std::size_t point,
                                std::size_t line_number, ProblemList& problems) {
  double value = 0.0;
  switch (parse_double(text, value)) {
    case ParseStatus::kOk: return value;
    case ParseStatus::kNotNumber:
      problems.add("bad_csv",
                   where + ": " + column + " " + quoted(text) +
                       (text.empty() ? " is empty" : " is not a number"),
                   point, line_number);
      return std::nullopt;
    case ParseStatus::kOutOfRange:
      problems.add("not_finite",
                   where + ": " + column + " " + quoted(text) + " is out of the range of a double",
                   point, line_number);
      return std::nullopt;
    case ParseStatus::kNotFinite:
      problems.add("not_finite", where + ": " + column + " " + quoted(text) + " is not finite",
                   point, line_number);
      return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace

bool read_csv(std::string_view body, const ImportOptions& options, const vio::FieldFrame& frame,
              ParsedTrajectory& parsed, ProblemList& problems) {
  if (body.substr(0, 3) == "\xEF\xBB\xBF") body.remove_prefix(3);  // UTF-8 BOM
  std::optional<Columns> columns;
  std::size_t rows = 0;  // data rows, including those over the limit
  std::size_t line_number = 0;
  std::size_t begin = 0;
  while (begin < body.size()) {
    const auto newline = body.find('\n', begin);
    std::string_view line = body.substr(begin, newline - begin);
    begin = newline == std::string_view::npos ? body.size() : newline + 1;
    ++line_number;
    if (const auto hash = line.find('#'); hash != std::string_view::npos)
      line = line.substr(0, hash);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    line = trim(line);
    if (line.empty()) continue;
    if (!columns) {
      columns = read_header(line, line_number, problems);
      if (!columns) return false;
      continue;
    }
    const std::size_t point = rows++;
    if (point >= options.max_points) continue;  // only counted
    const std::string where =
        "line " + std::to_string(line_number) + ": point " + std::to_string(point);
    const auto fields = split(line);
    if (fields.size() != columns->count) {
      problems.add("bad_csv",
                   where + " has " + std::to_string(fields.size()) + " field" +
                       (fields.size() == 1 ? "" : "s") + "; the header has " +
                       std::to_string(columns->count),
                   point, line_number);
      continue;
    }
    const auto a =
        read_cell(fields[columns->first], columns->first_name, where, point, line_number, problems);
    const auto b = read_cell(fields[columns->second], columns->second_name, where, point,
                             line_number, problems);
    if (!a || !b) continue;
    PointSource source;
    source.line = line_number;
    std::optional<Eigen::Vector2d> xy = Eigen::Vector2d(*a, *b);
    if (columns->geodetic) {
      source.geodetic = true;
      source.longitude_deg = *a;
      source.latitude_deg = *b;
      xy = geodetic_to_field(*a, *b, frame, where, problems, point, line_number);
    }
    if (!xy || !check_field_xy(xy->x(), xy->y(), where, options, problems, point, line_number)) {
      continue;
    }
    parsed.points_m.push_back(*xy);
    parsed.sources.push_back(source);
  }
  if (!columns) {
    problems.add("bad_csv", "the body has no header line (" + std::string(kAcceptedHeaders) + ")");
    return false;
  }
  if (rows > options.max_points) {
    problems.add("too_many_points", "the upload has " + std::to_string(rows) +
                                        " points; the limit is " +
                                        std::to_string(options.max_points) + " (max_points)");
  }
  return problems.empty();
}

}  // namespace hitch::trajectory::detail

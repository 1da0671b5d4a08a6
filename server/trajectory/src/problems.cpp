#include "problems.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <utility>

namespace hitch::trajectory::detail {
namespace {
/// Length of the valid UTF-8 sequence starting at s[i], or 0.
std::size_t utf8_sequence(std::string_view s, std::size_t i) noexcept {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  std::size_t n = 0;
  std::uint32_t code = 0;
  if (c < 0x80) return 1;
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
    code = c & 0x1Fu;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    code = c & 0x0Fu;
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    code = c & 0x07u;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0u) != 0x80u) return 0;
    code = (code << 6) | (byte(i + k) & 0x3Fu);
  }
  const bool overlong = (n == 3 && code < 0x800) || (n == 4 && code < 0x10000);
  const bool surrogate = code >= 0xD800 && code <= 0xDFFF;
  if (overlong || surrogate || code > 0x10FFFF) return 0;
  return n;
}
}  // namespace

void ProblemList::add(std::string code, std::string message, std::optional<std::size_t> index,
                      std::optional<std::size_t> line) {
  if (problems_.size() >= kMaxProblems) {
    ++omitted_;
    return;
  }
  // Messages quote the upload (and nlohmann's "last read"), which may be anything: keep them
  // valid UTF-8 without control characters, so that they can be sent as JSON as they are.
  for (std::size_t i = 0; i < message.size();) {
    const std::size_t n = utf8_sequence(message, i);
    const auto c = static_cast<unsigned char>(message[i]);
    if (n == 0 || c < 0x20 || c == 0x7F) {
      message[i++] = '?';
    } else {
      i += n;
    }
  }
  problems_.push_back(Problem{std::move(code), std::move(message), index, line});
}

void ProblemList::move_into(ImportResult& result) {
  result.problems = std::move(problems_);
  result.omitted_problems = omitted_;
  problems_.clear();
  omitted_ = 0;
}

std::string fixed(double value, int decimals) {
  if (!std::isfinite(value)) return std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf");
  std::array<char, 400> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value,
                                    std::chars_format::fixed, decimals);
  if (result.ec != std::errc()) return shortest(value);
  std::string text(buffer.data(), result.ptr);
  // "-0.00" for a tiny negative value reads as a sign that is not there.
  if (text.front() == '-' && text.find_first_not_of("-0.") == std::string::npos) text.erase(0, 1);
  return text;
}

std::pair<std::string, std::string> fixed_pair(double value, double limit, int decimals) {
  std::pair<std::string, std::string> texts{fixed(value, decimals), fixed(limit, decimals)};
  for (int d = decimals + 1; value != limit && texts.first == texts.second && d <= 17; ++d) {
    texts = {fixed(value, d), fixed(limit, d)};
  }
  return texts;
}

void append_shortest(std::string& out, double value) {
  if (value == 0.0) value = 0.0;  // -0 -> 0
  std::array<char, 40> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  out.append(buffer.data(), result.ptr);
}

std::string shortest(double value) {
  std::string out;
  append_shortest(out, value);
  return out;
}

std::size_t line_of(std::string_view body, std::size_t offset) noexcept {
  const std::size_t end = std::min(offset, body.size());
  return 1 + static_cast<std::size_t>(std::count(body.begin(), body.begin() + end, '\n'));
}

std::string describe_point(const ParsedTrajectory& parsed, std::size_t index) {
  std::string text;
  const PointSource* source = index < parsed.sources.size() ? &parsed.sources[index] : nullptr;
  if (source != nullptr && source->line > 0) text += "line " + std::to_string(source->line) + ": ";
  text += "point " + std::to_string(index) + " (";
  if (source != nullptr && source->geodetic) {
    text += "lon " + fixed(source->longitude_deg, 7) + ", lat " + fixed(source->latitude_deg, 7) +
            " -> ";
  }
  const Eigen::Vector2d& p = parsed.points_m[index];
  text += "x " + fixed(p.x(), 2) + ", y " + fixed(p.y(), 2) + ")";
  return text;
}

bool check_field_xy(double x_m, double y_m, const std::string& what, const ImportOptions& options,
                    ProblemList& problems, std::optional<std::size_t> index,
                    std::optional<std::size_t> line) {
  if (!std::isfinite(x_m) || !std::isfinite(y_m)) {
    problems.add("not_finite", what + ": coordinates must be finite numbers", index, line);
    return false;
  }
  if (std::abs(x_m) > options.max_coordinate_abs_m ||
      std::abs(y_m) > options.max_coordinate_abs_m) {
    problems.add("bad_value",
                 what + " (x " + shortest(x_m) + ", y " + shortest(y_m) +
                     "): a coordinate exceeds " + shortest(options.max_coordinate_abs_m) +
                     " m in magnitude (max_coordinate_abs_m); coordinates are field metres",
                 index, line);
    return false;
  }
  return true;
}

std::optional<Eigen::Vector2d> geodetic_to_field(double longitude_deg, double latitude_deg,
                                                 const vio::FieldFrame& frame,
                                                 const std::string& what, ProblemList& problems,
                                                 std::optional<std::size_t> index,
                                                 std::optional<std::size_t> line) {
  if (!std::isfinite(longitude_deg) || !std::isfinite(latitude_deg)) {
    problems.add("not_finite", what + ": longitude and latitude must be finite numbers", index,
                 line);
    return std::nullopt;
  }
  if (std::abs(latitude_deg) > 90.0 || std::abs(longitude_deg) > 180.0) {
    std::string message = what + " (lon " + shortest(longitude_deg) + ", lat " +
                          shortest(latitude_deg) +
                          "): longitude must be within -180..180 deg and latitude within -90..90";
    if (std::abs(latitude_deg) > 90.0 && std::abs(longitude_deg) <= 90.0) {
      message += " (swapped? the order is longitude first)";
    }
    problems.add("bad_value", std::move(message), index, line);
    return std::nullopt;
  }
  const auto east_north = frame.to_east_north(latitude_deg, longitude_deg);
  if (!east_north) {
    problems.add("bad_value", what + ": cannot be converted to the field frame", index, line);
    return std::nullopt;
  }
  return Eigen::Vector2d(east_north->east_m, east_north->north_m);
}

bool check_name(std::string_view name, std::string_view what, ProblemList& problems) {
  const std::string where(what);
  if (name.empty()) {
    problems.add("bad_value", where + " is empty");
    return false;
  }
  if (name.size() > kMaxNameBytes) {
    problems.add("bad_value", where + " is " + std::to_string(name.size()) +
                                  " bytes long; the limit is " + std::to_string(kMaxNameBytes));
    return false;
  }
  for (std::size_t i = 0; i < name.size();) {
    const auto c = static_cast<unsigned char>(name[i]);
    if (c < 0x20 || c == 0x7F) {
      problems.add("bad_value",
                   where + " contains a control character at byte " + std::to_string(i));
      return false;
    }
    const std::size_t n = utf8_sequence(name, i);
    if (n == 0) {
      problems.add("bad_value", where + " is not valid UTF-8 (byte " + std::to_string(i) + ")");
      return false;
    }
    i += n;
  }
  return true;
}

}  // namespace hitch::trajectory::detail

#pragma once
// Private: JSON parsing with bounded depth, array lengths and value count, through nlohmann's
// SAX interface (no recursion, no DOM beyond the limits), with problems that say where.

#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>

#include "problems.hpp"

namespace hitch::trajectory::detail {

/// Limits of parse_bounded_json.
struct JsonLimits {
  std::size_t max_depth = kMaxJsonDepth;
  std::size_t max_points = 100000;   ///< Arrays under a "points" or "coordinates" key.
  std::size_t max_segments = 10000;  ///< Arrays under a "segments" key.
};

/// Parses `body` (strict JSON: no comments, NaN or Infinity, one value, duplicate keys
/// rejected). Returns the document, or nullopt after adding one problem: bad_json (syntax, with
/// line, column and the path reached, e.g. "points[17][0]"; too deep; duplicate key),
/// not_finite (a number that overflows a double, such as 1e400), too_many_points /
/// too_many_segments (with the full count; the array is only counted past the limit) or
/// too_large (more values than the limits allow in total).
std::optional<nlohmann::json> parse_bounded_json(std::string_view body, const JsonLimits& limits,
                                                 ProblemList& problems);

}  // namespace hitch::trajectory::detail

#pragma once
/// \file
/// Trajectory import: parse an uploaded body, validate it against ImportOptions, and build the
/// control::Path, the preview and the canonical JSON (docs/trajectories.md).

#include <optional>
#include <string>
#include <string_view>

#include "hitch/trajectory/import_options.hpp"
#include "hitch/trajectory/trajectory.hpp"

namespace hitch::trajectory {

/// Picks the format of an upload from its Content-Type (parameters such as charset ignored,
/// case-insensitive) and, where that is not decisive, from the body:
///   text/csv, application/csv           -> kCsv
///   application/geo+json                -> kGeoJson
///   application/json, any other +json   -> by the body's top-level keys: "segments" ->
///       kJsonSegments, "points" -> kJsonPoints, "type"/"features"/"geometry"/"coordinates" ->
///       kGeoJson; none of them (or not parseable) -> kJsonPoints, whose import then says why
///   "", text/plain, application/octet-stream -> as application/json if the body starts with
///       '{' (after whitespace and a UTF-8 BOM), else kCsv
///   anything else                       -> nullopt (unsupported media type)
/// Reads at most the body's first top-level keys (stops early); never throws.
[[nodiscard]] std::optional<Format> detect_format(std::string_view content_type,
                                                  std::string_view body) noexcept;

/// Parses and validates `body` as `format`. name_hint and closed_hint fill in what the body
/// does not say (CSV never says; JSON and GeoJSON values win over the hints). On success the
/// result holds a Trajectory whose path is built with control::Path::from_segments or
/// from_polyline; otherwise up to kMaxProblems problems, in stages: syntax (parsing stops at the
/// first syntax error), then values and sizes, then geometry (out_of_field, too_close,
/// discontinuous, kink, curvature_too_high: the worst curvature offenders first).
/// Invalid options give one "bad_options" problem. Never throws (out of memory gives
/// "too_large"); O(size of body) apart from sorting the curvature offenders. Thread-safe: no
/// shared state (each call builds its own vio::FieldFrame).
[[nodiscard]] ImportResult import_trajectory(std::string_view body, Format format,
                                             const ImportOptions& options,
                                             std::string_view name_hint = {},
                                             std::optional<bool> closed_hint = {}) noexcept;

/// The kJsonSegments text of a path (e.g. control::make_figure_eight()), in the canonical form:
/// importing it gives back the same segments (angles in degrees, round trip within 1e-15 rad)
/// and a canonical_json identical to this text. Throws std::invalid_argument if name has
/// control characters, is not UTF-8 or is longer than kMaxNameBytes.
[[nodiscard]] std::string export_segments_json(const control::Path& path, std::string_view name);

}  // namespace hitch::trajectory

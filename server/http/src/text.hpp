#pragma once
// Text helpers of the HTTP server (pure, no Beast): case-insensitive comparison, percent
// decoding and request-target parsing.

#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace hitch::http::detail {

[[nodiscard]] bool iequals(std::string_view a, std::string_view b) noexcept;
[[nodiscard]] std::string to_lower(std::string_view text);

/// Decodes %XX escapes (and '+' as a space when plus_is_space). nullopt for a malformed escape
/// or an encoded NUL (%00), which no path or parameter may contain.
[[nodiscard]] std::optional<std::string> percent_decode(std::string_view text, bool plus_is_space);

struct Target {
  std::string path;                          ///< Decoded; starts with '/'.
  std::map<std::string, std::string> query;  ///< Decoded; the first of repeated keys wins.
};

/// Splits an origin-form request target ("/a/b?x=1&y"). nullopt when it does not start with
/// '/' (absolute-form, "*") or has a malformed escape.
[[nodiscard]] std::optional<Target> parse_target(std::string_view target);

}  // namespace hitch::http::detail

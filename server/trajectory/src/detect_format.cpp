// Format names and detect_format (content type first, then the body's top-level keys).

#include <algorithm>
#include <cctype>
#include <nlohmann/json.hpp>
#include <string>

#include "hitch/trajectory/import.hpp"

namespace hitch::trajectory {
namespace {

using nlohmann::json;

/// Stops the parse as soon as a top-level key tells the format; never builds a document.
class SniffSax {
 public:
  std::optional<Format> found;

  bool null() { return true; }
  bool boolean(bool /*value*/) { return true; }
  bool number_integer(json::number_integer_t /*value*/) { return true; }
  bool number_unsigned(json::number_unsigned_t /*value*/) { return true; }
  bool number_float(json::number_float_t /*value*/, const json::string_t& /*text*/) { return true; }
  bool string(json::string_t& /*value*/) { return true; }
  bool binary(json::binary_t& /*value*/) { return false; }
  bool start_object(std::size_t /*size*/) { return ++depth_ <= kMaxJsonDepth; }
  bool start_array(std::size_t /*size*/) { return ++depth_ <= kMaxJsonDepth; }
  bool end_object() { return --depth_, true; }
  bool end_array() { return --depth_, true; }
  bool key(json::string_t& key) {
    if (depth_ != 1) return true;
    if (key == "segments") {
      found = Format::kJsonSegments;
    } else if (key == "points") {
      found = Format::kJsonPoints;
    } else if (key == "type" || key == "features" || key == "geometry" || key == "coordinates") {
      found = Format::kGeoJson;
    }
    return !found;  // stop once known
  }
  bool parse_error(std::size_t /*position*/, const std::string& /*token*/,
                   const json::exception& /*error*/) {
    return false;
  }

 private:
  std::size_t depth_ = 0;
};

std::string lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

Format sniff_json(std::string_view body) {
  SniffSax sax;
  try {
    json::sax_parse(body.begin(), body.end(), &sax, json::input_format_t::json, true, false);
  } catch (...) {
    return Format::kJsonPoints;
  }
  return sax.found.value_or(Format::kJsonPoints);
}

}  // namespace

std::string_view format_name(Format format) noexcept {
  switch (format) {
    case Format::kJsonSegments: return "json_segments";
    case Format::kJsonPoints: return "json_points";
    case Format::kCsv: return "csv";
    case Format::kGeoJson: return "geojson";
  }
  return "unknown";
}

std::optional<Format> format_from_name(std::string_view name) noexcept {
  for (const Format f :
       {Format::kJsonSegments, Format::kJsonPoints, Format::kCsv, Format::kGeoJson}) {
    if (format_name(f) == name) return f;
  }
  return std::nullopt;
}

std::optional<Format> detect_format(std::string_view content_type, std::string_view body) noexcept {
  try {
    std::string media = lower(content_type.substr(0, content_type.find(';')));
    media.erase(0, media.find_first_not_of(" \t"));
    media.erase(media.find_last_not_of(" \t") + 1);
    if (media == "text/csv" || media == "application/csv") return Format::kCsv;
    if (media == "application/geo+json") return Format::kGeoJson;
    const bool json_type =
        media == "application/json" || (media.size() > 5 && media.ends_with("+json"));
    if (json_type) return sniff_json(body);
    if (media.empty() || media == "text/plain" || media == "application/octet-stream") {
      std::string_view rest = body;
      if (rest.substr(0, 3) == "\xEF\xBB\xBF") rest.remove_prefix(3);
      const auto first = rest.find_first_not_of(" \t\r\n");
      if (first != std::string_view::npos && rest[first] == '{') return sniff_json(body);
      return Format::kCsv;
    }
    return std::nullopt;
  } catch (...) {
    return std::nullopt;
  }
}

}  // namespace hitch::trajectory

// Helpers shared by the API's routes: JSON bodies and answers, query parameters, store errors.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <ctime>

#include "api/api_state.hpp"
#include "hitch/runtime/supervisor.hpp"
#include "path_figures.hpp"

namespace hitch::app::api {

namespace {

/// Deepest nesting of objects and arrays in `text`, outside strings (a scan before parsing, so
/// that no parser recursion ever sees a deep document).
std::size_t nesting_depth(std::string_view text) {
  std::size_t depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '{' || c == '[') {
      deepest = std::max(deepest, ++depth);
    } else if ((c == '}' || c == ']') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

bool all_finite(const nlohmann::json& j) {
  if (j.is_number_float()) return std::isfinite(j.get<double>());
  if (j.is_structured()) {
    for (const auto& v : j) {
      if (!all_finite(v)) return false;
    }
  }
  return true;
}

http::Response bad_parameter(std::string_view name, std::string_view why) {
  return http::json_error(400, "bad_parameter",
                          "query parameter '" + std::string(name) + "' " + std::string(why));
}

}  // namespace

http::Response json_response(int status, const nlohmann::json& body) {
  http::Response r;
  r.status = status;
  r.body = body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  return r;
}

nlohmann::json answer_body(const runtime::RequestResult& result) {
  return {{"accepted", result.accepted},
          {"mode", runtime::to_string(result.mode)},
          {"state", runtime::to_string(result.state)}};
}

http::Response refused(const runtime::RequestResult& result, std::string_view what) {
  std::string message = std::string(what) + " refused: ";
  switch (result.refusal) {
    case runtime::Refusal::kModeOff:
      message += "the mode is off; choose a controller structure first";
      break;
    case runtime::Refusal::kFaultActive: {
      message += "faults active:";
      for (const auto& f : fault_array(result.faults)) {
        message += ' ';
        message += f.get<std::string>();
      }
      break;
    }
    case runtime::Refusal::kInitialising: message += "the estimator is still warming up"; break;
    case runtime::Refusal::kAlreadyEngaged: message += "guidance is already engaged"; break;
    case runtime::Refusal::kNotEngaged: message += "guidance is not engaged"; break;
    case runtime::Refusal::kQueueFull: message += "the runtime is busy; retry"; break;
    case runtime::Refusal::kTimeout: message += "the control loop did not answer in time"; break;
    case runtime::Refusal::kStopped: message += "the control runtime is not running"; break;
    case runtime::Refusal::kEngaged:
      message += "not while guidance is engaged; disengage first";
      break;
    case runtime::Refusal::kNotOnPath:
      message += describe_acquisition(result.figures) +
                 ": drive onto the path, in its direction of travel, first";
      break;
    case runtime::Refusal::kPathComplete:
      message += describe_path_end(result.figures) +
                 ": activate a path, or drive back onto this one, to engage again";
      break;
    case runtime::Refusal::kNone: message += "no reason given"; break;
  }
  nlohmann::json body = {{"error",
                          {{"code", "refused"},
                           {"message", message},
                           {"refusal", runtime::to_string(result.refusal)},
                           {"faults", fault_array(result.faults)},
                           {"mode", runtime::to_string(result.mode)},
                           {"state", runtime::to_string(result.state)}}}};
  if (result.refusal == runtime::Refusal::kNotOnPath) {
    body["error"]["acquisition"] = path_figures_json(result.figures);
  } else if (result.refusal == runtime::Refusal::kPathComplete) {
    body["error"]["path"] = path_figures_json(result.figures);
  }
  return json_response(409, body);
}

std::string media_type(const http::Request& request) {
  const auto value = request.header("content-type");
  if (!value) return {};
  std::string type(value->substr(0, value->find(';')));
  while (!type.empty() && (type.back() == ' ' || type.back() == '\t')) type.pop_back();
  while (!type.empty() && (type.front() == ' ' || type.front() == '\t')) type.erase(0, 1);
  std::transform(type.begin(), type.end(), type.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return type;
}

std::variant<nlohmann::json, http::Response> parse_control_body(const http::Request& request,
                                                                std::size_t max_bytes) {
  const bool blank = std::all_of(request.body.begin(), request.body.end(), [](char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n';
  });
  if (blank) return nlohmann::json::object();
  const std::string type = media_type(request);
  if (type != "application/json") {
    return http::json_error(415, "unsupported_media_type",
                            "the body must be application/json (got " +
                                (type.empty() ? "no Content-Type" : type) + ")");
  }
  if (request.body.size() > max_bytes) {
    return http::json_error(413, "body_too_large",
                            "the body has " + std::to_string(request.body.size()) +
                                " bytes; this route accepts at most " + std::to_string(max_bytes));
  }
  if (nesting_depth(request.body) > 8) {
    return http::json_error(400, "bad_json", "the body is nested deeper than 8 levels");
  }
  // A repeated member would otherwise be resolved silently (the last one wins): refuse it, as
  // the trajectory importer does. The parser's callback sees every key with its depth.
  std::vector<std::vector<std::string>> keys_by_depth;
  bool duplicate = false;
  const nlohmann::json::parser_callback_t check = [&](int depth,
                                                      nlohmann::json::parse_event_t event,
                                                      nlohmann::json& parsed) {
    const auto d = static_cast<std::size_t>(depth);
    if (event == nlohmann::json::parse_event_t::object_start) {
      if (keys_by_depth.size() <= d) keys_by_depth.resize(d + 1);
      keys_by_depth[d].clear();
    } else if (event == nlohmann::json::parse_event_t::key && d >= 1 && keys_by_depth.size() >= d) {
      std::vector<std::string>& seen = keys_by_depth[d - 1];
      const std::string& key = parsed.get_ref<const std::string&>();
      duplicate = duplicate || std::find(seen.begin(), seen.end(), key) != seen.end();
      seen.push_back(key);
    }
    return true;
  };
  nlohmann::json body = nlohmann::json::parse(request.body, check, false);
  if (duplicate) return http::json_error(400, "bad_json", "a member is repeated in an object");
  if (body.is_discarded()) {
    return http::json_error(400, "bad_json",
                            "the body is not valid JSON (NaN, Infinity and numbers beyond "
                            "double range are not JSON)");
  }
  if (!body.is_object()) return http::json_error(400, "bad_json", "the body must be an object");
  if (!all_finite(body)) return http::json_error(400, "bad_json", "a number is not finite");
  return body;
}

std::optional<http::Response> reject_unknown_fields(
    const nlohmann::json& body, std::initializer_list<std::string_view> allowed) {
  for (const auto& [key, value] : body.items()) {
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      return http::json_error(400, "unknown_field", "unknown member '" + key + "' in the body");
    }
  }
  return std::nullopt;
}

std::variant<std::optional<std::int64_t>, http::Response> query_int(const http::Request& request,
                                                                    std::string_view name,
                                                                    std::int64_t min,
                                                                    std::int64_t max) {
  const auto it = request.query.find(std::string(name));
  if (it == request.query.end()) return std::optional<std::int64_t>{};
  const std::string& text = it->second;
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc{} || end != text.data() + text.size() || text.empty()) {
    return bad_parameter(name, "must be an integer (got '" + text.substr(0, 40) + "')");
  }
  if (value < min || value > max) {
    return bad_parameter(name, "must be in [" + std::to_string(min) + ", " + std::to_string(max) +
                                   "] (got " + text + ")");
  }
  return std::optional<std::int64_t>{value};
}

std::variant<std::optional<double>, http::Response> query_double(const http::Request& request,
                                                                 std::string_view name) {
  const auto it = request.query.find(std::string(name));
  if (it == request.query.end()) return std::optional<double>{};
  const std::string& text = it->second;
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc{} || end != text.data() + text.size() || text.empty() ||
      !std::isfinite(value)) {
    return bad_parameter(name, "must be a finite number (got '" + text.substr(0, 40) + "')");
  }
  return std::optional<double>{value};
}

std::variant<std::optional<bool>, http::Response> query_bool(const http::Request& request,
                                                             std::string_view name) {
  const auto it = request.query.find(std::string(name));
  if (it == request.query.end()) return std::optional<bool>{};
  if (it->second == "true" || it->second == "1" || it->second.empty()) {
    return std::optional<bool>{true};
  }
  if (it->second == "false" || it->second == "0") return std::optional<bool>{false};
  return bad_parameter(name, "must be true or false (got '" + it->second.substr(0, 40) + "')");
}

std::variant<std::optional<std::int64_t>, http::Response> query_time_ms(
    const http::Request& request, std::string_view name) {
  const auto it = request.query.find(std::string(name));
  if (it == request.query.end()) return std::optional<std::int64_t>{};
  const std::string& text = it->second;
  if (!text.empty() && std::all_of(text.begin(), text.end(),
                                   [](char c) { return (c >= '0' && c <= '9') || c == '-'; })) {
    return query_int(request, name, -(std::int64_t{1} << 52), std::int64_t{1} << 52);
  }
  // RFC 3339 (section 5.6): YYYY-MM-DD("T"|"t"|" ")HH:MM:SS[.frac]("Z"|"z"|+HH:MM|-HH:MM), each
  // field exactly that many digits, the date a real one.
  const auto malformed = [&](std::string_view why) {
    return bad_parameter(name,
                         "must be Unix milliseconds or an RFC 3339 time such as "
                         "2026-12-13T08:00:00Z (got '" +
                             text.substr(0, 40) + "': " + std::string(why) + ")");
  };
  const auto digits = [&](std::size_t at, std::size_t count, int& out) {
    if (at + count > text.size()) return false;
    out = 0;
    for (std::size_t k = at; k < at + count; ++k) {
      if (text[k] < '0' || text[k] > '9') return false;
      out = out * 10 + (text[k] - '0');
    }
    return true;
  };
  int year = 0, month = 0, day = 0, hour = 0, minute = 0, second = 0;
  if (!digits(0, 4, year) || text.size() < 19 || text[4] != '-' || !digits(5, 2, month) ||
      text[7] != '-' || !digits(8, 2, day) ||
      (text[10] != 'T' && text[10] != 't' && text[10] != ' ') || !digits(11, 2, hour) ||
      text[13] != ':' || !digits(14, 2, minute) || text[16] != ':' || !digits(17, 2, second)) {
    return malformed("not YYYY-MM-DDTHH:MM:SS");
  }
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  static constexpr int kDays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (month < 1 || month > 12 || day < 1 || day > kDays[month - 1] + (month == 2 && leap ? 1 : 0)) {
    return malformed("no such date");
  }
  if (hour > 23 || minute > 59 || second > 60) return malformed("no such time of day");
  std::tm tm{};
  tm.tm_year = year - 1900;
  tm.tm_mon = month - 1;
  tm.tm_mday = day;
  tm.tm_hour = hour;
  tm.tm_min = minute;
  tm.tm_sec = std::min(second, 59);  // a leap second is read as :59
  std::int64_t ms = static_cast<std::int64_t>(timegm(&tm)) * 1000;
  std::size_t at = 19;
  if (at < text.size() && text[at] == '.') {
    const std::size_t first = ++at;
    double fraction = 0.0, scale = 0.1;
    while (at < text.size() && text[at] >= '0' && text[at] <= '9') {
      fraction += (text[at] - '0') * scale;
      scale /= 10.0;
      ++at;
    }
    if (at == first) return malformed("an empty fraction of a second");
    ms += static_cast<std::int64_t>(std::floor(fraction * 1000.0));
  }
  const std::string_view zone = std::string_view(text).substr(at);
  if (zone == "Z" || zone == "z") return std::optional<std::int64_t>{ms};
  int offset_h = 0, offset_m = 0;
  if (zone.size() == 6 && (zone[0] == '+' || zone[0] == '-') && digits(at + 1, 2, offset_h) &&
      zone[3] == ':' && digits(at + 4, 2, offset_m)) {
    if (offset_h > 23 || offset_m > 59) return malformed("no such time zone offset");
    const std::int64_t offset_ms = (offset_h * 60 + offset_m) * 60'000;
    return std::optional<std::int64_t>{zone[0] == '+' ? ms - offset_ms : ms + offset_ms};
  }
  return malformed("it needs a time zone: Z or +HH:MM (a '+' in a URL is %2B)");
}

http::Response store_error_response(const std::exception& e, bool not_found) {
  if (not_found) return http::json_error(404, "not_found", e.what());
  if (dynamic_cast<const std::invalid_argument*>(&e) != nullptr) {
    return http::json_error(400, "bad_parameter", e.what());
  }
  return http::json_error(503, "store_unavailable",
                          std::string("the run store cannot be read: ") + e.what());
}

}  // namespace hitch::app::api

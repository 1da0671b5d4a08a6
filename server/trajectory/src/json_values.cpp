#include "json_values.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace hitch::trajectory::detail {

using nlohmann::json;

namespace {
bool looks_numeric(const std::string& text) {
  double value = 0.0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  while (first < last && *first == ' ') ++first;
  if (first < last && *first == '+') ++first;
  const auto result = std::from_chars(first, last, value);
  return first < last && result.ptr == last;
}
}  // namespace

std::string describe_json_type(const json& value) {
  switch (value.type()) {
    case json::value_t::null: return "null";
    case json::value_t::boolean: return value.get<bool>() ? "true" : "false";
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array of " + std::to_string(value.size());
    case json::value_t::string: {
      const auto& text = value.get_ref<const json::string_t&>();
      std::string shown = text.size() > 40 ? text.substr(0, 40) + "..." : text;
      std::string out =
          "a string (" + json(shown).dump(-1, ' ', false, json::error_handler_t::replace);
      if (looks_numeric(text)) out += "; numbers must not be quoted";
      return out + ")";
    }
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float: return "a number";
    default: return "an unsupported value";
  }
}

std::optional<double> read_number(const json& value, const std::string& what, ProblemList& problems,
                                  std::optional<std::size_t> index) {
  if (!value.is_number()) {
    problems.add("bad_value", what + " is " + describe_json_type(value) + "; expected a number",
                 index);
    return std::nullopt;
  }
  const double number = value.get<double>();
  if (!std::isfinite(number)) {
    problems.add("not_finite", what + " is not a finite number", index);
    return std::nullopt;
  }
  return number;
}

std::optional<Eigen::Vector2d> read_pair(const json& value, const std::string& what,
                                         bool allow_third, ProblemList& problems,
                                         std::optional<std::size_t> index) {
  const std::size_t max_size = allow_third ? 3 : 2;
  if (!value.is_array() || value.size() < 2 || value.size() > max_size) {
    problems.add("bad_value",
                 what + " is " + describe_json_type(value) + "; expected an array of 2" +
                     (allow_third ? " or 3 numbers" : " numbers"),
                 index);
    return std::nullopt;
  }
  const auto a = read_number(value[0], what + "[0]", problems, index);
  const auto b = read_number(value[1], what + "[1]", problems, index);
  if (allow_third && value.size() == 3 && !read_number(value[2], what + "[2]", problems, index)) {
    return std::nullopt;
  }
  if (!a || !b) return std::nullopt;
  return Eigen::Vector2d(*a, *b);
}

std::optional<std::string> read_string(const json& value, const std::string& what,
                                       ProblemList& problems, std::optional<std::size_t> index) {
  if (!value.is_string()) {
    problems.add("bad_value", what + " is " + describe_json_type(value) + "; expected a string",
                 index);
    return std::nullopt;
  }
  return value.get<std::string>();
}

std::optional<bool> read_bool(const json& value, const std::string& what, ProblemList& problems,
                              std::optional<std::size_t> index) {
  if (!value.is_boolean()) {
    problems.add("bad_value",
                 what + " is " + describe_json_type(value) + "; expected true or false", index);
    return std::nullopt;
  }
  return value.get<bool>();
}

bool check_keys(const json& object, std::initializer_list<std::string_view> allowed,
                const std::string& what, ProblemList& problems, std::optional<std::size_t> index) {
  bool ok = true;
  for (const auto& [key, unused] : object.items()) {
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    std::string list;
    for (const auto name : allowed) {
      if (!list.empty()) list += ", ";
      list += name;
    }
    problems.add("unknown_field",
                 what + " has an unknown member " +
                     json(key).dump(-1, ' ', false, json::error_handler_t::replace) +
                     " (accepted: " + list + ")",
                 index);
    ok = false;
  }
  return ok;
}

void read_name_and_closed(const json& object, const std::string& where, ParsedTrajectory& parsed,
                          ProblemList& problems) {
  if (const auto it = object.find("name"); it != object.end()) {
    if (auto name = read_string(*it, where + "name", problems)) {
      if (check_name(*name, where + "name", problems)) parsed.name = std::move(*name);
    }
  }
  if (const auto it = object.find("closed"); it != object.end()) {
    if (auto closed = read_bool(*it, where + "closed", problems)) parsed.closed = *closed;
  }
}

}  // namespace hitch::trajectory::detail

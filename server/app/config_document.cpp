#include "config_document.hpp"

#include <toml++/toml.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string_view>

namespace hitch::app::config_detail {

using std::string_view;

/// Shortest text that reads back as the same double.
std::string num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

/// The value as it appears in a message: `string "0.1"`, `true`, `12`, `an array`.
std::string show(const Node& n) {
  switch (n.kind) {
    case Node::Kind::kBool: return n.boolean ? "true" : "false";
    case Node::Kind::kInt: return n.integer_too_large ? n.text : std::to_string(n.integer);
    case Node::Kind::kFloat: return num(n.number);
    case Node::Kind::kString: return "string \"" + n.text + "\"";
    case Node::Kind::kArray: return "an array";
    case Node::Kind::kTable: return "a table";
    case Node::Kind::kOther: return n.text;
  }
  return "?";
}

/// The type of a value without the value itself, for keys whose value must not appear in a
/// message (the tokens): `an integer`, `a string`.
std::string kind_of(const Node& n) {
  switch (n.kind) {
    case Node::Kind::kBool: return "a boolean";
    case Node::Kind::kInt: return "an integer";
    case Node::Kind::kFloat: return "a number";
    case Node::Kind::kString: return "a string";
    case Node::Kind::kArray: return "an array";
    case Node::Kind::kTable: return "a table";
    case Node::Kind::kOther: return n.text;
  }
  return "?";
}

namespace {

Node from_toml(const toml::node& in) {
  Node n;
  n.line = in.source().begin.line;
  switch (in.type()) {
    case toml::node_type::table:
      n.kind = Node::Kind::kTable;
      for (auto&& [key, value] : *in.as_table()) {
        n.members.emplace_back(std::string(key.str()), from_toml(value));
      }
      break;
    case toml::node_type::array:
      n.kind = Node::Kind::kArray;
      for (const toml::node& item : *in.as_array()) n.items.push_back(from_toml(item));
      break;
    case toml::node_type::string:
      n.kind = Node::Kind::kString;
      n.text = in.as_string()->get();
      break;
    case toml::node_type::integer:
      n.kind = Node::Kind::kInt;
      n.integer = in.as_integer()->get();
      break;
    case toml::node_type::floating_point:
      n.kind = Node::Kind::kFloat;
      n.number = in.as_floating_point()->get();
      break;
    case toml::node_type::boolean:
      n.kind = Node::Kind::kBool;
      n.boolean = in.as_boolean()->get();
      break;
    default: n.text = "a date/time"; break;
  }
  return n;
}

Node from_json(const nlohmann::ordered_json& in) {
  Node n;
  using T = nlohmann::ordered_json::value_t;
  switch (in.type()) {
    case T::object:
      n.kind = Node::Kind::kTable;
      for (const auto& [key, value] : in.items()) n.members.emplace_back(key, from_json(value));
      break;
    case T::array:
      n.kind = Node::Kind::kArray;
      for (const auto& item : in) n.items.push_back(from_json(item));
      break;
    case T::string:
      n.kind = Node::Kind::kString;
      n.text = in.get<std::string>();
      break;
    case T::number_integer:
      n.kind = Node::Kind::kInt;
      n.integer = in.get<std::int64_t>();
      break;
    case T::number_unsigned: {
      n.kind = Node::Kind::kInt;
      const auto u = in.get<std::uint64_t>();
      n.integer_too_large = u > static_cast<std::uint64_t>(INT64_MAX);
      n.integer = n.integer_too_large ? INT64_MAX : static_cast<std::int64_t>(u);
      n.text = std::to_string(u);
      break;
    }
    case T::number_float:
      n.kind = Node::Kind::kFloat;
      n.number = in.get<double>();
      break;
    case T::boolean:
      n.kind = Node::Kind::kBool;
      n.boolean = in.get<bool>();
      break;
    default: n.text = "null"; break;
  }
  return n;
}

}  // namespace

std::string read_file(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) {
    throw std::invalid_argument("config: cannot read '" + file.string() + "' (it is a directory)");
  }
  errno = 0;
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  if (in) text << in.rdbuf();
  if (!in || in.bad()) {
    const int err = errno;
    throw std::invalid_argument("config: cannot read '" + file.string() + "'" +
                                (err != 0 ? std::string(" (") + std::strerror(err) + ")" : ""));
  }
  return text.str();
}

Node parse_toml(const std::string& text, const std::string& file) {
  try {
    const toml::table table = toml::parse(text, file);
    return from_toml(table);
  } catch (const toml::parse_error& e) {
    const auto& at = e.source().begin;
    throw std::invalid_argument("config: " + file + ":" + std::to_string(at.line) + ":" +
                                std::to_string(at.column) + ": " + std::string(e.description()));
  }
}

/// nlohmann keeps the last of repeated keys silently; this parse rejects them.
Node parse_json(const std::string& text, const std::string& file) {
  struct Object {
    std::string path;
    std::set<std::string> keys;
  };
  std::vector<Object> open;
  std::string last_key;
  using Event = nlohmann::ordered_json::parse_event_t;
  const auto callback = [&](int, Event event, nlohmann::ordered_json& parsed) {
    if (event == Event::object_start) {
      std::string path = open.empty() ? "" : open.back().path;
      if (!open.empty()) path += (path.empty() ? "" : ".") + last_key;
      open.push_back({std::move(path), {}});
    } else if (event == Event::object_end && !open.empty()) {
      open.pop_back();
    } else if (event == Event::key && !open.empty()) {
      last_key = parsed.get<std::string>();
      if (!open.back().keys.insert(last_key).second) {
        const std::string& p = open.back().path;
        throw std::invalid_argument("config: duplicate key '" + (p.empty() ? "" : p + ".") +
                                    last_key + "' in " + file);
      }
    }
    return true;
  };
  try {
    return from_json(nlohmann::ordered_json::parse(text, callback));
  } catch (const nlohmann::json::parse_error& e) {
    // nlohmann quotes the text it last read ("; last read: '\"abc...'"), which may be a token
    // (say one pasted with a tab); the line and column are enough.
    std::string what = e.what();
    const std::size_t from = what.find("; last read: '");
    if (from != std::string::npos) {
      const std::size_t to = what.find("'; expected ", from + 14);
      what.erase(from, to == std::string::npos ? std::string::npos : to + 1 - from);
    }
    throw std::invalid_argument("config: " + file + ": " + what);
  }
}

}  // namespace hitch::app::config_detail

#pragma once
/// \file
/// The configuration file as a format-neutral tree: TOML (toml++) and JSON (nlohmann) documents
/// are read into the same Node, so that one schema (serve_config.cpp) reads both and reports
/// errors with the key and, for TOML, the line.

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace hitch::app::config_detail {

struct Node {
  enum class Kind : std::uint8_t { kBool, kInt, kFloat, kString, kArray, kTable, kOther };
  Kind kind = Kind::kOther;
  bool boolean = false;
  std::int64_t integer = 0;
  bool integer_too_large = false;  // a JSON integer above INT64_MAX
  double number = 0.0;
  std::string text;  // the string, or the type name for kOther (a TOML date, a JSON null)
  std::vector<Node> items;
  std::vector<std::pair<std::string, Node>> members;
  std::uint32_t line = 0;  // 1-based; 0 = unknown (JSON)
};

/// Shortest text that reads back as the same double.
[[nodiscard]] std::string num(double v);
/// The value as it appears in a message: `string "0.1"`, `true`, `12`, `an array`.
[[nodiscard]] std::string show(const Node& n);
/// The type of a value without the value itself, for keys whose value must not appear in a
/// message (the tokens): `an integer`, `a string`.
[[nodiscard]] std::string kind_of(const Node& n);
/// The whole file; std::invalid_argument "config: cannot read '<file>' (<reason>)".
[[nodiscard]] std::string read_file(const std::filesystem::path& file);
/// The TOML text as a tree (with lines); std::invalid_argument naming the file and the line.
[[nodiscard]] Node parse_toml(const std::string& text, const std::string& file);
/// nlohmann keeps the last of repeated keys silently; this parse rejects them.
[[nodiscard]] Node parse_json(const std::string& text, const std::string& file);

}  // namespace hitch::app::config_detail

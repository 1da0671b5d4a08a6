#pragma once
// Private: typed reads from a parsed JSON document, reporting what is wrong and where.

#include <Eigen/Core>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "problems.hpp"

namespace hitch::trajectory::detail {

/// "a string (\"12.5\"; numbers must not be quoted)", "an object", "null", ...
std::string describe_json_type(const nlohmann::json& value);

/// A finite number; otherwise bad_value (wrong type) or not_finite naming `what`.
std::optional<double> read_number(const nlohmann::json& value, const std::string& what,
                                  ProblemList& problems, std::optional<std::size_t> index);

/// [a, b] of numbers (also [a, b, c] if allow_third: GeoJSON altitude, ignored).
std::optional<Eigen::Vector2d> read_pair(const nlohmann::json& value, const std::string& what,
                                         bool allow_third, ProblemList& problems,
                                         std::optional<std::size_t> index);

/// A string; otherwise bad_value.
std::optional<std::string> read_string(const nlohmann::json& value, const std::string& what,
                                       ProblemList& problems,
                                       std::optional<std::size_t> index = {});

/// A boolean; otherwise bad_value.
std::optional<bool> read_bool(const nlohmann::json& value, const std::string& what,
                              ProblemList& problems, std::optional<std::size_t> index = {});

/// Reports every key of `object` that is not in `allowed` (unknown_field); false if any.
bool check_keys(const nlohmann::json& object, std::initializer_list<std::string_view> allowed,
                const std::string& what, ProblemList& problems,
                std::optional<std::size_t> index = {});

/// Reads the optional "name" and "closed" members of `object` into `parsed`.
void read_name_and_closed(const nlohmann::json& object, const std::string& where,
                          ParsedTrajectory& parsed, ProblemList& problems);

}  // namespace hitch::trajectory::detail

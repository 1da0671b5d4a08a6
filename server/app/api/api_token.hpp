#pragma once
/// \file
/// The operator token of the API (docs/api.md, "Authentication"): from the configuration, or
/// else from a file that is generated at first start with 256 random bits (mode 0600, created
/// exclusively so that two starts never write different tokens).

#include <filesystem>
#include <string>

namespace hitch::app {

struct OperatorToken {
  std::string value;
  std::string origin;      ///< "configuration" or the file's path (for the log; never the value).
  bool generated = false;  ///< The file was created now.
};

/// `configured` when non-empty; otherwise the content of `file` (surrounding whitespace
/// trimmed), creating it when missing. Throws std::runtime_error naming the file when it cannot
/// be read or created, when it is readable by group or others (chmod 600 it), or when its
/// content is not 16..256 printable characters without spaces.
[[nodiscard]] OperatorToken resolve_operator_token(const std::string& configured,
                                                   const std::filesystem::path& file);

}  // namespace hitch::app

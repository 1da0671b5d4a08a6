#pragma once
// Static files under one folder (pure file-system code, no Beast). Nothing outside the folder can
// be reached: ".." segments are refused, the file's canonical path (symlinks resolved) must lie
// inside the folder's canonical path, and only regular files are read.

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "hitch/http/message.hpp"

namespace hitch::http::detail {

/// Content-Type for a file extension with its dot (".js"), case-insensitive;
/// application/octet-stream when unknown.
[[nodiscard]] std::string_view mime_type(std::string_view extension) noexcept;

class StaticFiles {
 public:
  /// Files larger than this are refused (500): the dashboard's files are small and read whole.
  static constexpr std::size_t kMaxFileBytes = std::size_t{64} << 20;

  /// `root` must be an existing folder (std::invalid_argument otherwise).
  explicit StaticFiles(const std::string& root);

  /// The file for a decoded request path ("/", "/js/app.js"); a folder gives its index.html.
  /// 200 with the file, 403 "forbidden" for ".." or a path leaving the folder through a symlink,
  /// 404 "not_found" for anything missing, hidden (a segment starting with '.') or not a
  /// regular file.
  [[nodiscard]] Response serve(std::string_view path) const;

 private:
  [[nodiscard]] bool inside(const std::filesystem::path& canonical) const;
  std::filesystem::path root_;  // canonical
};

}  // namespace hitch::http::detail

#include "static_files.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstddef>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "text.hpp"

namespace hitch::http::detail {

namespace fs = std::filesystem;

namespace {

Response not_found() { return json_error(404, "not_found", "no such file"); }
Response forbidden() { return json_error(403, "forbidden", "path outside the static folder"); }

/// A bundler's content-hashed file, "assets/index-C1qkK3x3.js": in a folder named "assets",
/// a '-' then 8 or more of [A-Za-z0-9_] before the extension, with a digit or a capital among
/// them (Vite's default `assets/[name]-[hash].[ext]`; "assets/user-examples.json" is not one).
/// Its content never changes under that name, so a tablet may keep it. A hash that happens to
/// be all lower-case letters is only revalidated needlessly; the other way round would be stale.
bool content_hashed(const fs::path& file) {
  if (file.parent_path().filename() != "assets") return false;
  const std::string stem = file.stem().string();
  const std::size_t dash = stem.rfind('-');
  if (dash == std::string::npos || stem.size() - dash - 1 < 8) return false;
  bool digit_or_capital = false;
  for (const char c : std::string_view(stem).substr(dash + 1)) {
    const auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u) == 0 && c != '_') return false;
    digit_or_capital = digit_or_capital || std::isdigit(u) != 0 || std::isupper(u) != 0;
  }
  return digit_or_capital;
}

}  // namespace

std::string_view mime_type(std::string_view extension) noexcept {
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 17> kTypes{{
      {".html", "text/html; charset=utf-8"},
      {".htm", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".jpg", "image/jpeg"},
      {".jpeg", "image/jpeg"},
      {".webp", "image/webp"},
      {".json", "application/json"},
      {".map", "application/json"},
      {".woff2", "font/woff2"},
      {".woff", "font/woff"},
      {".ico", "image/x-icon"},
      {".txt", "text/plain; charset=utf-8"},
      {".wasm", "application/wasm"},
  }};
  for (const auto& [ext, type] : kTypes) {
    if (iequals(ext, extension)) return type;
  }
  return "application/octet-stream";
}

StaticFiles::StaticFiles(const std::string& root) {
  std::error_code ec;
  root_ = fs::canonical(root, ec);
  if (ec || !fs::is_directory(root_, ec)) {
    throw std::invalid_argument("http server: static_dir '" + root + "' is not a directory");
  }
}

bool StaticFiles::inside(const fs::path& canonical) const {
  const auto [root_end, unused] =
      std::mismatch(root_.begin(), root_.end(), canonical.begin(), canonical.end());
  return root_end == root_.end();
}

Response StaticFiles::serve(std::string_view path) const {
  fs::path relative;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t slash = std::min(path.find('/', start), path.size());
    const std::string_view segment = path.substr(start, slash - start);
    start = slash + 1;
    if (segment.empty() || segment == ".") continue;
    if (segment == "..") return forbidden();
    if (segment.front() == '.') return not_found();  // .git, .env, editor files
    relative /= fs::path(std::string(segment));
  }
  std::error_code ec;
  fs::path file = fs::canonical(root_ / relative, ec);
  if (ec) return not_found();
  if (!inside(file)) return forbidden();
  if (fs::is_directory(file, ec)) {
    file = fs::canonical(file / "index.html", ec);
    if (ec) return not_found();
    if (!inside(file)) return forbidden();
  }
  if (!fs::is_regular_file(file, ec)) return not_found();
  const auto size = fs::file_size(file, ec);
  if (ec) return not_found();
  if (size > kMaxFileBytes) return json_error(500, "file_too_large", "static file too large");
  std::ifstream in(file, std::ios::binary);
  if (!in) return not_found();
  Response response;
  response.body.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  response.content_type = std::string(mime_type(file.extension().string()));
  // After an update the page must be the new one (it talks to the new API), while its hashed
  // assets can come from the browser's cache over a weak field Wi-Fi.
  response.headers.emplace_back(
      "Cache-Control", content_hashed(file) ? "public, max-age=31536000, immutable" : "no-cache");
  return response;
}

}  // namespace hitch::http::detail

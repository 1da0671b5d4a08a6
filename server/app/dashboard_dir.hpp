#pragma once
/// \file
/// Where `hitch serve` finds the dashboard (http.static_dir, docs/configuration.md).
///
/// The default, "auto", serves the bundle this build produced, so that `bash deploy/run.sh`
/// shows the dashboard at http://127.0.0.1:8080/ with no configuration: the installed bundle
/// next to the executable (`<prefix>/bin/hitch` -> `<prefix>/share/hitch/web`, `cmake --install`)
/// first, then the build tree's (`<build>/web/dist`). A folder counts only with an index.html
/// in it. When neither exists the service serves the API alone and says so in its log.

#include <filesystem>
#include <string>
#include <vector>

namespace hitch::app {

/// The value of http.static_dir that asks for the built dashboard.
inline constexpr const char* kDashboardAuto = "auto";

struct DashboardDir {
  std::string path;    ///< The folder to serve; empty: none.
  std::string reason;  ///< Why this folder (or none), for the log.
};

/// Resolves http.static_dir: "" -> none; "auto" -> the first candidate with an index.html, or
/// none; anything else -> that folder as given (the HTTP server checks that it is a folder).
[[nodiscard]] DashboardDir resolve_dashboard_dir(
    const std::string& configured, const std::vector<std::filesystem::path>& candidates);

/// The places "auto" looks, in order: `<dir of this executable>/<bin-to-share path>` and the
/// build tree's bundle (both fixed by CMake, server/app/CMakeLists.txt).
[[nodiscard]] std::vector<std::filesystem::path> dashboard_candidates();

}  // namespace hitch::app

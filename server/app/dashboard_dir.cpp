#include "dashboard_dir.hpp"

#include <system_error>

namespace hitch::app {

DashboardDir resolve_dashboard_dir(const std::string& configured,
                                   const std::vector<std::filesystem::path>& candidates) {
  if (configured.empty()) return {"", "http.static_dir is empty"};
  if (configured != kDashboardAuto) return {configured, "http.static_dir"};
  std::string looked;
  for (const std::filesystem::path& dir : candidates) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(dir / "index.html", ec)) {
      return {dir.lexically_normal().string(), "http.static_dir = \"auto\""};
    }
    looked += (looked.empty() ? "" : ", ") + dir.lexically_normal().string();
  }
  return {"", "no built dashboard in " + (looked.empty() ? std::string("(no place)") : looked) +
                  " (http.static_dir = \"auto\"; build it with deploy/build.sh)"};
}

std::vector<std::filesystem::path> dashboard_candidates() {
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  // Linux: the running executable, whatever the working folder or argv[0].
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) out.push_back(exe.parent_path() / HITCH_DASHBOARD_FROM_BIN);
  out.emplace_back(HITCH_DASHBOARD_BUILD_DIR);
  return out;
}

}  // namespace hitch::app

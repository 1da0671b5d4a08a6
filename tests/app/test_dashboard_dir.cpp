/// Where `hitch serve` finds the dashboard (dashboard_dir.hpp): http.static_dir "" is none,
/// a path is itself, "auto" is the first candidate folder holding an index.html.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "dashboard_dir.hpp"
#include "support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using hitch::app::DashboardDir;
using hitch::app::resolve_dashboard_dir;

void touch(const fs::path& file) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << "<!doctype html>";
}

TEST(DashboardDir, EmptyMeansNoneAndAPathIsItself) {
  const DashboardDir none = resolve_dashboard_dir("", {"/anything"});
  EXPECT_TRUE(none.path.empty());
  EXPECT_EQ(none.reason, "http.static_dir is empty");
  // An explicit folder is taken as given, existing or not: the HTTP server refuses a missing
  // one at start-up with its name (ServerOptions::validate), rather than serving nothing.
  EXPECT_EQ(resolve_dashboard_dir("/srv/hitch-web", {}).path, "/srv/hitch-web");
}

TEST(DashboardDir, AutoTakesTheFirstCandidateWithAnIndexHtml) {
  const hitch::testing::TempDir tmp;
  const fs::path missing = tmp.path() / "missing";
  const fs::path without_index = tmp.path() / "share/hitch/web";
  fs::create_directories(without_index);
  touch(without_index / "favicon.svg");
  const fs::path built = tmp.path() / "build/web/dist";
  touch(built / "index.html");
  const fs::path later = tmp.path() / "later";
  touch(later / "index.html");

  const DashboardDir found = resolve_dashboard_dir("auto", {missing, without_index, built, later});
  EXPECT_EQ(found.path, built.string());
  EXPECT_EQ(found.reason, "http.static_dir = \"auto\"");
}

TEST(DashboardDir, AutoWithoutABuiltDashboardServesNoneAndNamesWhereItLooked) {
  const hitch::testing::TempDir tmp;
  const fs::path a = tmp.path() / "a";
  const fs::path b = tmp.path() / "b";
  fs::create_directories(b);
  const DashboardDir none = resolve_dashboard_dir("auto", {a, b});
  EXPECT_TRUE(none.path.empty());
  EXPECT_NE(none.reason.find(a.string()), std::string::npos) << none.reason;
  EXPECT_NE(none.reason.find(b.string()), std::string::npos) << none.reason;
  EXPECT_NE(none.reason.find("deploy/build.sh"), std::string::npos) << none.reason;
}

TEST(DashboardDir, CandidatesAreTheInstalledBundleThenTheBuildTree) {
  const std::vector<fs::path> c = hitch::app::dashboard_candidates();
  ASSERT_EQ(c.size(), 2U);
  // This test's own executable stands for hitch: <its folder>/../share/hitch/web.
  EXPECT_EQ(c[0].lexically_normal().parent_path().filename(), "hitch");
  EXPECT_EQ(c[0].lexically_normal().filename(), "web");
  EXPECT_EQ(c[1], fs::path(HITCH_WEB_DIST));
}

}  // namespace

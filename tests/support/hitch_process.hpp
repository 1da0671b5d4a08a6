#pragma once
// Test helper: runs the `hitch` executable (no shell) in a fresh temporary directory and
// captures its exit code, stdout and stderr. HITCH_EXE is defined by the tests' CMakeLists.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace hitch::testing {

struct Outcome {
  int exit_code = -1;  ///< -1 when the process did not exit normally.
  std::string out;
  std::string err;
};

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A GoogleTest fixture with a temporary directory (removed afterwards) and run().
class HitchProcessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string templ = (std::filesystem::temp_directory_path() / "hitch_test_XXXXXX").string();
    ASSERT_NE(::mkdtemp(templ.data()), nullptr);
    dir_ = templ;
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  std::filesystem::path file(const std::string& name) const { return dir_ / name; }

  /// Runs HITCH_EXE with `args`, stdout and stderr into files of the temp dir.
  Outcome run(const std::vector<std::string>& args) const {
    const std::string out_path = file("stdout.txt").string();
    const std::string err_path = file("stderr.txt").string();
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
    posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
    std::vector<std::string> storage{HITCH_EXE};
    storage.insert(storage.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& s : storage) argv.push_back(s.data());
    argv.push_back(nullptr);

    Outcome o;
    pid_t pid = 0;
    const int rc = ::posix_spawn(&pid, HITCH_EXE, &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) {
      ADD_FAILURE() << "posix_spawn " << HITCH_EXE << " failed: " << rc;
      return o;
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (WIFEXITED(status)) o.exit_code = WEXITSTATUS(status);
    o.out = read_text(out_path);
    o.err = read_text(err_path);
    return o;
  }

  std::filesystem::path dir_;
};

}  // namespace hitch::testing

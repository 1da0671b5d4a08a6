// `hitch vehicle` as a separate process: its argument errors, and a live exchange of frames over
// UDP with a vio::UdpTransport in this test acting as the controller.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "fake_controller.hpp"
#include "hitch/vio/geodesy.hpp"
#include "hitch/vio/guidance.hpp"
#include "hitch/vio/position.hpp"
#include "hitch/vio/udp_transport.hpp"
#include "support/hitch_process.hpp"

namespace hitch::vehicle {
namespace {

using namespace std::chrono_literals;
using testing::FakeController;
using vio::CanFrame;

class VehicleCommandTest : public testing::HitchProcessTest {
 protected:
  /// Starts HITCH_EXE with `args` without waiting; stdout/stderr go to files of the temp dir.
  pid_t spawn(const std::vector<std::string>& args) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    const std::string out = file("stdout.txt").string(), err = file("stderr.txt").string();
    posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<std::string> storage{HITCH_EXE};
    storage.insert(storage.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& s : storage) argv.push_back(s.data());
    argv.push_back(nullptr);
    pid_t pid = -1;
    const int rc = ::posix_spawn(&pid, HITCH_EXE, &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    EXPECT_EQ(0, rc);
    return rc == 0 ? pid : -1;
  }

  /// Waits for the process to exit (a generous guard of 30 s, then SIGKILL); its exit code, or
  /// -1 when it did not exit normally.
  static int wait_exit(pid_t pid) {
    int status = 0;
    for (int i = 0; i < 3000; ++i) {
      if (::waitpid(pid, &status, WNOHANG) == pid)
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      std::this_thread::sleep_for(10ms);
    }
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    ADD_FAILURE() << "hitch vehicle did not exit";
    return -1;
  }

  std::string stderr_text() const { return testing::read_text(file("stderr.txt")); }
};

TEST_F(VehicleCommandTest, BadArgumentsExitWithTwoAndAClearMessage) {
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"vehicle", "--transport", "inproc", "--scenario", "ideal"}, "hitch serve"},
      {{"vehicle", "--transport", "udp://127.0.0.1:9", "--scenario", "dry"},
       "--scenario: unknown scenario 'dry' (known: ideal, wet-grass, constant-slip)"},
      {{"vehicle", "--scenario", "ideal"}, "--transport is required"},
      {{"vehicle", "--transport", "udp://127.0.0.1:0", "--scenario", "ideal"}, "udp://127.0.0.1:0"},
      {{"vehicle", "--transport", "udp://127.0.0.1:9", "--scenario", "ideal", "--laps", "0"},
       "--laps must be finite and in (0, 1000] (got 0)"},
      {{"vehicle", "--transport", "udp://127.0.0.1:9", "--scenario", "ideal", "--origin", "52.3"},
       "--origin must be LAT,LON in degrees (got '52.3')"},
      {{"vehicle", "--transport", "udp://127.0.0.1:9", "--scenario", "ideal", "--origin", "95,8"},
       "|latitude| must be below 89.9 deg"},
      {{"vehicle", "--transport", "udp://127.0.0.1:9", "--scenario", "ideal", "--seed", "-3"},
       "must be a non-negative integer"},
      {{"vehicle", "--transport", "udp://127.0.0.1:9", "--scenario", "ideal", "--json",
        "/nonexistent/dir/out.json"},
       "--json: cannot open '/nonexistent/dir/out.json' for writing"},
  };
  for (const Case& c : cases) {
    const testing::Outcome o = run(c.args);
    EXPECT_EQ(2, o.exit_code) << c.args.back() << "\n" << o.err;
    EXPECT_NE(std::string::npos, o.err.find(c.message)) << o.err;
  }
  const testing::Outcome none = run({});
  const std::size_t required = none.err.find("a subcommand is required (");
  ASSERT_NE(std::string::npos, required) << none.err;
  EXPECT_NE(std::string::npos, none.err.find("vehicle", required)) << none.err;
}

/// Receives frames until `pred` holds for one (true) or `timeout` passes (false).
template <class Pred>
bool receive_until(vio::UdpTransport& t, std::chrono::milliseconds timeout, Pred pred,
                   std::vector<CanFrame>* all = nullptr) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  CanFrame f;
  while (std::chrono::steady_clock::now() < end) {
    if (!t.receive(f, 50ms).ok()) continue;
    if (all != nullptr) all->push_back(f);
    if (pred(f)) return true;
  }
  return false;
}

TEST_F(VehicleCommandTest, ExchangesFramesOverUdpAndWritesTheTrueSummary) {
  // The test is the controller: it listens on an ephemeral port; the vehicle sends to it from
  // another ephemeral port, and replies go to whoever sent last.
  vio::UdpOptions listen;
  listen.local = vio::Ipv4Endpoint{{127, 0, 0, 1}, 0};
  vio::UdpTransport controller(listen);
  const std::string port = std::to_string(controller.local_endpoint().port);
  const std::string json_path = file("vehicle.json").string();
  const pid_t pid =
      spawn({"vehicle", "--transport", "udp://127.0.0.1:" + port + "?local=127.0.0.1:0",
             "--scenario", "wet-grass", "--seed", "2", "--json", json_path});
  ASSERT_GT(pid, 0);

  // Its first frames arrive: a GNSS fix in the field around the default origin.
  const vio::BusAddresses a;
  CanFrame first_fix;
  ASSERT_TRUE(receive_until(controller, 10s, [&](const CanFrame& f) {
    first_fix = f;
    return testing::pgn_of(f) == vio::pgn::kPositionRapidUpdate &&
           testing::source_of(f) == a.tractor_gnss;
  })) << stderr_text();
  const auto fix = vio::decode_position_rapid_update(first_fix);
  ASSERT_TRUE(fix.ok());
  const vio::FieldFrame field(vio::kDefaultFieldOrigin);
  const auto en = field.to_east_north(fix.message.latitude_deg, fix.message.longitude_deg);
  ASSERT_TRUE(en.has_value());
  EXPECT_LT(std::hypot(en->east_m, en->north_m), 100.0);

  // Steer for a while, 10 Hz, and watch the measured angle go to atan(kappa L_t).
  FakeController c;
  const double kappa = 0.1;
  std::vector<CanFrame> received;
  for (int k = 0; k < 15; ++k) {
    ASSERT_TRUE(controller.send(c.steer(kappa)).ok());
    ASSERT_TRUE(controller.send(c.trailer(0.05, vio::TrailerSteerMode::kSteer)).ok());
    ASSERT_TRUE(controller.send(c.heartbeat()).ok());
    receive_until(
        controller, 100ms, [](const CanFrame&) { return false; }, &received);
  }
  const auto angles = testing::select(received, vio::pgn::kTractorSteeringAngle);
  ASSERT_FALSE(angles.empty());
  const auto angle = vio::decode_tractor_steering_angle(angles.back());
  ASSERT_TRUE(angle.ok());
  EXPECT_GT(angle.message.angle_rad, 0.5 * std::atan(kappa * 1.4));

  // SIGUSR1: the operator lockout shows in machine info.
  ASSERT_EQ(0, ::kill(pid, SIGUSR1));
  EXPECT_TRUE(receive_until(controller, 10s, [&](const CanFrame& f) {
    if (testing::pgn_of(f) != vio::pgn::kGuidanceMachineInfo) return false;
    const auto info = vio::decode_guidance_machine_info(f);
    return info.ok() && info.message.mechanical_lockout == vio::MechanicalLockout::kActive;
  })) << stderr_text();

  ASSERT_EQ(0, ::kill(pid, SIGTERM));
  ASSERT_EQ(0, wait_exit(pid)) << stderr_text();
  const std::string err = stderr_text();
  EXPECT_NE(std::string::npos, err.find("operator lockout on")) << err;
  EXPECT_NE(std::string::npos, err.find("stop requested")) << err;

  const nlohmann::json j = nlohmann::json::parse(testing::read_text(json_path));
  EXPECT_EQ("unknown", j.at("controller"));
  EXPECT_EQ("wet-grass", j.at("scenario"));
  EXPECT_EQ(2, j.at("seed"));
  EXPECT_GT(j.at("samples").get<int>(), 0);  // guided GNSS instants
  EXPECT_TRUE(j.at("errors_m").contains("tractor"));
  const nlohmann::json& v = j.at("vehicle");
  EXPECT_EQ("stop requested", v.at("stop_reason"));
  EXPECT_TRUE(v.at("operator_lockout").get<bool>());
  EXPECT_GT(v.at("progress_m").get<double>(), 0.0);
  EXPECT_GT(v.at("commands").at("guidance_applied").get<int>(), 0);
  EXPECT_GT(v.at("commands").at("trailer_applied").get<int>(), 0);
  EXPECT_EQ(0, v.at("frames").at("rejected").at("checksum").get<int>());
  EXPECT_EQ(0, v.at("frames").at("rejected").at("repeated").get<int>());
  EXPECT_EQ(0, v.at("frames").at("encode_errors").get<int>());
  EXPECT_GT(v.at("loop").at("frames_sent").get<int>(), 0);
}

}  // namespace
}  // namespace hitch::vehicle

// `hitch serve` as a process: the embedded default drives the virtual vehicle and engages, a
// signal stops it cleanly, SocketCAN fails clearly on a kernel without CAN, bad configuration
// is a usage error that names the key; a killed run is readable through the HTTP API of the next
// start, POST routes need the token, an address in use is a clear failure.
//
// Every process listens on 127.0.0.1 port 0 (an ephemeral port, read back from the log): the
// default 8080 would collide between tests run in parallel and with anything else on the machine.

#include <gtest/gtest.h>

#include <cctype>
#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "beast_client.hpp"
#include "hitch/db/store.hpp"
#include "support/background_process.hpp"
#include "support/hitch_process.hpp"

namespace hitch {
namespace {

class ServeCommand : public testing::HitchProcessTest {};

/// `serve` with the HTTP API on an ephemeral port, then `args`.
std::vector<std::string> serve(std::vector<std::string> args) {
  args.insert(args.begin(), {"serve", "--http", "127.0.0.1:0"});
  return args;
}

/// The port of the log line "HTTP API listening on http://127.0.0.1:PORT/api/v1" in the stderr
/// file of `process`; 0 when the process exits or `timeout` passes first.
unsigned short wait_for_http_port(testing::BackgroundProcess& process,
                                  const std::filesystem::path& err_file,
                                  std::chrono::milliseconds timeout = std::chrono::seconds(60)) {
  static const std::string kMarker = "HTTP API listening on http://127.0.0.1:";
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    const std::string err = testing::read_text(err_file);
    const std::size_t at = err.find(kMarker);
    if (at != std::string::npos) {
      const std::size_t begin = at + kMarker.size();
      const std::size_t end = err.find('/', begin);
      if (end != std::string::npos) {
        return static_cast<unsigned short>(std::stoi(err.substr(begin, end - begin)));
      }
    }
    (void)process.wait(std::chrono::milliseconds(0));
    if (process.exited()) return 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return 0;
}

/// GET `target` as JSON (a discarded value when the body is not JSON).
nlohmann::json get_json(unsigned short port, const std::string& target, int* status = nullptr) {
  const testing::http::Reply reply = testing::http::request(port, "GET", target);
  if (status != nullptr) *status = reply.status;
  return nlohmann::json::parse(reply.body, nullptr, false);
}

/// Polls GET /api/v1/status until the store has committed at least `samples` samples.
bool wait_for_stored_samples(unsigned short port, std::int64_t samples,
                             std::chrono::milliseconds timeout = std::chrono::seconds(60)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    const nlohmann::json status = get_json(port, "/api/v1/status");
    if (status.is_object() && status.contains("storage") &&
        status["storage"].value("samples_written", std::int64_t{0}) >= samples) {
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

std::string trimmed(std::string text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  return text;
}

/// Rows of the telemetry CSV whose `state` column equals `state`.
int rows_in_state(const std::string& csv, const std::string& state) {
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  int n = 0;
  while (std::getline(in, line)) {
    if (line.find("," + state + ",") != std::string::npos) ++n;
  }
  return n;
}

TEST_F(ServeCommand, EmbeddedDefaultEngagesAndStopsAfterTheDuration) {
  const std::string csv = file("samples.csv").string();
  const testing::Outcome o =
      run(serve({"--duration", "4", "--data", file("data").string(), "--telemetry-csv", csv}));
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_NE(o.err.find("embedded virtual vehicle"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("supervisor standby -> engaged"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("loop statistics"), std::string::npos) << o.err;
  EXPECT_EQ(o.err.find("SAFE STATE"), std::string::npos) << o.err;
  EXPECT_TRUE(std::filesystem::is_directory(file("data")));
  const std::string rows = testing::read_text(csv);
  EXPECT_GE(rows_in_state(rows, "engaged"), 20) << rows.substr(0, 2000);
}

TEST_F(ServeCommand, SigtermStopsTheServiceCleanly) {
  testing::BackgroundProcess process(HITCH_EXE, serve({"--data", file("data").string()}),
                                     file("out.txt").string(), file("err.txt").string());
  ASSERT_GT(process.pid(), 0);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  process.signal(SIGTERM);
  EXPECT_EQ(process.wait(std::chrono::seconds(10)), 0);
  const std::string err = testing::read_text(file("err.txt"));
  EXPECT_NE(err.find("signal 15: stopping"), std::string::npos) << err;
  EXPECT_NE(err.find("control loop stopped"), std::string::npos) << err;
}

TEST_F(ServeCommand, OperatorEngagesAndDisengagesWithSignals) {
  const std::string config = file("manual.toml").string();
  {
    std::ofstream c(config);
    c << "[guidance]\nengage_at_start = false\n";
  }
  testing::BackgroundProcess process(HITCH_EXE,
                                     serve({"--config", config, "--data", file("data").string()}),
                                     file("out.txt").string(), file("err.txt").string());
  ASSERT_GT(process.pid(), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));  // estimator warm-up
  process.signal(SIGUSR1);
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  process.signal(SIGUSR1);  // already engaged: refused with the reason
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  process.signal(SIGUSR2);
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  process.signal(SIGTERM);
  ASSERT_EQ(process.wait(std::chrono::seconds(10)), 0);
  const std::string err = testing::read_text(file("err.txt"));
  EXPECT_NE(err.find("engage (SIGUSR1) accepted: engaged"), std::string::npos) << err;
  EXPECT_NE(err.find("engage (SIGUSR1) refused: already_engaged"), std::string::npos) << err;
  EXPECT_NE(err.find("disengage (SIGUSR2) accepted: standby"), std::string::npos) << err;
  EXPECT_EQ(err.find("supervisor standby -> engaged"), err.rfind("supervisor standby -> engaged"))
      << "engaged exactly once: " << err;
}

TEST_F(ServeCommand, RunsAreStoredAndAKilledRunIsMarkedAbortedAtTheNextStart) {
  const std::string data = file("data").string();
  {
    testing::BackgroundProcess process(HITCH_EXE, serve({"--data", data}),
                                       file("out1.txt").string(), file("err1.txt").string());
    ASSERT_GT(process.pid(), 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(4000));  // engaged for ~2.5 s
    process.signal(SIGKILL);
    process.wait(std::chrono::seconds(5));
  }
  const testing::Outcome second = run(serve({"--data", data, "--duration", "3"}));
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_NE(second.err.find("was interrupted"), std::string::npos) << second.err;

  db::Store store = db::Store::open_read_only(std::filesystem::path(data) / "hitch.db");
  EXPECT_EQ(store.integrity_check(), "ok");
  const db::RunPage page = store.list_runs(db::RunFilter{});
  ASSERT_EQ(page.total, 2) << second.err;
  const db::RunInfo* killed = nullptr;
  const db::RunInfo* clean = nullptr;
  for (const db::RunInfo& r : page.runs) (r.state == db::RunState::kAborted ? killed : clean) = &r;
  ASSERT_TRUE(killed != nullptr && clean != nullptr);
  // The killed run lost at most its last uncommitted batch (200 ms): ~2.5 s engaged were stored.
  EXPECT_GE(killed->sample_count, 15);
  ASSERT_TRUE(clean->end.has_value());
  EXPECT_EQ(clean->end->reason, "service stopped");
  EXPECT_GE(clean->sample_count, 10);
  EXPECT_NE(clean->end->summary_json.find("\"errors_m\""), std::string::npos);
}

TEST_F(ServeCommand, AKilledRunIsReadableThroughTheApiOfTheNextStart) {
  const std::string data = file("data").string();
  {
    testing::BackgroundProcess first(HITCH_EXE, serve({"--data", data}), file("out1.txt").string(),
                                     file("err1.txt").string());
    ASSERT_GT(first.pid(), 0);
    const unsigned short port = wait_for_http_port(first, file("err1.txt"));
    ASSERT_NE(port, 0) << testing::read_text(file("err1.txt"));
    // Engaged, and at least one batch committed (the writer commits every 200 ms).
    ASSERT_TRUE(wait_for_stored_samples(port, 10)) << testing::read_text(file("err1.txt"));
    first.signal(SIGKILL);
    first.wait(std::chrono::seconds(5));
    ASSERT_TRUE(first.exited());
  }

  testing::BackgroundProcess second(HITCH_EXE, serve({"--data", data}), file("out2.txt").string(),
                                    file("err2.txt").string());
  ASSERT_GT(second.pid(), 0);
  const unsigned short port = wait_for_http_port(second, file("err2.txt"));
  ASSERT_NE(port, 0) << testing::read_text(file("err2.txt"));
  const std::string err2 = testing::read_text(file("err2.txt"));
  EXPECT_NE(err2.find("run 1 was interrupted"), std::string::npos) << err2;
  EXPECT_NE(err2.find("marked aborted"), std::string::npos) << err2;

  int status = 0;
  const nlohmann::json run = get_json(port, "/api/v1/runs/1", &status);
  ASSERT_EQ(status, 200) << run.dump();
  EXPECT_EQ(run.value("state", ""), "aborted") << run.dump();
  const std::int64_t sample_count = run.value("sample_count", std::int64_t{0});
  EXPECT_GE(sample_count, 10) << run.dump();

  const nlohmann::json samples = get_json(port, "/api/v1/runs/1/samples", &status);
  ASSERT_EQ(status, 200) << samples.dump().substr(0, 2000);
  ASSERT_TRUE(samples.contains("rows") && samples["rows"].is_array())
      << samples.dump().substr(0, 2000);
  EXPECT_EQ(samples.value("run_id", std::int64_t{0}), 1);
  const nlohmann::json& rows = samples["rows"];
  EXPECT_EQ(static_cast<std::int64_t>(rows.size()), sample_count);
  ASSERT_TRUE(samples["columns"].is_array() && !samples["columns"].empty());
  EXPECT_EQ(samples["columns"][0], "index");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i][0].get<std::int64_t>(), static_cast<std::int64_t>(i)) << "row " << i;
  }

  const testing::http::Reply summary =
      testing::http::request(port, "GET", "/api/v1/runs/1/summary");
  EXPECT_EQ(summary.status, 200) << summary.body;
  EXPECT_EQ(summary.header("x-hitch-summary").value_or(""), "computed-from-samples");
  const nlohmann::json summary_json = nlohmann::json::parse(summary.body, nullptr, false);
  EXPECT_TRUE(summary_json.is_object() && summary_json.contains("errors_m")) << summary.body;

  second.signal(SIGTERM);
  ASSERT_EQ(second.wait(std::chrono::seconds(20)), 0) << testing::read_text(file("err2.txt"));
  const db::Store store = db::Store::open_read_only(std::filesystem::path(data) / "hitch.db");
  EXPECT_EQ(store.integrity_check(), "ok");
}

TEST_F(ServeCommand, PostNeedsTheTokenAndAnAddressInUseIsAClearFailure) {
  const std::string data = file("data").string();
  testing::BackgroundProcess process(HITCH_EXE, serve({"--data", data}), file("out.txt").string(),
                                     file("err.txt").string());
  ASSERT_GT(process.pid(), 0);
  const unsigned short port = wait_for_http_port(process, file("err.txt"));
  ASSERT_NE(port, 0) << testing::read_text(file("err.txt"));
  const std::filesystem::path token_file = std::filesystem::path(data) / "api-token";
  EXPECT_NE(
      testing::read_text(file("err.txt")).find("API token generated in " + token_file.string()),
      std::string::npos)
      << testing::read_text(file("err.txt"));

  const testing::http::Reply anonymous = testing::http::request(port, "POST", "/api/v1/engage");
  EXPECT_EQ(anonymous.status, 401) << anonymous.body;
  const nlohmann::json anonymous_json = nlohmann::json::parse(anonymous.body, nullptr, false);
  ASSERT_TRUE(anonymous_json.is_object()) << anonymous.body;
  EXPECT_EQ(anonymous_json["error"].value("code", ""), "unauthorized") << anonymous.body;

  const std::string token = trimmed(testing::read_text(token_file));
  ASSERT_FALSE(token.empty());
  const testing::http::Reply engage = testing::http::request(
      port, "POST", "/api/v1/engage", {{"Authorization", "Bearer " + token}});
  // 200 when it engages now, 409 (`already_engaged` after the automatic engagement,
  // `initialising` before the estimator is ready): a JSON body either way.
  EXPECT_TRUE(engage.status == 200 || engage.status == 409) << engage.status << " " << engage.body;
  EXPECT_TRUE(nlohmann::json::parse(engage.body, nullptr, false).is_object()) << engage.body;

  const std::string address = "127.0.0.1:" + std::to_string(port);
  const testing::Outcome taken =
      run({"serve", "--http", address, "--data", file("data2").string(), "--duration", "5"});
  EXPECT_NE(taken.exit_code, 0) << taken.err;
  // The startup log names the address too: look at the error line itself.
  const std::size_t error_at = taken.err.find("hitch: error: ");
  ASSERT_NE(error_at, std::string::npos) << taken.err;
  const std::string error_line =
      taken.err.substr(error_at, taken.err.find('\n', error_at) - error_at);
  EXPECT_NE(error_line.find(address), std::string::npos) << taken.err;

  process.signal(SIGTERM);
  EXPECT_EQ(process.wait(std::chrono::seconds(20)), 0) << testing::read_text(file("err.txt"));
}

TEST_F(ServeCommand, SocketCanWithoutKernelSupportFailsClearly) {
  const testing::Outcome o = run(serve({"--can", "can0", "--data", file("data").string()}));
  // The development machines' kernel has no CAN support (socket(PF_CAN) fails with
  // EAFNOSUPPORT); on a vehicle the same command opens can0.
  EXPECT_EQ(o.exit_code, 1) << o.err;
  EXPECT_NE(o.err.find("hitch: error: socketcan: this kernel has no CAN support, cannot open "
                       "'can0'"),
            std::string::npos)
      << o.err;
}

TEST_F(ServeCommand, BadConfigurationIsAUsageErrorNamingTheKey) {
  const std::string config = file("bad.toml").string();
  {
    std::ofstream c(config);
    c << "[loop]\nperiod_s = 5.0\n";
  }
  const testing::Outcome o = run(serve({"--config", config}));
  EXPECT_EQ(o.exit_code, 2) << o.err;
  EXPECT_NE(o.err.find("loop.period_s"), std::string::npos) << o.err;
  const testing::Outcome both = run(serve({"--can", "can0", "--transport", "udp://127.0.0.1:1"}));
  EXPECT_EQ(both.exit_code, 2) << both.err;
}

TEST_F(ServeCommand, PrintConfigShowsTheEffectiveConfiguration) {
  const testing::Outcome o = run({"serve", "--print-config", "--http", "127.0.0.1:9090"});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_NE(o.out.find("\"listen\": \"127.0.0.1:9090\""), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("\"transport\": \"inproc\""), std::string::npos) << o.out;
}

}  // namespace
}  // namespace hitch

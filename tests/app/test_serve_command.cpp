// `hitch serve` as a process: the embedded default drives the virtual vehicle and engages, a
// signal stops it cleanly, SocketCAN fails clearly on a kernel without CAN, bad configuration
// is a usage error that names the key.

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "hitch/db/store.hpp"
#include "support/background_process.hpp"
#include "support/hitch_process.hpp"

namespace hitch {
namespace {

class ServeCommand : public testing::HitchProcessTest {};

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
      run({"serve", "--duration", "4", "--data", file("data").string(), "--telemetry-csv", csv});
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
  testing::BackgroundProcess serve(HITCH_EXE, {"serve", "--data", file("data").string()},
                                   file("out.txt").string(), file("err.txt").string());
  ASSERT_GT(serve.pid(), 0);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  serve.signal(SIGTERM);
  EXPECT_EQ(serve.wait(std::chrono::seconds(10)), 0);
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
  testing::BackgroundProcess serve(HITCH_EXE,
                                   {"serve", "--config", config, "--data", file("data").string()},
                                   file("out.txt").string(), file("err.txt").string());
  ASSERT_GT(serve.pid(), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));  // estimator warm-up
  serve.signal(SIGUSR1);
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  serve.signal(SIGUSR1);  // already engaged: refused with the reason
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  serve.signal(SIGUSR2);
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  serve.signal(SIGTERM);
  ASSERT_EQ(serve.wait(std::chrono::seconds(10)), 0);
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
    testing::BackgroundProcess serve(HITCH_EXE, {"serve", "--data", data},
                                     file("out1.txt").string(), file("err1.txt").string());
    ASSERT_GT(serve.pid(), 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(4000));  // engaged for ~2.5 s
    serve.signal(SIGKILL);
    serve.wait(std::chrono::seconds(5));
  }
  const testing::Outcome second = run({"serve", "--data", data, "--duration", "3"});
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

TEST_F(ServeCommand, SocketCanWithoutKernelSupportFailsClearly) {
  const testing::Outcome o = run({"serve", "--can", "can0", "--data", file("data").string()});
  // This machine's kernel has no CAN (NOTES.md); on a vehicle the same command opens can0.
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
  const testing::Outcome o = run({"serve", "--config", config});
  EXPECT_EQ(o.exit_code, 2) << o.err;
  EXPECT_NE(o.err.find("loop.period_s"), std::string::npos) << o.err;
  const testing::Outcome both = run({"serve", "--can", "can0", "--transport", "udp://127.0.0.1:1"});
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

// End to end over UDP between two processes: `hitch vehicle` (the plant as a CAN node) and
// `hitch serve --transport udp://...` (the control runtime), one figure-8 lap in real time
// (~165 s). The TRUE tracking errors (measured by the vehicle) must match the in-process
// simulation of `hitch sim` within 10 %; the run's loop lateness and GNSS-frame-to-steering-
// frame latency are printed for the report (docs/benchmarks.md). Registered RUN_SERIAL: a
// real-time loop on a 2-core machine next to Ipopt-heavy tests is not a fair test of it.

#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hitch/simulation/run.hpp"
#include "support/background_process.hpp"
#include "support/hitch_process.hpp"

namespace hitch {
namespace {

/// A UDP port that was free a moment ago (bind to 0, read it back, close).
int free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  ::close(fd);
  return ntohs(a.sin_port);
}

std::vector<double> csv_column(const std::string& path, const std::string& name,
                               const std::string& only_state = "") {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) header.push_back(h);
  const auto col = std::find(header.begin(), header.end(), name) - header.begin();
  const auto state_col = std::find(header.begin(), header.end(), "state") - header.begin();
  std::vector<double> v;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    if (static_cast<std::size_t>(col) >= cells.size()) continue;
    if (!only_state.empty() && cells[static_cast<std::size_t>(state_col)] != only_state) continue;
    v.push_back(std::stod(cells[static_cast<std::size_t>(col)]));
  }
  return v;
}

double quantile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank == 0 ? 0 : rank - 1)];
}

class UdpLap : public testing::HitchProcessTest {};

TEST_F(UdpLap, LapWithTheVehicleInAnotherProcessTracksLikeTheSimulation) {
  const int vehicle_port = free_udp_port();
  const int serve_port = free_udp_port();
  ASSERT_NE(vehicle_port, serve_port);
  const std::string config = file("engage.toml").string();
  {
    std::ofstream c(config);
    c << "[guidance]\nengage_at_start = true\n";
  }
  const std::string csv = file("samples.csv").string();
  const std::string vehicle_json = file("vehicle.json").string();
  testing::BackgroundProcess serve(HITCH_EXE,
                                   {"serve", "--config", config, "--transport",
                                    "udp://127.0.0.1:" + std::to_string(vehicle_port) +
                                        "?local=127.0.0.1:" + std::to_string(serve_port),
                                    "--telemetry-csv", csv, "--data", file("data").string()},
                                   file("serve.out").string(), file("serve.err").string());
  testing::BackgroundProcess vehicle(
      HITCH_EXE,
      {"vehicle", "--transport",
       "udp://127.0.0.1:" + std::to_string(serve_port) +
           "?local=127.0.0.1:" + std::to_string(vehicle_port),
       "--scenario", "wet-grass", "--seed", "1", "--laps", "1", "--json", vehicle_json},
      file("vehicle.out").string(), file("vehicle.err").string());
  ASSERT_GT(serve.pid(), 0);
  ASSERT_GT(vehicle.pid(), 0);
  // A lap takes ~165 s. Give up early (with the log) if the runtime left the engaged state: the
  // vehicle would then drift off the path and never finish its lap.
  int vehicle_exit = -1;
  for (int s = 0; s < 400 && !vehicle.exited(); ++s) {
    vehicle_exit = vehicle.wait(std::chrono::seconds(1));
    const std::string log = testing::read_text(file("serve.err"));
    ASSERT_EQ(log.find("SAFE STATE"), std::string::npos)
        << "the runtime tripped the safe state (a heavily loaded machine can stall a real-time "
           "loop past the watchdog):\n"
        << log;
  }
  serve.signal(SIGTERM);
  const int serve_exit = serve.wait(std::chrono::seconds(20));
  const std::string serve_log = testing::read_text(file("serve.err"));
  ASSERT_EQ(vehicle_exit, 0) << testing::read_text(file("vehicle.err"));
  ASSERT_EQ(serve_exit, 0) << serve_log;

  const nlohmann::json v = nlohmann::json::parse(testing::read_text(vehicle_json));
  simulation::SimulationOptions o;  // the same loop and vehicle on simulated time, one lap
  const control::RunMetrics sim = simulation::run_simulation(o, nullptr).summary.metrics;
  const auto& e = v.at("errors_m");
  struct Row {
    const char* body;
    const char* part;
    double sim_m;
  } rows[] = {{"tractor", "straight", sim.errors.tractor_straight.mean_m},
              {"tractor", "curved", sim.errors.tractor_curved.mean_m},
              {"trailer", "straight", sim.errors.trailer_straight.mean_m},
              {"trailer", "curved", sim.errors.trailer_curved.mean_m}};
  for (const Row& r : rows) {
    const double udp_m = e.at(r.body).at(r.part).at("mean").get<double>();
    std::printf("%s %-8s mean error over UDP %.4f m, in-process %.4f m (%+.1f %%)\n", r.body,
                r.part, udp_m, r.sim_m, 100.0 * (udp_m / r.sim_m - 1.0));
    EXPECT_LE(std::abs(udp_m - r.sim_m), 0.10 * r.sim_m) << r.body << " " << r.part;
  }

  // The report: lateness and GNSS frame -> steering frame latency over the engaged lap.
  const std::vector<double> lateness = csv_column(csv, "lateness_ms", "engaged");
  std::vector<double> latency = csv_column(csv, "gnss_to_command_ms", "engaged");
  latency.erase(std::remove_if(latency.begin(), latency.end(), [](double x) { return x < 0; }),
                latency.end());
  ASSERT_GT(lateness.size(), 1400u) << "the lap should be ~1600 engaged samples";
  ASSERT_GT(latency.size(), 1200u);
  std::printf(
      "over UDP, %zu engaged samples: loop lateness median %.3f ms p99 %.3f ms max %.3f "
      "ms; GNSS frame -> steering frame median %.3f ms p99 %.3f ms\n",
      lateness.size(), quantile(lateness, 0.5), quantile(lateness, 0.99), quantile(lateness, 1.0),
      quantile(latency, 0.5), quantile(latency, 0.99));
  EXPECT_EQ(serve_log.find("SAFE STATE"), std::string::npos) << serve_log;
}

}  // namespace
}  // namespace hitch

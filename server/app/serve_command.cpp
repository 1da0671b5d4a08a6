#include "serve_command.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <system_error>
#include <thread>
#include <vector>

#include "cli.hpp"
#include "dashboard_dir.hpp"
#include "hitch/runtime/runtime.hpp"
#include "service.hpp"
#include "telemetry_log.hpp"

namespace hitch::app {

namespace {

std::atomic<int> g_signal{0};
std::atomic<int> g_operator_request{0};  // SIGUSR1 engage, SIGUSR2 disengage (besides HTTP)
extern "C" void on_serve_stop_signal(int signal_number) { g_signal.store(signal_number); }
extern "C" void on_serve_operator_signal(int signal_number) {
  g_operator_request.store(signal_number);
}

void handle_operator_request(runtime::Runtime& rt) {
  const int request = g_operator_request.exchange(0);
  if (request == 0) return;
  const bool engage = request == SIGUSR1;
  const runtime::RequestResult r = engage ? rt.engage() : rt.disengage();
  if (r.accepted) {
    spdlog::info("{} (SIGUSR{}) accepted: {}", engage ? "engage" : "disengage", engage ? 1 : 2,
                 runtime::to_string(r.state));
  } else {
    spdlog::warn("{} (SIGUSR{}) refused: {} (faults: {})", engage ? "engage" : "disengage",
                 engage ? 1 : 2, runtime::to_string(r.refusal), runtime::fault::names(r.faults));
  }
}

}  // namespace

CLI::App* add_serve_subcommand(CLI::App& app, ServeArgs& args) {
  CLI::App* serve = app.add_subcommand(
      "serve", "The on-vehicle service: control runtime against the vehicle's CAN bus");
  add_serve_flags(*serve, args.config_path, args.overrides);
  serve->add_option("--telemetry-csv", args.telemetry_csv, "Write one CSV row per control sample")
      ->type_name("FILE");
  serve
      ->add_option("--duration", args.duration_s,
                   "Stop after this many seconds (default: run until SIGINT/SIGTERM)")
      ->check(CLI::Range(0.0, 1e7))
      ->type_name("S");
  serve->add_flag("--print-config", args.print_config,
                  "Print the effective configuration (JSON, the file schema) and exit");
  return serve;
}

int run_serve(const ServeArgs& args) {
  ServeConfig config =
      args.config_path.empty() ? default_serve_config() : load_serve_config(args.config_path);
  apply_serve_overrides(config, args.overrides);
  if (args.print_config) {
    std::cout << serve_config_json(config) << "\n";
    return kExitOk;
  }
  // The log goes to stderr (stdout is for --print-config and other data), as journald expects.
  if (!spdlog::get("hitch")) spdlog::set_default_logger(spdlog::stderr_color_mt("hitch"));
  spdlog::set_level(spdlog::level::from_str(config.log_level));
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ %v");
  spdlog::info("hitch {} serve: {}", HITCH_VERSION, describe(config));

  // Block the stop signals in every thread; this one waits for them below.
  g_signal.store(0);
  struct sigaction sa {};
  sa.sa_handler = on_serve_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  g_operator_request.store(0);
  struct sigaction op {};
  op.sa_handler = on_serve_operator_signal;
  sigemptyset(&op.sa_mask);
  sigaction(SIGUSR1, &op, nullptr);
  sigaction(SIGUSR2, &op, nullptr);

  std::unique_ptr<Service> service;
  try {
    service = std::make_unique<Service>(config, ServiceOptions{args.telemetry_csv});
    service->start();
  } catch (const std::exception& e) {
    spdlog::error("cannot start: {}", e.what());
    std::cerr << "hitch: error: " << e.what() << "\n";
    return kExitFailure;
  }
  runtime::Runtime& rt = service->runtime();
  spdlog::info("run store {}", (std::filesystem::path(config.data_dir) / "hitch.db").string());
  spdlog::info("API token {} {}", service->token_generated() ? "generated in" : "from",
               service->token_origin());
  const std::string address = config.http_listen.substr(0, config.http_listen.rfind(':'));
  spdlog::info("HTTP API listening on http://{}:{}/api/v1", address, service->http_port());
  if (const DashboardDir& dashboard = service->dashboard(); !dashboard.path.empty()) {
    spdlog::info("dashboard at http://{}:{}/ from {} ({})", address, service->http_port(),
                 dashboard.path, dashboard.reason);
  } else {
    spdlog::warn("no dashboard: {}; the API alone is served", dashboard.reason);
  }
  spdlog::info("control runtime on {} at {} Hz, scheduling {}", rt.transport_name(),
               1.0 / config.runtime.loop.period_s, rt.scheduling());
  if (rt.scheduling().rfind("normal:", 0) == 0) {
    spdlog::warn("real-time priority refused: {}", rt.scheduling());
  }

  const auto started = std::chrono::steady_clock::now();
  while (g_signal.load() == 0) {
    handle_operator_request(rt);
    if (args.duration_s > 0.0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count() >=
            args.duration_s) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (g_signal.load() != 0) spdlog::info("signal {}: stopping", g_signal.load());
  service->stop();
  service->log_final();
  return kExitOk;
}

}  // namespace hitch::app

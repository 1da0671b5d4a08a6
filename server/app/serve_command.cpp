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
#include "hitch/runtime/runtime.hpp"
#include "hitch/vehicle/vehicle_loop.hpp"
#include "hitch/vehicle/virtual_vehicle.hpp"
#include "hitch/vio/socketpair_transport.hpp"
#include "hitch/vio/transport_uri.hpp"
#include "run_recorder.hpp"
#include "telemetry_hub.hpp"
#include "telemetry_log.hpp"
#include "thread_pair_runner.hpp"

namespace hitch::app {

namespace {

std::atomic<int> g_signal{0};
std::atomic<int> g_operator_request{0};  // SIGUSR1 engage, SIGUSR2 disengage (until issue #5)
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
                 engage ? 1 : 2, runtime::to_string(r.refusal), fault_names(r.faults));
  }
}

/// The embedded virtual vehicle on its own thread (transport `inproc`).
class EmbeddedVehicle {
 public:
  EmbeddedVehicle(const ServeConfig& config, std::unique_ptr<vio::CanTransport> transport)
      : transport_(std::move(transport)) {
    vehicle::VirtualVehicleOptions o;
    o.scenario = control::scenario_by_name(config.scenario);
    o.scenario.speed_mps = config.runtime.speed_mps;
    o.seed = config.seed;
    o.path = config.runtime.path;
    o.field_origin = config.runtime.field_origin;
    o.addresses = config.runtime.addresses;
    vehicle_ = std::make_unique<vehicle::VirtualVehicle>(o);
    thread_ =
        std::thread([this] { (void)vehicle::run_virtual_vehicle(*vehicle_, *transport_, stop_); });
  }
  ~EmbeddedVehicle() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }
  EmbeddedVehicle(const EmbeddedVehicle&) = delete;
  EmbeddedVehicle& operator=(const EmbeddedVehicle&) = delete;

 private:
  std::unique_ptr<vio::CanTransport> transport_;
  std::unique_ptr<vehicle::VirtualVehicle> vehicle_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

void prepare_data_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    throw std::system_error(ec, "--data: cannot create the data folder '" + dir + "'");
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
  prepare_data_dir(config.data_dir);
  spdlog::info("HTTP API on {}: not served yet (issue #5)", config.http_listen);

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

  const vio::TransportUri uri = vio::parse_transport_uri(config.transport);
  std::unique_ptr<vio::CanTransport> bus;
  std::unique_ptr<EmbeddedVehicle> embedded;
  if (uri.kind == vio::TransportKind::kInProcess) {
    auto [controller_end, vehicle_end] = vio::make_socketpair_transports();
    bus = std::move(controller_end);
    embedded = std::make_unique<EmbeddedVehicle>(config, std::move(vehicle_end));
    spdlog::info("embedded virtual vehicle: scenario {}, seed {}, over a socketpair",
                 config.scenario, config.seed);
  } else {
    try {
      bus = vio::open_transport(uri);
    } catch (const std::system_error& e) {
      spdlog::error("cannot open the vehicle transport: {}", e.what());
      std::cerr << "hitch: error: " << e.what() << "\n";
      return kExitFailure;
    }
  }
  std::unique_ptr<ThreadPairRunner> runner;
  if (config.agent_threads == 2) runner = std::make_unique<ThreadPairRunner>();
  TelemetryLog log(args.telemetry_csv);

  // The run store: every engaged stretch is a run, with its samples, events and summary.
  const std::filesystem::path db_file = std::filesystem::path(config.data_dir) / "hitch.db";
  db::StoreWriter store(db_file, db::StoreOptions{});
  spdlog::info("run store {}", db_file.string());
  for (const std::int64_t id : store.runs_aborted_at_open()) {
    spdlog::warn("run {} was interrupted (the service did not stop cleanly): marked aborted", id);
  }
  RunContext run_context;
  run_context.scenario_or_transport =
      uri.kind == vio::TransportKind::kInProcess
          ? "inproc " + config.scenario + " seed " + std::to_string(config.seed)
          : config.transport;
  run_context.config_json = serve_config_json(config);
  run_context.limits = config.runtime.controller.limits;
  RunRecorder recorder(store, run_context);

  runtime::Runtime rt(config.runtime, *bus, runner.get());
  TelemetryHub hub(rt);
  hub.add_observer(&log);
  hub.add_observer(&recorder);
  rt.start();
  hub.start();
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
  rt.stop();
  hub.stop();  // drains the last records (the stop event ends the run)
  embedded.reset();
  store.close();
  const db::WriterStats ws = store.stats();
  spdlog::info("run store: {} samples and {} events written, {} dropped, {} batches",
               ws.samples_written, ws.events_written, ws.dropped(), ws.batches);
  log.finish(rt.counters());
  return kExitOk;
}

}  // namespace hitch::app

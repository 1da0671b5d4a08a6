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
#include "thread_pair_runner.hpp"

namespace hitch::app {

namespace {

std::atomic<int> g_signal{0};
std::atomic<int> g_operator_request{0};  // SIGUSR1 engage, SIGUSR2 disengage (until issue #5)
extern "C" void on_serve_stop_signal(int signal_number) { g_signal.store(signal_number); }
extern "C" void on_serve_operator_signal(int signal_number) {
  g_operator_request.store(signal_number);
}

std::string fault_names(std::uint32_t faults) {
  std::string out;
  for (int bit = 0; bit < runtime::fault::kCount; ++bit) {
    const std::uint32_t b = 1u << bit;
    if ((faults & b) == 0) continue;
    if (!out.empty()) out += ",";
    out += runtime::fault::name(b);
  }
  return out.empty() ? "none" : out;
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

void log_event(const runtime::RuntimeEvent& e) {
  using runtime::EventKind;
  switch (e.kind) {
    case EventKind::kStarted:
      spdlog::info("control loop started (sample {})", e.sample_index);
      break;
    case EventKind::kModeChanged:
      spdlog::info("mode {} -> {}", runtime::to_string(e.from_mode), runtime::to_string(e.to_mode));
      break;
    case EventKind::kStateChanged:
      if (e.to_state == runtime::SupervisorState::kSafeState) {
        spdlog::warn("SAFE STATE: steering held, guidance not active (faults: {})",
                     fault_names(e.faults));
      } else {
        spdlog::info("supervisor {} -> {}", runtime::to_string(e.from_state),
                     runtime::to_string(e.to_state));
      }
      break;
    case EventKind::kFaultRaised: spdlog::warn("fault raised: {}", fault_names(e.faults)); break;
    case EventKind::kFaultCleared: spdlog::info("fault cleared: {}", fault_names(e.faults)); break;
    case EventKind::kRequestRefused:
      spdlog::warn("request refused: {} (faults: {})", runtime::to_string(e.refusal),
                   fault_names(e.faults));
      break;
    case EventKind::kPathChanged: spdlog::info("path changed (sample {})", e.sample_index); break;
    case EventKind::kWatchdogTripped: spdlog::error("watchdog tripped"); break;
    case EventKind::kStopped:
      spdlog::info("control loop stopped after {} samples", e.sample_index);
      break;
  }
}

/// Median and 99th percentile (nearest rank) of `v` (sorted in place); 0 when empty.
struct Quantiles {
  double p50 = 0.0;
  double p99 = 0.0;
  double max = 0.0;
};
Quantiles quantiles(std::vector<double>& v) {
  Quantiles q;
  if (v.empty()) return q;
  std::sort(v.begin(), v.end());
  auto at = [&v](double p) {
    const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
    return v[std::min(v.size() - 1, rank == 0 ? 0 : rank - 1)];
  };
  q.p50 = at(0.50);
  q.p99 = at(0.99);
  q.max = v.back();
  return q;
}

/// The telemetry consumer: statistics for the log, optional CSV rows. Not real-time: when it
/// lags, the loop drops records and counts them (RuntimeCounters::telemetry_dropped).
class TelemetrySink {
 public:
  explicit TelemetrySink(const std::string& csv_path) {
    if (csv_path.empty()) return;
    csv_.open(csv_path, std::ios::out | std::ios::trunc);
    if (!csv_) {
      throw std::system_error(errno, std::generic_category(),
                              "--telemetry-csv: cannot open '" + csv_path + "'");
    }
    csv_ << "index,scheduled_ns,lateness_ms,loop_duration_ms,gnss_to_command_ms,"
            "tractor_gnss_age_ms,trailer_gnss_age_ms,mode,state,faults,steering,"
            "x_t,y_t,psi_t,x_i,y_i,psi_i,mu,kappa,eta,cmd_tractor_rad,cmd_trailer_rad,"
            "tractor_error_m,trailer_error_m,progress_m,prep_wall_ms,feedback_wall_ms\n";
  }

  void add(const runtime::SampleTelemetry& t) {
    lateness_s_.push_back(t.lateness_s);
    window_lateness_s_.push_back(t.lateness_s);
    if (t.gnss_to_command_s >= 0.0) {
      latency_s_.push_back(t.gnss_to_command_s);
      window_latency_s_.push_back(t.gnss_to_command_s);
    }
    last_ = t;
    if (!csv_.is_open()) return;
    csv_ << t.index << ',' << t.scheduled_ns << ',' << t.lateness_s * 1e3 << ','
         << t.loop_duration_s * 1e3 << ',' << t.gnss_to_command_s * 1e3 << ','
         << std::min(t.tractor_gnss_age_s, 1e6) * 1e3 << ','
         << std::min(t.trailer_gnss_age_s, 1e6) * 1e3 << ',' << runtime::to_string(t.mode) << ','
         << runtime::to_string(t.state) << ',' << t.faults << ',' << (t.steering ? 1 : 0);
    for (int i = 0; i < 6; ++i) csv_ << ',' << t.estimate(i);
    csv_ << ',' << t.slip.mu << ',' << t.slip.kappa << ',' << t.slip.eta << ','
         << t.command.tractor_rad << ',' << t.command.trailer_rad << ',' << t.tractor_error_m << ','
         << t.trailer_error_m << ',' << t.progress_m << ',' << t.preparation_wall_s * 1e3 << ','
         << t.feedback_wall_s * 1e3 << '\n';
  }

  void log_window(const runtime::RuntimeCounters& c) {
    const Quantiles l = quantiles(window_lateness_s_);
    const Quantiles g = quantiles(window_latency_s_);
    spdlog::info(
        "sample {}: {} {}, errors {:.3f}/{:.3f} m (estimated), progress {:.1f} m, lateness "
        "p50/p99 {:.3f}/{:.3f} ms, GNSS->command p50/p99 {:.3f}/{:.3f} ms, dropped {}",
        last_.index, runtime::to_string(last_.mode), runtime::to_string(last_.state),
        last_.tractor_error_m, last_.trailer_error_m, last_.progress_m, l.p50 * 1e3, l.p99 * 1e3,
        g.p50 * 1e3, g.p99 * 1e3, c.telemetry_dropped);
    window_lateness_s_.clear();
    window_latency_s_.clear();
  }

  void finish(const runtime::RuntimeCounters& c) {
    const Quantiles l = quantiles(lateness_s_);
    const Quantiles g = quantiles(latency_s_);
    spdlog::info(
        "loop statistics: {} samples, lateness p50 {:.3f} ms p99 {:.3f} ms max {:.3f} ms; "
        "GNSS frame -> steering frame p50 {:.3f} ms p99 {:.3f} ms ({} fixes); overruns {}, "
        "telemetry dropped {}, watchdog trips {}, send failures {}",
        c.samples, l.p50 * 1e3, l.p99 * 1e3, l.max * 1e3, g.p50 * 1e3, g.p99 * 1e3,
        latency_s_.size(), c.overruns, c.telemetry_dropped, c.watchdog_trips, c.send_failures);
    if (csv_.is_open()) {
      csv_.flush();
      if (!csv_) throw std::runtime_error("--telemetry-csv: write failed");
    }
  }

 private:
  std::ofstream csv_;
  std::vector<double> lateness_s_, latency_s_, window_lateness_s_, window_latency_s_;
  runtime::SampleTelemetry last_;
};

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
  TelemetrySink sink(args.telemetry_csv);

  runtime::Runtime rt(config.runtime, *bus, runner.get());
  rt.start();
  spdlog::info("control runtime on {} at {} Hz, scheduling {}", rt.transport_name(),
               1.0 / config.runtime.loop.period_s, rt.scheduling());
  if (rt.scheduling().rfind("normal:", 0) == 0) {
    spdlog::warn("real-time priority refused: {}", rt.scheduling());
  }

  const auto started = std::chrono::steady_clock::now();
  auto last_log = started;
  runtime::SampleTelemetry t;
  runtime::RuntimeEvent e;
  while (g_signal.load() == 0) {
    handle_operator_request(rt);
    bool any = false;
    while (rt.pop_event(e)) {
      log_event(e);
      any = true;
    }
    while (rt.pop_telemetry(t)) {
      sink.add(t);
      any = true;
    }
    const auto now = std::chrono::steady_clock::now();
    if (now - last_log >= std::chrono::seconds(10)) {
      sink.log_window(rt.counters());
      last_log = now;
    }
    if (args.duration_s > 0.0 &&
        std::chrono::duration<double>(now - started).count() >= args.duration_s) {
      break;
    }
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (g_signal.load() != 0) spdlog::info("signal {}: stopping", g_signal.load());
  rt.stop();
  while (rt.pop_event(e)) log_event(e);
  while (rt.pop_telemetry(t)) sink.add(t);
  embedded.reset();
  sink.finish(rt.counters());
  return kExitOk;
}

}  // namespace hitch::app

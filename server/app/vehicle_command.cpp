#include "vehicle_command.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "cli.hpp"
#include "hitch/vio/geodesy.hpp"
#include "hitch/vio/transport_uri.hpp"
#include "summary_json.hpp"

namespace hitch::app {
namespace {

// ---- Signals: the handlers only touch lock-free atomics (async-signal-safe). ----

std::atomic<bool> g_stop{false};
std::atomic<unsigned> g_lockout_toggles{0};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<unsigned>::is_always_lock_free);

extern "C" void on_stop_signal(int /*signal*/) { g_stop.store(true, std::memory_order_relaxed); }
extern "C" void on_lockout_signal(int /*signal*/) {
  g_lockout_toggles.fetch_add(1, std::memory_order_relaxed);
}

/// Installs the handlers of SIGINT, SIGTERM (stop) and SIGUSR1 (toggle the lockout) and
/// restores the previous ones on destruction.
class ScopedSignalHandlers {
 public:
  ScopedSignalHandlers() {
    install(SIGINT, on_stop_signal, previous_[0]);
    install(SIGTERM, on_stop_signal, previous_[1]);
    install(SIGUSR1, on_lockout_signal, previous_[2]);
  }
  ~ScopedSignalHandlers() {
    ::sigaction(SIGINT, &previous_[0], nullptr);
    ::sigaction(SIGTERM, &previous_[1], nullptr);
    ::sigaction(SIGUSR1, &previous_[2], nullptr);
  }
  ScopedSignalHandlers(const ScopedSignalHandlers&) = delete;
  ScopedSignalHandlers& operator=(const ScopedSignalHandlers&) = delete;

 private:
  static void install(int signal, void (*handler)(int), struct sigaction& previous) {
    struct sigaction action {};
    action.sa_handler = handler;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART;
    if (::sigaction(signal, &action, &previous) != 0) {
      throw std::system_error(errno, std::generic_category(), "sigaction");
    }
  }
  struct sigaction previous_[3]{};
};

// ---- Arguments ----

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

/// One decimal number filling all of `text`, or false.
bool parse_double(const std::string& text, double& out) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return errno == 0 && end == text.c_str() + text.size();
}

vio::GeodeticPoint parse_origin(const std::string& text) {
  vio::GeodeticPoint origin = vio::kDefaultFieldOrigin;
  const std::size_t comma = text.find(',');
  if (comma == std::string::npos || !parse_double(text.substr(0, comma), origin.latitude_deg) ||
      !parse_double(text.substr(comma + 1), origin.longitude_deg)) {
    throw std::invalid_argument("--origin must be LAT,LON in degrees (got '" + text + "')");
  }
  return origin;
}

vio::TransportUri parse_transport(const std::string& uri) {
  vio::TransportUri parsed = vio::parse_transport_uri(uri);
  if (parsed.kind == vio::TransportKind::kInProcess) {
    throw std::invalid_argument(
        "--transport inproc: the in-process vehicle exists only inside `hitch serve`; give "
        "`hitch vehicle` a transport to another process, e.g. udp://127.0.0.1:PORT");
  }
  return parsed;
}

/// Opens the transport; a failure to open counts as a bad argument (like an unwritable file).
std::unique_ptr<vio::CanTransport> open(const vio::TransportUri& uri, const std::string& text) {
  try {
    return vio::open_transport(uri);
  } catch (const std::system_error& e) {
    throw std::invalid_argument("--transport: cannot open '" + text + "': " + e.what());
  }
}

/// The --json file, opened (and so checked) before the run.
std::unique_ptr<std::ofstream> open_json(const std::string& path) {
  if (path.empty()) return nullptr;
  errno = 0;
  auto file = std::make_unique<std::ofstream>(path, std::ios::out | std::ios::trunc);
  if (!file->is_open()) {
    const int err = errno;
    throw std::invalid_argument("--json: cannot open '" + path + "' for writing" +
                                (err != 0 ? std::string(" (") + std::strerror(err) + ")" : ""));
  }
  return file;
}

// ---- Progress ----

const char* tractor_mode_name(vehicle::TractorSteerMode mode) {
  switch (mode) {
    case vehicle::TractorSteerMode::kManual: return "manual";
    case vehicle::TractorSteerMode::kGuided: return "guided";
    case vehicle::TractorSteerMode::kHold: return "hold";
  }
  return "unknown";
}

void print_progress(const vehicle::VirtualVehicle& v) {
  const vehicle::VehicleCounters& c = v.counters();
  char line[160];
  std::snprintf(line, sizeof line, "t %.1f s, %.1f m (%.3f laps), speed %.2f m/s", v.time_s(),
                v.progress_m(), v.laps(), v.speed_mps());
  std::cerr << "hitch vehicle: " << line << ", tractor "
            << tractor_mode_name(v.steering().tractor_mode) << ", lockout "
            << (v.operator_lockout() ? "on" : "off") << ", frames " << c.frames_received << " in / "
            << c.frames_emitted << " out, " << c.frames_rejected() << " rejected\n";
}

/// The loop's on_tick: applies SIGUSR1 toggles and prints a line every 10 s.
class TickHandler {
 public:
  void operator()(vehicle::VirtualVehicle& v, double now_s) {
    const unsigned toggles = g_lockout_toggles.load(std::memory_order_relaxed);
    if (toggles != applied_toggles_) {
      const bool flip = ((toggles - applied_toggles_) & 1u) != 0;
      applied_toggles_ = toggles;
      if (flip) v.set_operator_lockout(!v.operator_lockout());
      std::cerr << "hitch vehicle: operator lockout " << (v.operator_lockout() ? "on" : "off")
                << " (SIGUSR1)\n";
    }
    if (now_s >= next_report_s_) {
      if (next_report_s_ > 0.0) print_progress(v);
      next_report_s_ += kReportPeriodS;
    }
  }

 private:
  static constexpr double kReportPeriodS = 10.0;
  unsigned applied_toggles_ = g_lockout_toggles.load(std::memory_order_relaxed);
  double next_report_s_ = 0.0;
};

}  // namespace

CLI::App* add_vehicle_subcommand(CLI::App& app, VehicleArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "vehicle",
      "The virtual vehicle as a CAN node in this process, for a controller in another one "
      "(SIGUSR1 toggles the operator lockout; SIGINT/SIGTERM stop)");
  cmd->add_option("--transport", a.transport,
                  "CAN transport: udp://HOST:PORT[?local=[HOST:]PORT], udp://?local=PORT, or a "
                  "SocketCAN interface (not inproc)")
      ->required()
      ->type_name("URI");
  cmd->add_option("--scenario", a.scenario, "Plant scenario: " + join(control::scenario_names()))
      ->required()
      ->type_name("NAME");
  cmd->add_option("--seed", a.seed, "Seed of the plant's random processes")
      ->check(digits_only())
      ->capture_default_str()
      ->type_name("N");
  cmd->add_option_function<double>(
         "--laps",
         [&a](double v) {
           a.laps = v;
           a.laps_set = true;
         },
         "Stop after this many figure-8 laps of true progress, in (0, 1000]; default: until "
         "SIGINT/SIGTERM")
      ->type_name("X");
  cmd->add_option("--start-s", a.start_s_m, "Start at this arc length of the path, m")
      ->capture_default_str()
      ->type_name("M");
  cmd->add_option("--origin", a.origin,
                  "Field origin of the east/north frame, WGS84 degrees (default " +
                      num(vio::kDefaultFieldOrigin.latitude_deg) + "," +
                      num(vio::kDefaultFieldOrigin.longitude_deg) + ")")
      ->type_name("LAT,LON");
  cmd->add_option("--json", a.json_path,
                  "At exit, write the true tracking summary and the vehicle's counters as JSON")
      ->type_name("FILE");
  return cmd;
}

vehicle::VirtualVehicleOptions make_vehicle_options(const VehicleArgs& args) {
  const std::vector<std::string> scenarios = control::scenario_names();
  bool known = false;
  for (const auto& s : scenarios) known = known || s == args.scenario;
  if (!known) {
    throw std::invalid_argument("--scenario: unknown scenario '" + args.scenario +
                                "' (known: " + join(scenarios) + ")");
  }
  if (args.laps_set && (!std::isfinite(args.laps) || args.laps <= 0.0 || args.laps > 1000.0)) {
    throw std::invalid_argument("--laps must be finite and in (0, 1000] (got " + num(args.laps) +
                                ")");
  }
  if (!std::isfinite(args.start_s_m)) {
    throw std::invalid_argument("--start-s must be finite (got " + num(args.start_s_m) + ")");
  }
  vehicle::VirtualVehicleOptions o;
  o.scenario = control::scenario_by_name(args.scenario);
  o.seed = args.seed;
  o.start_s_m = args.start_s_m;
  if (!args.origin.empty()) {
    o.field_origin = parse_origin(args.origin);
    try {
      const vio::FieldFrame check(o.field_origin);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("--origin " + args.origin + ": " + e.what());
    }
  }
  o.validate();
  return o;
}

nlohmann::json vehicle_report_json(const vehicle::VirtualVehicle& v,
                                   const vehicle::VehicleLoopResult& loop,
                                   const std::string& transport_name) {
  const vehicle::VehicleCounters& c = v.counters();
  nlohmann::json frames = {{"received", c.frames_received},
                           {"accepted", c.frames_accepted},
                           {"emitted", c.frames_emitted},
                           {"encode_errors", c.encode_errors},
                           {"ignored",
                            {{"foreign_source", c.ignored_foreign_source},
                             {"unknown_pgn", c.ignored_unknown_pgn},
                             {"wrong_destination", c.ignored_wrong_destination}}},
                           {"rejected",
                            {{"checksum", c.rejected_checksum},
                             {"repeated", c.rejected_repeated},
                             {"stale", c.rejected_stale},
                             {"e2e_other", c.rejected_e2e_other},
                             {"malformed", c.rejected_malformed}}},
                           {"e2e_counter_gaps", c.e2e_counter_gaps},
                           {"e2e_lost_frames", c.e2e_lost_frames}};
  nlohmann::json commands = {{"guidance_applied", c.guidance_commands_applied},
                             {"trailer_applied", c.trailer_commands_applied},
                             {"heartbeats", c.heartbeats},
                             {"ignored_lockout", c.commands_ignored_lockout},
                             {"timeouts", c.command_timeouts}};
  nlohmann::json loop_json = {{"ticks", loop.ticks},
                              {"late_ticks", loop.late_ticks},
                              {"frames_sent", loop.frames_sent},
                              {"send_failures", loop.send_failures},
                              {"receive_errors", loop.receive_errors},
                              {"duration_s", loop.duration_s}};
  return {{"stop_reason", std::string(vehicle::to_string(loop.reason))},
          {"transport", transport_name},
          {"time_s", v.time_s()},
          {"progress_m", v.progress_m()},
          {"laps", v.laps()},
          {"operator_lockout", v.operator_lockout()},
          {"frames", std::move(frames)},
          {"commands", std::move(commands)},
          {"loop", std::move(loop_json)}};
}

int run_vehicle(const VehicleArgs& args) {
  const vehicle::VirtualVehicleOptions options = make_vehicle_options(args);
  const vio::TransportUri uri = parse_transport(args.transport);
  const std::unique_ptr<std::ofstream> json = open_json(args.json_path);
  const std::unique_ptr<vio::CanTransport> transport = open(uri, args.transport);
  const std::string transport_name(transport->name());
  vehicle::VirtualVehicle v(options);

  g_stop.store(false, std::memory_order_relaxed);
  const ScopedSignalHandlers signals;
  std::cerr << "hitch vehicle: scenario " << options.scenario.name << ", seed " << options.seed
            << ", " << transport_name << ", origin " << num(options.field_origin.latitude_deg)
            << "," << num(options.field_origin.longitude_deg)
            << (args.laps_set ? ", " + num(args.laps) + " lap(s)" : std::string())
            << "; SIGUSR1 toggles the operator lockout, SIGINT/SIGTERM stop (pid " << ::getpid()
            << ")\n";
  vehicle::VehicleLoopOptions loop_options;
  loop_options.max_laps = args.laps_set ? args.laps : 0.0;
  loop_options.on_tick = TickHandler{};
  const vehicle::VehicleLoopResult loop =
      vehicle::run_virtual_vehicle(v, *transport, g_stop, loop_options);

  std::cerr << "hitch vehicle: " << vehicle::to_string(loop.reason) << " after " << num(v.time_s())
            << " s\n";
  print_progress(v);
  const control::RunSummary summary = v.summary();
  if (json) {
    nlohmann::json out = to_json(summary);
    out["vehicle"] = vehicle_report_json(v, loop, transport_name);
    *json << out.dump(2) << '\n';
    json->close();
    if (json->fail()) throw std::runtime_error("--json: writing '" + args.json_path + "' failed");
  }
  std::cout << "hitch vehicle: true tracking errors while guided (" << summary.metrics.samples
            << " samples)\n\n"
            << format_table_i({summary}, false);
  if (loop.reason == vehicle::VehicleStopReason::kTransportDown) {
    std::cerr << "hitch: error: transport " << transport_name << " went down\n";
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace hitch::app

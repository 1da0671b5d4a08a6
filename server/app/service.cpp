#include "service.hpp"

#include <spdlog/spdlog.h>

#include <mutex>
#include <optional>
#include <thread>

#include "api/api.hpp"
#include "api/api_token.hpp"
#include "api/service_metrics.hpp"
#include "dashboard_dir.hpp"
#include "hitch/control/path/figure_eight.hpp"
#include "hitch/db/store.hpp"
#include "hitch/db/store_writer.hpp"
#include "hitch/http/http_server.hpp"
#include "hitch/http/stream_hub.hpp"
#include "hitch/runtime/runtime.hpp"
#include "hitch/trajectory/import.hpp"
#include "hitch/vehicle/vehicle_loop.hpp"
#include "hitch/vehicle/virtual_vehicle.hpp"
#include "hitch/vio/socketpair_transport.hpp"
#include "hitch/vio/transport_uri.hpp"
#include "live_stream.hpp"
#include "run_recorder.hpp"
#include "telemetry_hub.hpp"
#include "telemetry_log.hpp"
#include "thread_pair_runner.hpp"

namespace hitch::app {

namespace {

/// The embedded virtual vehicle on its own thread (transport `inproc`). Its true poses are
/// published after every tick for the stream and the store (a mutex the control loop never
/// takes: the loop only sees CAN frames).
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
  }
  void start() {
    vehicle::VehicleLoopOptions loop;
    loop.on_tick = [this](vehicle::VirtualVehicle& v, double /*now_s*/) {
      std::lock_guard<std::mutex> lock(truth_mutex_);
      if (pending_path_) {
        v.relocate(std::move(pending_path_), v.options().start_s_m);
        pending_path_.reset();
        spdlog::info(
            "embedded simulation: the virtual vehicle was brought to {:.1f} m of the "
            "activated path",
            v.options().start_s_m);
      }
      const control::State& x = v.plant_state().x;
      truth_ = TruePoses{x(control::kXt), x(control::kYt), x(control::kPsiT),
                         x(control::kXi), x(control::kYi), x(control::kPsiI)};
    };
    thread_ = std::thread(
        [this, loop] { (void)vehicle::run_virtual_vehicle(*vehicle_, *transport_, stop_, loop); });
  }
  ~EmbeddedVehicle() { stop(); }
  void stop() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }
  EmbeddedVehicle(const EmbeddedVehicle&) = delete;
  EmbeddedVehicle& operator=(const EmbeddedVehicle&) = delete;

  [[nodiscard]] std::optional<TruePoses> truth() const {
    std::lock_guard<std::mutex> lock(truth_mutex_);
    return truth_;
  }
  /// Brings the vehicle to the start of `path` (VirtualVehicle::relocate at the configured
  /// start arc length), at its next tick. Any thread.
  void relocate(std::shared_ptr<const control::Path> path) {
    std::lock_guard<std::mutex> lock(truth_mutex_);
    pending_path_ = std::move(path);
  }

 private:
  std::unique_ptr<vio::CanTransport> transport_;
  std::unique_ptr<vehicle::VirtualVehicle> vehicle_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  mutable std::mutex truth_mutex_;  ///< Guards truth_ and pending_path_.
  std::optional<TruePoses> truth_;
  std::shared_ptr<const control::Path> pending_path_;
};

http::ServerOptions server_options(const ServeConfig& c) {
  http::ServerOptions o;
  const std::size_t colon = c.http_listen.rfind(':');
  o.address = c.http_listen.substr(0, colon);
  o.port = static_cast<unsigned short>(std::stoi(c.http_listen.substr(colon + 1)));
  o.threads = c.http.threads;
  o.max_body_bytes = c.http.max_body_bytes;
  o.max_connections = c.http.max_connections;
  o.allowed_origins = c.http.allowed_origins;
  o.allowed_hosts = c.http.allowed_hosts;
  o.static_dir = c.http.static_dir;
  return o;
}

/// The stored active trajectory, if any (it is followed again after a restart).
std::optional<ActiveTrajectory> stored_active(const std::filesystem::path& db_file,
                                              const trajectory::ImportOptions& import) {
  const db::Store store = db::Store::open_read_only(db_file);
  const std::optional<db::TrajectoryRecord> record = store.active_trajectory();
  if (!record) return std::nullopt;
  const auto format = trajectory::detect_format("application/json", record->canonical_json);
  const trajectory::ImportResult r = trajectory::import_trajectory(
      record->canonical_json, format.value_or(trajectory::Format::kJsonSegments), import,
      record->name);
  if (!r.ok()) {
    spdlog::error(
        "the stored active trajectory {} v{} no longer passes validation ({}): "
        "following the configured path instead",
        record->id, record->version, r.problems.empty() ? "" : r.problems[0].message);
    return std::nullopt;
  }
  return ActiveTrajectory{record->id, record->version, record->name, "store", r.trajectory->path};
}

}  // namespace

struct Service::Parts {
  ServeConfig config;
  DashboardDir dashboard;
  std::unique_ptr<vio::CanTransport> bus;
  std::unique_ptr<EmbeddedVehicle> embedded;
  std::unique_ptr<ThreadPairRunner> runner;
  std::unique_ptr<TelemetryLog> log;
  std::unique_ptr<db::StoreWriter> store;
  std::unique_ptr<RunRecorder> recorder;
  std::unique_ptr<runtime::Runtime> rt;
  std::unique_ptr<TelemetryHub> hub;
  std::unique_ptr<ServiceMetrics> metrics;
  std::unique_ptr<http::StreamHub> stream;
  std::unique_ptr<LiveStream> live;
  std::unique_ptr<Api> api;
  std::unique_ptr<http::HttpServer> server;
  OperatorToken token;
  bool started = false;
  bool stopped = false;
};

Service::Service(const ServeConfig& config_in, const ServiceOptions& options)
    : parts_(std::make_unique<Parts>()) {
  Parts& p = *parts_;
  p.config = config_in;
  ServeConfig& config = p.config;
  // "auto" becomes the folder it found, so that the run's stored configuration names it too.
  p.dashboard = resolve_dashboard_dir(config.http.static_dir, dashboard_candidates());
  config.http.static_dir = p.dashboard.path;
  std::filesystem::create_directories(config.data_dir);
  const std::filesystem::path db_file = std::filesystem::path(config.data_dir) / "hitch.db";

  // The store first: it marks the runs of a killed process aborted, and it may hold the
  // trajectory to follow.
  p.store = std::make_unique<db::StoreWriter>(db_file, db::StoreOptions{});
  for (const std::int64_t id : p.store->runs_aborted_at_open()) {
    spdlog::warn("run {} was interrupted (the service did not stop cleanly): marked aborted", id);
  }
  trajectory::ImportOptions import = trajectory::ImportOptions::for_vehicle(
      control::VehicleGeometry{}, config.runtime.controller.limits);
  import.field_origin = config.runtime.field_origin;
  ActiveTrajectory builtin;
  builtin.path = config.runtime.path
                     ? config.runtime.path
                     : std::make_shared<const control::Path>(control::make_figure_eight());
  ActiveTrajectory active = builtin;
  if (std::optional<ActiveTrajectory> stored = stored_active(db_file, import)) {
    active = *stored;
    spdlog::info("following the stored active trajectory {} v{} '{}' ({:.1f} m)", active.id,
                 active.version, active.name, active.path->length_m());
  }
  config.runtime.path = active.path;

  const vio::TransportUri uri = vio::parse_transport_uri(config.transport);
  if (uri.kind == vio::TransportKind::kInProcess) {
    auto [controller_end, vehicle_end] = vio::make_socketpair_transports();
    p.bus = std::move(controller_end);
    p.embedded = std::make_unique<EmbeddedVehicle>(config, std::move(vehicle_end));
  } else {
    p.bus = vio::open_transport(uri);
  }
  if (config.agent_threads == 2) p.runner = std::make_unique<ThreadPairRunner>();
  p.log = std::make_unique<TelemetryLog>(options.telemetry_csv);

  RunContext run_context;
  run_context.trajectory_id = active.id;
  run_context.scenario_or_transport =
      uri.kind == vio::TransportKind::kInProcess
          ? "inproc " + config.scenario + " seed " + std::to_string(config.seed)
          : config.transport;
  run_context.config_json = serve_config_json(config);
  run_context.limits = config.runtime.controller.limits;
  EmbeddedVehicle* embedded = p.embedded.get();
  TruthSource truth;
  if (embedded != nullptr) truth = [embedded] { return embedded->truth(); };
  run_context.truth = truth;
  p.recorder = std::make_unique<RunRecorder>(*p.store, run_context);

  p.rt = std::make_unique<runtime::Runtime>(config.runtime, *p.bus, p.runner.get());
  p.hub = std::make_unique<TelemetryHub>(*p.rt);
  p.metrics = std::make_unique<ServiceMetrics>();

  http::StreamHubOptions stream_options;
  stream_options.queue_capacity = config.http.stream_queue_capacity;
  stream_options.admit = [&p](const http::Request& r) { return p.api->admit_stream(r); };
  stream_options.on_connect = [&p](http::StreamClientId id, const http::Request& /*r*/) {
    p.live->client_connected();
    p.stream->send(id, "{\"type\":\"hello\",\"version\":\"" HITCH_VERSION "\",\"rate_hz\":" +
                           std::to_string(p.config.http.stream_rate_hz) +
                           ",\"status\":" + p.api->status_json() + "}");
  };
  stream_options.on_disconnect = [&p](http::StreamClientId /*id*/) {
    p.live->client_disconnected();
  };
  p.stream = std::make_unique<http::StreamHub>(stream_options);
  p.live = std::make_unique<LiveStream>(
      *p.stream, LiveStreamOptions{config.http.stream_rate_hz, config.runtime.loop.period_s}, truth,
      p.recorder.get());
  p.hub->add_observer(p.log.get());
  p.hub->add_observer(p.recorder.get());
  p.hub->add_observer(p.metrics.get());
  p.hub->add_observer(p.live.get());

  p.token = resolve_operator_token(config.http.token, api_token_file(config));

  ApiSettings settings;
  settings.version = HITCH_VERSION;
  settings.operator_token = p.token.value;
  settings.read_token = config.http.read_token;
  settings.open_reads = config.http.open_reads;
  settings.stream_rate_hz = config.http.stream_rate_hz;
  settings.import_options = import;
  settings.store_file = db_file;
  ApiServices services{
      p.rt.get(),     p.hub.get(), p.store.get(), p.recorder.get(), p.metrics.get(),
      p.stream.get(), {}};
  if (embedded != nullptr && config.place_on_activated_path) {
    services.on_path_followed = [embedded](const std::shared_ptr<const control::Path>& path) {
      embedded->relocate(path);
    };
  }
  p.api = std::make_unique<Api>(settings, services, active, builtin);
  Api* api = p.api.get();
  p.server = std::make_unique<http::HttpServer>(
      server_options(config), [api](const http::Request& r) { return api->handle(r); },
      p.stream.get());
  p.api->set_server(p.server.get());
}

Service::~Service() { stop(); }

void Service::start() {
  Parts& p = *parts_;
  if (p.started) return;
  // Bind first: an address in use fails before any frame is sent to the vehicle. A request
  // arriving in the instant before the runtime runs is refused ("stopped"), nothing more.
  p.server->start();
  p.started = true;
  if (p.embedded) p.embedded->start();
  p.rt->start();
  p.hub->start();
}

void Service::stop() {
  Parts& p = *parts_;
  if (!p.started || p.stopped) return;
  p.stopped = true;
  p.server->stop();
  p.rt->stop();
  p.hub->stop();  // drains the last records (the stop event ends the run)
  if (p.embedded) p.embedded->stop();
  p.store->close();
}

unsigned short Service::http_port() const noexcept { return parts_->server->bound_port(); }
const std::string& Service::token_origin() const noexcept { return parts_->token.origin; }
const DashboardDir& Service::dashboard() const noexcept { return parts_->dashboard; }
bool Service::token_generated() const noexcept { return parts_->token.generated; }
runtime::Runtime& Service::runtime() noexcept { return *parts_->rt; }
Api& Service::api() noexcept { return *parts_->api; }
db::StoreWriter& Service::store() noexcept { return *parts_->store; }

void Service::log_final() {
  Parts& p = *parts_;
  const db::WriterStats ws = p.store->stats();
  spdlog::info("run store: {} samples and {} events written, {} dropped, {} batches",
               ws.samples_written, ws.events_written, ws.dropped(), ws.batches);
  const http::ServerStats hs = p.server->stats();
  spdlog::info("HTTP: {} connections, {} requests ({} 4xx, {} 5xx); stream: {} sent, {} dropped",
               hs.connections_accepted, hs.requests, hs.responses_4xx, hs.responses_5xx,
               p.stream->stats().sent, p.stream->stats().dropped);
  p.log->finish(p.rt->counters());
}

}  // namespace hitch::app

#pragma once
/// \file
/// `hitch serve` as an object: the wiring of every component (docs/api.md, docs/safety.md).
///
///   vehicle transport (CAN, UDP, or the embedded virtual vehicle over a socketpair)
///     <-> runtime::Runtime (control loop + watchdog threads)
///     --bounded queues--> TelemetryHub thread -> TelemetryLog, RunRecorder (-> StoreWriter
///         thread -> SQLite), ServiceMetrics, LiveStream (-> StreamHub -> WebSocket clients)
///   http::HttpServer threads -> Api (requests to the runtime's mailbox, reads of the store)
///
/// Built in one call, started and stopped explicitly, so that tests run the whole service in
/// process on port 0 with a temporary data folder, exactly as the executable does.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "serve_config.hpp"

namespace hitch::runtime {
class Runtime;
}
namespace hitch::db {
class StoreWriter;
}

namespace hitch::app {

class Api;
struct DashboardDir;

struct ServiceOptions {
  std::string telemetry_csv;  ///< One CSV row per sample ("": none).
};

class Service {
 public:
  /// Builds everything (nothing runs yet). Throws: std::system_error (transport), StoreError
  /// (store), std::runtime_error (token file), std::invalid_argument (configuration).
  explicit Service(const ServeConfig& config, const ServiceOptions& options = {});
  ~Service();  ///< stop()
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  /// Binds the HTTP server, then starts the vehicle link, the runtime and the telemetry hub.
  /// std::system_error when the address cannot be bound: then nothing has started.
  void start();
  /// Stops in the safe order: HTTP (no new requests), runtime (last frames sent, actuators
  /// holding), hub (drains: the last run ends), vehicle, store (durable). Idempotent.
  void stop();

  [[nodiscard]] unsigned short http_port() const noexcept;
  /// Where the operator token comes from: "configuration" or the token file's path.
  [[nodiscard]] const std::string& token_origin() const noexcept;
  [[nodiscard]] bool token_generated() const noexcept;
  /// The dashboard folder served at / (http.static_dir resolved, dashboard_dir.hpp).
  [[nodiscard]] const DashboardDir& dashboard() const noexcept;
  [[nodiscard]] runtime::Runtime& runtime() noexcept;
  [[nodiscard]] Api& api() noexcept;
  /// The run store's writer (tests: its stats, or a quota to simulate a full disk).
  [[nodiscard]] db::StoreWriter& store() noexcept;
  /// Writes the final statistics to the log (after stop()).
  void log_final();

 private:
  struct Parts;
  std::unique_ptr<Parts> parts_;
};

}  // namespace hitch::app

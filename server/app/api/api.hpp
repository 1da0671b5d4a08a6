#pragma once
/// \file
/// The service's HTTP API (docs/api.md): one handler, a pure function of the request and of the
/// service state it reads, for hitch::http::HttpServer. It lives in the wiring layer because it
/// is the one place that speaks to the runtime, the store, the trajectory importer and the
/// stream at once; each of them only sees plain values.
///
/// Thread-safety: handle() may run on several HTTP threads at once. The runtime is reached only
/// through its request mailbox and its atomics; the store through this API's own SQLite
/// connection (WAL: reads never wait for the writer thread), guarded by a mutex.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hitch/http/http_server.hpp"
#include "hitch/http/message.hpp"
#include "hitch/http/stream_hub.hpp"
#include "hitch/runtime/runtime.hpp"
#include "hitch/trajectory/import_options.hpp"

namespace hitch::db {
class StoreWriter;
}

namespace hitch::app {

class TelemetryHub;
class RunRecorder;
class ServiceMetrics;

/// Settings of the API, fixed at start.
struct ApiSettings {
  std::string version;
  std::string operator_token;  ///< Required on every route that changes anything; non-empty.
  std::string read_token;      ///< Optional read-only token (empty: none).
  bool open_reads = false;     ///< Read routes open to every address, not just loopback.
  double stream_rate_hz = 10.0;
  std::size_t max_control_body_bytes = 4096;  ///< Bodies of mode/engage/... routes.
  trajectory::ImportOptions import_options;
  std::filesystem::path store_file;  ///< The SQLite file (the API opens its own connection).
};

/// The trajectory the runtime follows.
struct ActiveTrajectory {
  std::string id = "figure-8";  ///< TrajectoryRecord::id, or the built-in path's name.
  int version = 0;              ///< 0 for the built-in path.
  std::string name = "figure-8";
  std::string source = "builtin";  ///< "builtin" or "store".
  std::shared_ptr<const control::Path> path;
};

/// What the routes act on. Everything must outlive the Api.
struct ApiServices {
  runtime::Runtime* runtime = nullptr;
  TelemetryHub* telemetry = nullptr;
  db::StoreWriter* writer = nullptr;
  RunRecorder* recorder = nullptr;
  ServiceMetrics* metrics = nullptr;
  const http::StreamHub* stream = nullptr;
  /// Called on the request's thread after the runtime took a newly activated path (may be
  /// empty). The embedded simulation uses it to bring its virtual vehicle to the path's start,
  /// as a driver would before engaging; a real vehicle is driven there by its operator.
  std::function<void(const std::shared_ptr<const control::Path>&)> on_path_followed;
};

/// One route of the table (for the OpenAPI coverage test and the docs).
struct RouteInfo {
  std::string_view method;
  std::string_view path;        ///< With "{id}" for a path parameter.
  bool needs_operator = false;  ///< POST routes: the operator token, always.
};
/// Every route the handler serves. The WebSocket upgrade on /api/v1/stream is handed to the
/// stream hub by the HTTP server before the handler; a GET there without it is answered 426.
[[nodiscard]] std::vector<RouteInfo> api_routes();

class Api {
 public:
  /// Opens the API's store connection (StoreError when it cannot). `active` is what the runtime
  /// follows now, `builtin` the configured path (activating its id returns to it).
  /// std::invalid_argument for a missing service or path, or an empty operator token.
  Api(ApiSettings settings, ApiServices services, ActiveTrajectory active,
      ActiveTrajectory builtin);
  ~Api();
  Api(const Api&) = delete;
  Api& operator=(const Api&) = delete;

  /// The routes of docs/api.md. Never throws (an unexpected exception is answered 500).
  http::Response handle(const http::Request& request);
  /// The access rule of the read routes applied to a WebSocket upgrade (StreamHubOptions::admit):
  /// nullopt to accept, else the 401 to refuse with. The token may come as `access_token`.
  std::optional<http::Response> admit_stream(const http::Request& request) const;
  /// GET /api/v1/status as a JSON text (also the stream's hello).
  [[nodiscard]] std::string status_json() const;
  /// The HTTP server, for its counters in /metrics (set once it exists).
  void set_server(const http::HttpServer* server);
  [[nodiscard]] ActiveTrajectory active_trajectory() const;

  struct State;  ///< Opaque (api_state.hpp): the routes are free functions on it.

 private:
  std::unique_ptr<State> state_;
};

}  // namespace hitch::app

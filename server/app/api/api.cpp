// The API's routing and access rules (docs/api.md, "Authentication"), and its status route.
#include "api/api.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "api/api_state.hpp"
#include "api/service_metrics.hpp"
#include "hitch/db/store_writer.hpp"
#include "path_figures.hpp"
#include "run_recorder.hpp"
#include "telemetry_hub.hpp"

namespace hitch::app {

namespace {

enum class Access : std::uint8_t { kRead, kOperate };

using RouteFn = http::Response (*)(Api::State&, const http::Request&, const api::PathParams&);

struct Route {
  std::string_view method;
  std::string_view pattern;  ///< Segments; "{id}" matches any one segment.
  Access access;
  RouteFn fn;
};

// The route table: every route of docs/api.md and openapi.json (a test holds them equal). The
// WebSocket upgrades on /api/v1/stream go to the stream hub before this handler; a plain GET
// there reaches it and is told to upgrade.
constexpr std::array kRoutes = {
    Route{"GET", "/api/v1/status", Access::kRead, api::get_status},
    Route{"POST", "/api/v1/mode", Access::kOperate, api::post_mode},
    Route{"POST", "/api/v1/engage", Access::kOperate, api::post_engage},
    Route{"POST", "/api/v1/disengage", Access::kOperate, api::post_disengage},
    Route{"GET", "/api/v1/trajectories", Access::kRead, api::get_trajectories},
    Route{"POST", "/api/v1/trajectories", Access::kOperate, api::post_trajectory},
    Route{"GET", "/api/v1/trajectories/active", Access::kRead, api::get_active_trajectory},
    Route{"GET", "/api/v1/trajectories/{id}", Access::kRead, api::get_trajectory},
    Route{"POST", "/api/v1/trajectories/{id}/activate", Access::kOperate, api::post_activate},
    Route{"GET", "/api/v1/runs", Access::kRead, api::get_runs},
    Route{"POST", "/api/v1/runs/start", Access::kOperate, api::post_run_start},
    Route{"POST", "/api/v1/runs/stop", Access::kOperate, api::post_run_stop},
    Route{"GET", "/api/v1/runs/{id}", Access::kRead, api::get_run},
    Route{"GET", "/api/v1/runs/{id}/samples", Access::kRead, api::get_run_samples},
    Route{"GET", "/api/v1/runs/{id}/summary", Access::kRead, api::get_run_summary},
    Route{"GET", "/api/v1/runs/{id}/events", Access::kRead, api::get_run_events},
    Route{"GET", "/api/v1/stream", Access::kRead, api::get_stream_without_upgrade},
    Route{"GET", "/api/v1/openapi.json", Access::kRead, api::get_openapi},
    Route{"GET", "/metrics", Access::kRead, api::get_metrics},
};

std::vector<std::string_view> split_path(std::string_view path) {
  std::vector<std::string_view> parts;
  std::size_t start = 1;
  while (start <= path.size()) {
    const std::size_t slash = path.find('/', start);
    const std::size_t end = slash == std::string_view::npos ? path.size() : slash;
    parts.push_back(path.substr(start, end - start));
    if (slash == std::string_view::npos) break;
    start = slash + 1;
  }
  return parts;
}

bool matches(std::string_view pattern, const std::vector<std::string_view>& parts,
             api::PathParams& params) {
  const std::vector<std::string_view> want = split_path(pattern);
  if (want.size() != parts.size()) return false;
  params.clear();
  for (std::size_t i = 0; i < want.size(); ++i) {
    if (want[i] == "{id}") {
      if (parts[i].empty()) return false;
      params.emplace_back(parts[i]);
    } else if (want[i] != parts[i]) {
      return false;
    }
  }
  return true;
}

/// Compares without an early exit, so that the time taken does not reveal a token's prefix.
bool same_secret(std::string_view a, std::string_view b) {
  if (a.size() != b.size() || a.empty()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  }
  return diff == 0;
}

/// The bearer token of the request: the Authorization header, else (for WebSocket upgrades,
/// which browsers cannot give headers) the access_token query parameter.
std::optional<std::string> presented_token(const http::Request& request, bool allow_query) {
  if (const auto auth = request.header("authorization")) {
    std::string_view v = *auth;
    if (v.size() > 7) {
      std::string scheme(v.substr(0, 7));
      std::transform(scheme.begin(), scheme.end(), scheme.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (scheme == "bearer ") {
        v.remove_prefix(7);
        while (!v.empty() && v.front() == ' ') v.remove_prefix(1);
        while (!v.empty() && v.back() == ' ') v.remove_suffix(1);
        return std::string(v);
      }
    }
    return std::string();  // a header that is not a bearer token: a wrong token
  }
  if (allow_query) {
    const auto it = request.query.find("access_token");
    if (it != request.query.end()) return it->second;
  }
  return std::nullopt;
}

http::Response unauthorized(std::string_view message) {
  http::Response r = http::json_error(401, "unauthorized", message);
  r.headers.emplace_back("WWW-Authenticate", "Bearer realm=\"hitch\"");
  return r;
}

std::optional<http::Response> check_access(const Api::State& s, const http::Request& request,
                                           Access access, bool allow_query_token) {
  const std::optional<std::string> token = presented_token(request, allow_query_token);
  const bool is_operator = token && same_secret(*token, s.settings.operator_token);
  const bool is_reader = token && same_secret(*token, s.settings.read_token);
  if (access == Access::kOperate) {
    if (is_operator) return std::nullopt;
    if (is_reader) {
      return http::json_error(403, "forbidden",
                              "the read-only token cannot change anything; this route needs the "
                              "operator token");
    }
    return unauthorized(token ? "wrong token"
                              : "this route needs the operator token "
                                "(Authorization: Bearer <token>)");
  }
  if (s.settings.open_reads || request.loopback || is_operator || is_reader) return std::nullopt;
  return unauthorized(token ? "wrong token"
                            : "reads from the network need a token (Authorization: Bearer "
                              "<token>); only loopback clients read without one");
}

}  // namespace

std::vector<RouteInfo> api_routes() {
  std::vector<RouteInfo> routes;
  for (const Route& r : kRoutes) {
    routes.push_back({r.method, r.pattern, r.access == Access::kOperate});
  }
  return routes;
}

Api::Api(ApiSettings settings, ApiServices services, ActiveTrajectory active,
         ActiveTrajectory builtin) {
  if (settings.operator_token.empty()) {
    throw std::invalid_argument("Api: the operator token is empty");
  }
  if (services.runtime == nullptr || services.telemetry == nullptr || services.writer == nullptr ||
      services.recorder == nullptr || services.metrics == nullptr || services.stream == nullptr) {
    throw std::invalid_argument("Api: a service is missing");
  }
  if (!active.path || !builtin.path) throw std::invalid_argument("Api: a path is missing");
  settings.import_options.validate();
  state_ =
      std::make_unique<State>(std::move(settings), services, std::move(active), std::move(builtin));
}

Api::~Api() = default;

void Api::set_server(const http::HttpServer* server) { state_->server.store(server); }

ActiveTrajectory Api::active_trajectory() const {
  std::lock_guard<std::mutex> lock(state_->active_mutex);
  return state_->active;
}

std::string Api::status_json() const {
  return api::status_body(*state_).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::optional<http::Response> Api::admit_stream(const http::Request& request) const {
  return check_access(*state_, request, Access::kRead, true);
}

http::Response Api::handle(const http::Request& request) {
  try {
    const std::vector<std::string_view> parts = split_path(request.path);
    api::PathParams params;
    std::string allow;
    // HEAD is GET without the body (the server drops it and keeps Content-Length).
    std::string_view method = request.method;
    if (method == "HEAD") method = "GET";
    for (const Route& route : kRoutes) {
      if (!matches(route.pattern, parts, params)) continue;
      if (route.method != method) {
        if (allow.find(route.method) == std::string::npos) {
          if (!allow.empty()) allow += ", ";
          allow += route.method;
        }
        continue;
      }
      if (auto refusal = check_access(*state_, request, route.access, false)) return *refusal;
      return route.fn(*state_, request, params);
    }
    if (!allow.empty()) {
      http::Response r = http::json_error(
          405, "method_not_allowed",
          request.method + " is not allowed on " + request.path + " (allowed: " + allow + ")");
      r.headers.emplace_back("Allow", allow);
      return r;
    }
    return http::json_error(404, "not_found", "no route " + request.path);
  } catch (const std::exception& e) {
    return http::json_error(500, "internal_error", e.what());
  }
}

namespace api {

extern const std::string_view kOpenApiJson;  // openapi_document.cpp, generated from openapi.json

http::Response get_stream_without_upgrade(State& /*s*/, const http::Request& /*r*/,
                                          const PathParams& /*p*/) {
  http::Response r = http::json_error(426, "upgrade_required",
                                      "/api/v1/stream is a WebSocket: send Upgrade: websocket");
  r.headers.emplace_back("Upgrade", "websocket");
  return r;
}

http::Response get_openapi(State& /*s*/, const http::Request& /*r*/, const PathParams& /*p*/) {
  http::Response r;
  r.body = std::string(kOpenApiJson);
  return r;
}

nlohmann::json status_body(const State& s) {
  const runtime::Runtime& rt = *s.services.runtime;
  const runtime::RuntimeCounters counters = rt.counters();
  const std::optional<runtime::SampleTelemetry> latest = s.services.telemetry->latest();
  const db::WriterStats store = s.services.writer->stats();
  nlohmann::json j;
  j["version"] = s.settings.version;
  j["uptime_s"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - s.started).count();
  j["time_unix_ms"] = std::chrono::duration_cast<std::chrono::milliseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
  j["mode"] = runtime::to_string(rt.mode());
  j["engaged"] = rt.state() == runtime::SupervisorState::kEngaged;
  const std::uint32_t faults = latest ? latest->faults : 0;
  j["supervisor"] = {{"state", runtime::to_string(rt.state())},
                     {"faults", fault_array(faults)},
                     {"trip_faults", fault_array(latest ? latest->trip_faults : 0)},
                     {"steering", latest ? latest->steering : false},
                     {"off_path", latest ? path_figures_json(latest->off_path) : nullptr},
                     {"path_complete", latest ? latest->path_complete : false}};
  nlohmann::json all_faults = fault_array(faults);
  if (store.degraded) all_faults.push_back("storage_degraded");
  j["faults"] = all_faults;

  nlohmann::json link = {{"transport", rt.transport_name()}, {"running", rt.running()}};
  if (latest) {
    link["tractor_gnss_age_s"] = finite_or_null(latest->tractor_gnss_age_s);
    link["trailer_gnss_age_s"] = finite_or_null(latest->trailer_gnss_age_s);
    link["tractor_steer_age_s"] = finite_or_null(latest->tractor_steer_age_s);
    link["trailer_feedback_age_s"] = finite_or_null(latest->trailer_feedback_age_s);
    link["gnss_to_command_s"] = finite_or_null(latest->gnss_to_command_s);
    const runtime::LinkCounters& c = latest->link;
    link["frames"] = {{"received", c.received},           {"accepted", c.accepted},
                      {"decode_errors", c.decode_errors}, {"e2e_checksum", c.e2e_checksum},
                      {"e2e_repeated", c.e2e_repeated},   {"e2e_stale", c.e2e_stale},
                      {"e2e_lost", c.e2e_lost},           {"ignored", c.ignored}};
  } else {
    for (const char* k : {"tractor_gnss_age_s", "trailer_gnss_age_s", "tractor_steer_age_s",
                          "trailer_feedback_age_s", "gnss_to_command_s", "frames"}) {
      link[k] = nullptr;
    }
  }
  j["link"] = link;

  {
    std::lock_guard<std::mutex> lock(s.active_mutex);
    j["trajectory"] = {{"id", s.active.id},
                       {"version", s.active.version},
                       {"name", s.active.name},
                       {"length_m", s.active.path ? s.active.path->length_m() : 0.0},
                       {"closed", s.active.path ? s.active.path->closed() : false},
                       {"source", s.active.source}};
  }
  if (latest) {
    j["estimator"] = {
        {"mu", finite_or_null(latest->slip.mu)},
        {"kappa", finite_or_null(latest->slip.kappa)},
        {"eta", finite_or_null(latest->slip.eta)},
        {"status", control::to_string(latest->estimator_status)},
        {"new_fix", {{"tractor", latest->new_tractor_fix}, {"trailer", latest->new_trailer_fix}}}};
  } else {
    j["estimator"] = nullptr;
  }
  j["progress"] = latest ? progress_json(latest->path_progress) : nlohmann::json(nullptr);
  const std::int64_t run_id = s.services.recorder->current_run();
  j["run"] = run_id == 0 ? nlohmann::json(nullptr) : nlohmann::json{{"id", run_id}};
  j["loop"] = {{"period_s", rt.options().loop.period_s},
               {"samples", counters.samples},
               {"overruns", counters.overruns},
               {"telemetry_dropped", counters.telemetry_dropped},
               {"events_dropped", counters.events_dropped},
               {"watchdog_trips", counters.watchdog_trips},
               {"max_lateness_s", counters.max_lateness_s},
               {"scheduling", rt.scheduling()}};
  j["storage"] = {{"degraded", store.degraded},
                  {"queued", store.queued},
                  {"samples_written", store.samples_written},
                  {"events_written", store.events_written},
                  {"dropped", store.dropped()},
                  {"last_error", store.last_error}};
  j["stream"] = {{"clients", s.services.stream->stats().clients},
                 {"rate_hz", s.settings.stream_rate_hz}};
  return j;
}

http::Response get_status(State& s, const http::Request& /*r*/, const PathParams& /*p*/) {
  return json_response(200, status_body(s));
}

http::Response get_metrics(State& s, const http::Request& /*r*/, const PathParams& /*p*/) {
  MetricsInputs in;
  in.version = s.settings.version;
  in.uptime_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - s.started).count();
  in.runtime = s.services.runtime->counters();
  in.store = s.services.writer->stats();
  if (const http::HttpServer* server = s.server.load()) in.http = server->stats();
  in.stream = s.services.stream->stats();
  http::Response r;
  r.body = s.services.metrics->render(in);
  r.content_type = "text/plain; version=0.0.4; charset=utf-8";
  return r;
}

}  // namespace api
}  // namespace hitch::app

#pragma once
/// \file
/// Inside the API: its state and the route functions (one file per resource). Not part of the
/// API's interface (api.hpp).

#include <chrono>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "api/api.hpp"
#include "hitch/db/store.hpp"
#include "json_values.hpp"

namespace hitch::app {

struct Api::State {
  ApiSettings settings;
  ApiServices services;
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
  std::atomic<const http::HttpServer*> server{nullptr};

  mutable std::mutex store_mutex;  ///< Guards `store` (one connection, one thread at a time).
  mutable db::Store store;

  mutable std::mutex active_mutex;  ///< Guards `active`.
  ActiveTrajectory active;
  const ActiveTrajectory builtin;  ///< The configured path (its id activates it again).

  State(ApiSettings s, ApiServices v, ActiveTrajectory a, ActiveTrajectory b)
      : settings(std::move(s)),
        services(v),
        store(db::Store::open(settings.store_file)),
        active(std::move(a)),
        builtin(std::move(b)) {}
};

namespace api {

/// The path parameters of a matched route ("{id}" segments, in order).
using PathParams = std::vector<std::string>;
using State = Api::State;

// ---- Route functions (api_*.cpp).
http::Response get_status(State& s, const http::Request& r, const PathParams& p);
http::Response post_mode(State& s, const http::Request& r, const PathParams& p);
http::Response post_engage(State& s, const http::Request& r, const PathParams& p);
http::Response post_disengage(State& s, const http::Request& r, const PathParams& p);
http::Response post_run_start(State& s, const http::Request& r, const PathParams& p);
http::Response post_run_stop(State& s, const http::Request& r, const PathParams& p);
http::Response post_trajectory(State& s, const http::Request& r, const PathParams& p);
http::Response get_trajectories(State& s, const http::Request& r, const PathParams& p);
http::Response get_trajectory(State& s, const http::Request& r, const PathParams& p);
http::Response get_active_trajectory(State& s, const http::Request& r, const PathParams& p);
http::Response post_activate(State& s, const http::Request& r, const PathParams& p);
http::Response get_runs(State& s, const http::Request& r, const PathParams& p);
http::Response get_run(State& s, const http::Request& r, const PathParams& p);
http::Response get_run_samples(State& s, const http::Request& r, const PathParams& p);
http::Response get_run_summary(State& s, const http::Request& r, const PathParams& p);
http::Response get_run_events(State& s, const http::Request& r, const PathParams& p);
http::Response get_metrics(State& s, const http::Request& r, const PathParams& p);
http::Response get_openapi(State& s, const http::Request& r, const PathParams& p);
http::Response get_stream_without_upgrade(State& s, const http::Request& r, const PathParams& p);

nlohmann::json status_body(const State& s);

// ---- Helpers shared by the routes (api_common.cpp).
/// A JSON response (dumped; invalid UTF-8 replaced).
http::Response json_response(int status, const nlohmann::json& body);
/// 409 `refused` with the refusal and the fault names; with `acquisition` (not_on_path) or
/// `path` (path_complete), the figures of where the vehicle is.
http::Response refused(const runtime::RequestResult& result, std::string_view what);
/// {"accepted": true, "mode", "state"}.
nlohmann::json answer_body(const runtime::RequestResult& result);
/// The media type of the request without parameters, lower-cased ("" when absent).
std::string media_type(const http::Request& request);
/// A control route's JSON body: empty -> {}; else application/json (415), at most max_bytes
/// (413), nesting <= 8 (400), an object (400), finite numbers (400). The error is the response.
std::variant<nlohmann::json, http::Response> parse_control_body(const http::Request& request,
                                                                std::size_t max_bytes);
/// 400 unknown_field when `body` has a member not in `allowed`.
std::optional<http::Response> reject_unknown_fields(
    const nlohmann::json& body, std::initializer_list<std::string_view> allowed);
/// Query parameters: nullopt when absent; the error response when malformed or out of range.
std::variant<std::optional<std::int64_t>, http::Response> query_int(const http::Request& request,
                                                                    std::string_view name,
                                                                    std::int64_t min,
                                                                    std::int64_t max);
std::variant<std::optional<double>, http::Response> query_double(const http::Request& request,
                                                                 std::string_view name);
std::variant<std::optional<bool>, http::Response> query_bool(const http::Request& request,
                                                             std::string_view name);
/// Unix milliseconds, or an RFC 3339 UTC time ("2026-12-13T08:00:00Z", fraction and offset
/// allowed).
std::variant<std::optional<std::int64_t>, http::Response> query_time_ms(
    const http::Request& request, std::string_view name);
/// The store call under the API's connection; StoreError -> 503 store_unavailable (or 404 for
/// kNotFound), invalid_argument -> 400.
template <class F>
auto with_store(const State& s, F&& f) -> std::variant<decltype(f(s.store)), http::Response>;
http::Response store_error_response(const std::exception& e, bool not_found);

template <class F>
auto with_store(const State& s, F&& f) -> std::variant<decltype(f(s.store)), http::Response> {
  std::lock_guard<std::mutex> lock(s.store_mutex);
  try {
    return f(s.store);
  } catch (const db::StoreError& e) {
    return store_error_response(e, e.kind() == db::StoreErrorKind::kNotFound);
  } catch (const std::invalid_argument& e) {
    return store_error_response(e, false);
  }
}

}  // namespace api
}  // namespace hitch::app

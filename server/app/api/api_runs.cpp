// Run history (docs/api.md, "Runs"): the list, one run, its samples (JSON or CSV), its summary
// and its events, read through the API's own connection to the store.
#include <charconv>
#include <cmath>

#include "api/api_state.hpp"
#include "api/sample_columns.hpp"
#include "summary_json.hpp"

namespace hitch::app::api {

namespace {

nlohmann::json run_json(const db::RunInfo& run, bool with_config) {
  nlohmann::json j = {{"id", run.id},
                      {"controller", run.start.controller},
                      {"trajectory_id", run.start.trajectory_id},
                      {"scenario_or_transport", run.start.scenario_or_transport},
                      {"state", db::to_string(run.state)},
                      {"started_unix_ms", run.start.started_unix_ms},
                      {"sample_count", run.sample_count}};
  j["duration_s"] = run.last_sample_t_s ? nlohmann::json(*run.last_sample_t_s) : nullptr;
  if (run.end) {
    j["ended_unix_ms"] = run.end->ended_unix_ms;
    j["outcome"] = db::to_string(run.end->outcome);
    j["reason"] = run.end->reason;
  } else {
    j["ended_unix_ms"] = nullptr;
    j["outcome"] = nullptr;
    j["reason"] = nullptr;
  }
  if (with_config) {
    j["config"] = nlohmann::json::parse(run.start.config_json, nullptr, false);
    if (j["config"].is_discarded()) j["config"] = nullptr;
  }
  return j;
}

std::variant<std::int64_t, http::Response> run_id(const std::string& text) {
  std::int64_t id = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), id);
  if (ec != std::errc{} || end != text.data() + text.size() || id < 1) {
    return http::json_error(404, "not_found",
                            "no run '" + text.substr(0, 40) + "' (run ids are positive integers)");
  }
  return id;
}

/// The run, or 404.
std::variant<db::RunInfo, http::Response> find_run(State& s, const std::string& text) {
  auto id = run_id(text);
  if (auto* error = std::get_if<http::Response>(&id)) return *error;
  auto found = with_store(s, [&](db::Store& store) { return store.get_run(std::get<0>(id)); });
  if (auto* error = std::get_if<http::Response>(&found)) return *error;
  if (!std::get<0>(found)) return http::json_error(404, "not_found", "no run " + text);
  return *std::get<0>(found);
}

template <class T>
bool take(std::variant<T, http::Response>& v, T& out, http::Response& error) {
  if (auto* e = std::get_if<http::Response>(&v)) {
    error = *e;
    return false;
  }
  out = std::get<T>(v);
  return true;
}

}  // namespace

http::Response get_runs(State& s, const http::Request& r, const PathParams& /*p*/) {
  db::RunFilter filter;
  http::Response error;
  std::optional<std::int64_t> from, to, limit, offset;
  auto v_from = query_time_ms(r, "from");
  auto v_to = query_time_ms(r, "to");
  auto v_limit = query_int(r, "limit", 1, db::kMaxRunPageSize);
  auto v_offset = query_int(r, "offset", 0, std::int64_t{1} << 40);
  if (!take(v_from, from, error) || !take(v_to, to, error) || !take(v_limit, limit, error) ||
      !take(v_offset, offset, error)) {
    return error;
  }
  filter.from_unix_ms = from;
  filter.to_unix_ms = to;
  filter.limit = static_cast<int>(limit.value_or(100));
  filter.offset = offset.value_or(0);
  if (const auto it = r.query.find("controller"); it != r.query.end()) {
    if (!runtime::parse_mode(it->second) || it->second == "off") {
      return http::json_error(400, "bad_parameter",
                              "query parameter 'controller' must be centralized, decentralized "
                              "or distributed (got '" +
                                  it->second.substr(0, 40) + "')");
    }
    filter.controller = it->second;
  }
  if (const auto it = r.query.find("trajectory"); it != r.query.end()) {
    filter.trajectory_id = it->second;
  }
  auto page = with_store(s, [&](db::Store& store) { return store.list_runs(filter); });
  if (auto* e = std::get_if<http::Response>(&page)) return *e;
  const db::RunPage& runs = std::get<0>(page);
  nlohmann::json list = nlohmann::json::array();
  for (const db::RunInfo& run : runs.runs) list.push_back(run_json(run, false));
  return json_response(200, {{"runs", list},
                             {"total", runs.total},
                             {"next_offset", runs.next_offset ? nlohmann::json(*runs.next_offset)
                                                              : nlohmann::json(nullptr)}});
}

http::Response get_run(State& s, const http::Request& /*r*/, const PathParams& p) {
  auto run = find_run(s, p[0]);
  if (auto* e = std::get_if<http::Response>(&run)) return *e;
  return json_response(200, run_json(std::get<db::RunInfo>(run), true));
}

http::Response get_run_samples(State& s, const http::Request& r, const PathParams& p) {
  auto run = find_run(s, p[0]);
  if (auto* e = std::get_if<http::Response>(&run)) return *e;
  const std::int64_t id = std::get<db::RunInfo>(run).id;
  http::Response error;
  std::optional<double> from_s, to_s;
  std::optional<std::int64_t> every, limit;
  auto v_from = query_double(r, "from_s");
  auto v_to = query_double(r, "to_s");
  auto v_every = query_int(r, "every", 1, 1'000'000);
  auto v_limit = query_int(r, "limit", 1, kMaxSampleRows);
  if (!take(v_from, from_s, error) || !take(v_to, to_s, error) || !take(v_every, every, error) ||
      !take(v_limit, limit, error)) {
    return error;
  }
  bool csv = false;
  if (const auto it = r.query.find("format"); it != r.query.end()) {
    if (it->second != "json" && it->second != "csv") {
      return http::json_error(
          400, "bad_parameter",
          "query parameter 'format' must be json or csv (got '" + it->second.substr(0, 40) + "')");
    }
    csv = it->second == "csv";
  } else if (const auto accept = r.header("accept")) {
    csv = accept->find("text/csv") != std::string_view::npos;
  }
  auto rows = with_store(s, [&](db::Store& store) {
    return store.samples(id, from_s.value_or(-1e300), to_s.value_or(1e300), every.value_or(1),
                         limit.value_or(kMaxSampleRows));
  });
  if (auto* e = std::get_if<http::Response>(&rows)) return *e;
  http::Response response;
  if (csv) {
    response.body = samples_csv(std::get<0>(rows));
    response.content_type = "text/csv; charset=utf-8";
    response.headers.emplace_back("Content-Disposition",
                                  "attachment; filename=\"run-" + std::to_string(id) + ".csv\"");
  } else {
    response.body = samples_json(id, std::get<0>(rows));
  }
  return response;
}

http::Response get_run_summary(State& s, const http::Request& /*r*/, const PathParams& p) {
  auto found = find_run(s, p[0]);
  if (auto* e = std::get_if<http::Response>(&found)) return *e;
  const db::RunInfo& run = std::get<db::RunInfo>(found);
  http::Response response;
  if (run.end && run.end->summary_json.size() > 2) {
    response.body = run.end->summary_json;  // written by the recorder at the end of the run
    response.headers.emplace_back("X-Hitch-Summary", "stored");
    return response;
  }
  // Running, or aborted by a crash: compute it from what was committed.
  auto rows = with_store(s, [&](db::Store& store) { return store.samples(run.id, -1e300, 1e300); });
  if (auto* e = std::get_if<http::Response>(&rows)) return *e;
  const control::RunSummary summary =
      summary_of_rows(std::get<0>(rows), run.start.controller, run.start.scenario_or_transport,
                      s.services.runtime->options().controller.limits);
  response.body = to_json(summary).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  response.headers.emplace_back("X-Hitch-Summary", "computed-from-samples");
  return response;
}

http::Response get_run_events(State& s, const http::Request& r, const PathParams& p) {
  auto found = find_run(s, p[0]);
  if (auto* e = std::get_if<http::Response>(&found)) return *e;
  http::Response error;
  std::optional<std::int64_t> limit;
  auto v_limit = query_int(r, "limit", 1, 100'000);
  if (!take(v_limit, limit, error)) return error;
  const std::int64_t id = std::get<db::RunInfo>(found).id;
  auto rows =
      with_store(s, [&](db::Store& store) { return store.events(id, limit.value_or(10'000)); });
  if (auto* e = std::get_if<http::Response>(&rows)) return *e;
  nlohmann::json events = nlohmann::json::array();
  for (const db::EventRow& e : std::get<0>(rows)) {
    nlohmann::json detail = nlohmann::json::parse(e.detail_json, nullptr, false);
    events.push_back({{"wall_unix_ms", e.wall_unix_ns / 1'000'000},
                      {"sample_index", e.sample_index},
                      {"kind", e.kind},
                      {"detail", detail.is_discarded() ? nlohmann::json(nullptr) : detail}});
  }
  return json_response(200, {{"run_id", id}, {"events", events}});
}

}  // namespace hitch::app::api

// Trajectory upload, listing and activation (docs/api.md, "Trajectories"). An upload is
// validated by hitch::trajectory before anything is stored; activation hands the path to the
// runtime (refused while engaged) and then remembers it in the store.
#include <spdlog/spdlog.h>

#include <functional>

#include "api/api_state.hpp"
#include "hitch/db/sha256.hpp"
#include "hitch/trajectory/import.hpp"
#include "run_recorder.hpp"

namespace hitch::app::api {

namespace {

nlohmann::json record_json(const db::TrajectoryRecord& t) {
  return {{"id", t.id},         {"version", t.version},
          {"name", t.name},     {"content_hash", t.content_hash},
          {"format", t.format}, {"created_unix_ms", t.created_unix_ms},
          {"active", t.active}};
}

nlohmann::json preview_json(const trajectory::Trajectory& t) {
  nlohmann::json points = nlohmann::json::array();
  for (const Eigen::Vector2d& p : t.preview_m) points.push_back({p.x(), p.y()});
  return points;
}

nlohmann::json geometry_json(const trajectory::Trajectory& t) {
  return {{"name", t.name},
          {"closed", t.closed},
          {"length_m", t.length_m},
          {"max_abs_curvature_per_m", t.max_abs_curvature_per_m},
          {"elements", t.element_count},
          {"source_format", trajectory::format_name(t.source_format)}};
}

http::Response invalid(const trajectory::ImportResult& result) {
  nlohmann::json problems = nlohmann::json::array();
  for (const trajectory::Problem& p : result.problems) {
    nlohmann::json j = {{"code", p.code}, {"message", p.message}};
    if (p.index) j["index"] = *p.index;
    if (p.line) j["line"] = *p.line;
    problems.push_back(std::move(j));
  }
  const std::string first = result.problems.empty() ? "rejected" : result.problems[0].message;
  return json_response(422, {{"error",
                              {{"code", "invalid_trajectory"},
                               {"message", "the trajectory was not stored: " + first},
                               {"problems", problems},
                               {"omitted_problems", result.omitted_problems}}}});
}

/// A stored version as a Trajectory again (its canonical JSON is itself a valid upload).
trajectory::ImportResult reimport(const State& s, const db::TrajectoryRecord& record) {
  const auto format = trajectory::detect_format("application/json", record.canonical_json);
  return trajectory::import_trajectory(record.canonical_json,
                                       format.value_or(trajectory::Format::kJsonSegments),
                                       s.settings.import_options, record.name);
}

std::variant<std::optional<int>, http::Response> version_param(const http::Request& r) {
  auto v = query_int(r, "version", 1, 1'000'000'000);
  if (auto* error = std::get_if<http::Response>(&v)) return *error;
  const auto value = std::get<std::optional<std::int64_t>>(v);
  if (!value) return std::optional<int>{};
  return std::optional<int>{static_cast<int>(*value)};
}

/// The version named by the request (`version` query parameter, else the latest), or the 400 /
/// 404 / 503 answer.
std::variant<db::TrajectoryRecord, http::Response> find_trajectory(const State& s,
                                                                   const http::Request& r,
                                                                   const std::string& id) {
  auto version = version_param(r);
  if (auto* error = std::get_if<http::Response>(&version)) return *error;
  const std::optional<int> wanted = std::get<0>(version);
  auto found = with_store(s, [&](db::Store& store) { return store.get_trajectory(id, wanted); });
  if (auto* error = std::get_if<http::Response>(&found)) return *error;
  if (!std::get<0>(found)) {
    return http::json_error(404, "not_found",
                            "no trajectory " + id.substr(0, 64) +
                                (wanted ? " version " + std::to_string(*wanted) : std::string()));
  }
  return *std::get<0>(found);
}

/// Hands `next` to the runtime (refused while engaged), makes it the API's active trajectory and
/// the next runs', and lets `remember` record it in the store. The answer says whether the store
/// could: when not, the path is followed now but not after a restart.
http::Response follow(State& s, ActiveTrajectory next, nlohmann::json trajectory,
                      const std::function<void(db::Store&)>& remember) {
  const runtime::RequestResult result = s.services.runtime->request_path(next.path);
  if (!result.accepted) return refused(result, "trajectory activation");
  if (s.services.on_path_followed) s.services.on_path_followed(next.path);
  s.services.recorder->set_trajectory_id(next.id);
  const auto remembered = with_store(s, [&](db::Store& store) {
    remember(store);
    return true;
  });
  const bool stored = std::holds_alternative<bool>(remembered);
  if (!stored) {
    spdlog::error("trajectory {} v{} is followed but the store could not remember it", next.id,
                  next.version);
  }
  spdlog::info("trajectory {} v{} '{}' activated ({})", next.id, next.version, next.name,
               next.source);
  {
    std::lock_guard<std::mutex> lock(s.active_mutex);
    s.active = std::move(next);
  }
  nlohmann::json body = answer_body(result);
  trajectory["active"] = true;
  body["trajectory"] = std::move(trajectory);
  body["remembered"] = stored;
  return json_response(200, body);
}

}  // namespace

http::Response post_trajectory(State& s, const http::Request& r, const PathParams& /*p*/) {
  const auto format = trajectory::detect_format(r.header("content-type").value_or(""), r.body);
  if (!format) {
    return http::json_error(415, "unsupported_media_type",
                            "a trajectory is application/json, text/csv or "
                            "application/geo+json (got " +
                                media_type(r) + ")");
  }
  auto closed = query_bool(r, "closed");
  if (auto* error = std::get_if<http::Response>(&closed)) return *error;
  auto dry_run = query_bool(r, "dry_run");
  if (auto* error = std::get_if<http::Response>(&dry_run)) return *error;
  const auto name_it = r.query.find("name");
  const std::string name_hint = name_it == r.query.end() ? std::string() : name_it->second;

  const trajectory::ImportResult result = trajectory::import_trajectory(
      r.body, *format, s.settings.import_options, name_hint, std::get<std::optional<bool>>(closed));
  if (!result.ok()) return invalid(result);
  const trajectory::Trajectory& t = *result.trajectory;
  if (std::get<std::optional<bool>>(dry_run).value_or(false)) {
    return json_response(200, {{"valid", true},
                               {"stored", false},
                               {"geometry", geometry_json(t)},
                               {"preview_m", preview_json(t)}});
  }
  const std::string hash = db::sha256_hex(t.canonical_json);
  auto stored = with_store(s, [&](db::Store& store) {
    bool existed = false;
    for (const db::TrajectoryRecord& other : store.list_trajectories()) {
      existed = existed || (other.name == t.name && other.content_hash == hash);
    }
    db::TrajectoryRecord record =
        store.put_trajectory(t.name, trajectory::format_name(t.source_format), t.canonical_json);
    return std::make_pair(std::move(record), !existed);
  });
  if (auto* error = std::get_if<http::Response>(&stored)) return *error;
  const auto& [record, created] = std::get<0>(stored);
  spdlog::info("trajectory {} v{} '{}' {} ({} m)", record.id, record.version, record.name,
               created ? "stored" : "already stored", t.length_m);
  return json_response(created ? 201 : 200, {{"trajectory", record_json(record)},
                                             {"created", created},
                                             {"geometry", geometry_json(t)},
                                             {"preview_m", preview_json(t)}});
}

http::Response get_trajectories(State& s, const http::Request& /*r*/, const PathParams& /*p*/) {
  auto listed = with_store(s, [](db::Store& store) { return store.list_trajectories(); });
  if (auto* error = std::get_if<http::Response>(&listed)) return *error;
  nlohmann::json list = nlohmann::json::array();
  for (const auto& t : std::get<0>(listed)) list.push_back(record_json(t));
  return json_response(200, {{"trajectories", list}});
}

http::Response get_trajectory(State& s, const http::Request& r, const PathParams& p) {
  auto found = find_trajectory(s, r, p[0]);
  if (auto* error = std::get_if<http::Response>(&found)) return *error;
  const db::TrajectoryRecord* record = &std::get<db::TrajectoryRecord>(found);
  nlohmann::json body = record_json(*record);
  body["definition"] = nlohmann::json::parse(record->canonical_json, nullptr, false);
  const trajectory::ImportResult again = reimport(s, *record);
  if (again.ok()) {
    body["geometry"] = geometry_json(*again.trajectory);
    body["preview_m"] = preview_json(*again.trajectory);
  }
  return json_response(200, body);
}

http::Response get_active_trajectory(State& s, const http::Request& /*r*/,
                                     const PathParams& /*p*/) {
  ActiveTrajectory active;
  {
    std::lock_guard<std::mutex> lock(s.active_mutex);
    active = s.active;
  }
  // The geometry and preview of whatever is followed, built-in path included: its segments go
  // through the importer like an upload (export_segments_json is its canonical form).
  const std::string definition = trajectory::export_segments_json(*active.path, active.name);
  const trajectory::ImportResult again = trajectory::import_trajectory(
      definition, trajectory::Format::kJsonSegments, s.settings.import_options, active.name);
  nlohmann::json body = {{"id", active.id},
                         {"version", active.version},
                         {"name", active.name},
                         {"source", active.source},
                         {"active", true}};
  if (again.ok()) {
    body["geometry"] = geometry_json(*again.trajectory);
    body["preview_m"] = preview_json(*again.trajectory);
  } else {
    body["geometry"] = nullptr;
    body["preview_m"] = nullptr;
  }
  return json_response(200, body);
}

http::Response post_activate(State& s, const http::Request& r, const PathParams& p) {
  if (!r.body.empty() && r.body.find_first_not_of(" \t\r\n{}") != std::string::npos) {
    return http::json_error(400, "unknown_field",
                            "activate takes no body (the version is a query parameter)");
  }
  if (p[0] == s.builtin.id && r.query.count("version") == 0) {
    // Back to the configured path: the stored active trajectory is forgotten.
    return follow(
        s, s.builtin,
        {{"id", s.builtin.id}, {"version", 0}, {"name", s.builtin.name}, {"source", "builtin"}},
        [](db::Store& store) { store.clear_active_trajectory(); });
  }
  auto found = find_trajectory(s, r, p[0]);
  if (auto* error = std::get_if<http::Response>(&found)) return *error;
  const db::TrajectoryRecord& record = std::get<db::TrajectoryRecord>(found);
  const trajectory::ImportResult again = reimport(s, record);
  if (!again.ok()) return invalid(again);  // the limits changed since it was stored
  return follow(
      s, ActiveTrajectory{record.id, record.version, record.name, "store", again.trajectory->path},
      record_json(record),
      [&](db::Store& store) { store.set_active_trajectory(record.id, record.version); });
}

}  // namespace hitch::app::api

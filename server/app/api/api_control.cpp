// Mode switching, engage/disengage and the explicit run start/stop (docs/api.md, "Mode and
// engagement"). Every request goes through the runtime's mailbox and is answered by the loop at
// the next sample boundary; a refusal is 409 with the supervisor's reason.
#include <thread>

#include "api/api_state.hpp"
#include "hitch/db/store_writer.hpp"
#include "run_recorder.hpp"

namespace hitch::app::api {

namespace {

http::Response answer(State& s, const runtime::RequestResult& result, std::string_view what,
                      bool with_run) {
  if (!result.accepted) return refused(result, what);
  nlohmann::json body = answer_body(result);
  if (with_run) {
    const std::int64_t id = s.services.recorder->current_run();
    body["run_id"] = id == 0 ? nlohmann::json(nullptr) : nlohmann::json(id);
  }
  return json_response(200, body);
}

/// An empty body or {} (anything else is refused: a client that sends options expects them to
/// mean something).
std::optional<http::Response> expect_empty_body(const State& s, const http::Request& r) {
  auto body = parse_control_body(r, s.settings.max_control_body_bytes);
  if (auto* error = std::get_if<http::Response>(&body)) return *error;
  return reject_unknown_fields(std::get<nlohmann::json>(body), {});
}

}  // namespace

http::Response post_mode(State& s, const http::Request& r, const PathParams& /*p*/) {
  auto parsed = parse_control_body(r, s.settings.max_control_body_bytes);
  if (auto* error = std::get_if<http::Response>(&parsed)) return *error;
  const nlohmann::json& body = std::get<nlohmann::json>(parsed);
  if (auto error = reject_unknown_fields(body, {"mode"})) return *error;
  const auto it = body.find("mode");
  if (it == body.end()) {
    return http::json_error(400, "missing_field", "the body needs \"mode\"");
  }
  if (!it->is_string()) {
    return http::json_error(400, "unknown_mode", "\"mode\" must be a string");
  }
  const std::string name = it->get<std::string>();
  const std::optional<runtime::Mode> mode = runtime::parse_mode(name);
  if (!mode) {
    return http::json_error(400, "unknown_mode",
                            "mode '" + name.substr(0, 64) +
                                "' is not one of centralized, decentralized, distributed, off");
  }
  return answer(s, s.services.runtime->request_mode(*mode), "mode switch", false);
}

http::Response post_engage(State& s, const http::Request& r, const PathParams& /*p*/) {
  if (auto error = expect_empty_body(s, r)) return *error;
  return answer(s, s.services.runtime->engage(), "engage", false);
}

http::Response post_disengage(State& s, const http::Request& r, const PathParams& /*p*/) {
  if (auto error = expect_empty_body(s, r)) return *error;
  return answer(s, s.services.runtime->disengage(), "disengage", false);
}

// A run is an engaged stretch, so the explicit calls are engage and disengage; they answer with
// the run's id. The recorder begins the run on the telemetry thread when it sees the engage
// event, a moment after the loop accepted it: wait for it briefly.
http::Response post_run_start(State& s, const http::Request& r, const PathParams& /*p*/) {
  if (auto error = expect_empty_body(s, r)) return *error;
  const runtime::RequestResult result = s.services.runtime->engage();
  if (result.accepted) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    while (s.services.recorder->current_run() == 0 && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    // The writer reserved the id at once and commits the run's row a moment later: wait for it,
    // so that the id answered here can be read back at once.
    (void)s.services.writer->flush(std::chrono::seconds(2));
  }
  return answer(s, result, "run start", true);
}

http::Response post_run_stop(State& s, const http::Request& r, const PathParams& /*p*/) {
  if (auto error = expect_empty_body(s, r)) return *error;
  const std::int64_t run = s.services.recorder->current_run();
  const runtime::RequestResult result = s.services.runtime->disengage();
  if (!result.accepted) return refused(result, "run stop");
  nlohmann::json body = answer_body(result);
  body["run_id"] = run == 0 ? nlohmann::json(nullptr) : nlohmann::json(run);
  return json_response(200, body);
}

}  // namespace hitch::app::api

// End to end: the bad-input battery of docs/api.md against the whole service in process. Every
// request is answered 4xx with a JSON error (code and message), and NOTHING changes: the mode,
// the supervisor state, the current run, the number of runs, the stored trajectories and the
// active trajectory are compared before and after each one.

#include <string>
#include <vector>

#include "api_fixture.hpp"

namespace hitch::app::api_test {
namespace {

/// What a bad request must not change.
struct Snapshot {
  json mode, state, run, trajectory, trajectories;
  std::int64_t runs = -1;
  bool operator==(const Snapshot&) const = default;
};

Snapshot snapshot(const LiveService& svc) {
  const json s = svc.status();
  Snapshot out{s["mode"], s["supervisor"]["state"], s["run"], s["trajectory"],
               svc.get_json("/api/v1/trajectories")};
  out.runs = svc.get_json("/api/v1/runs")["total"].get<std::int64_t>();
  return out;
}

std::string describe(const Snapshot& s) {
  return "mode " + s.mode.dump() + " state " + s.state.dump() + " run " + s.run.dump() + " runs " +
         std::to_string(s.runs) + " trajectory " + s.trajectory.dump() + " stored " +
         s.trajectories.dump();
}

struct Bad {
  std::string what;
  std::string method;
  std::string target;
  std::string body;
  std::string content_type;  ///< "" none
  int status;
  std::string code;
  Headers extra = {};
};

/// Sends `b` with the operator token, checks the answer and that nothing changed.
void check(const LiveService& svc, const Bad& b) {
  SCOPED_TRACE(b.what + ": " + b.method + " " + b.target);
  const Snapshot before = snapshot(svc);
  Headers h = {{"Authorization", "Bearer " + std::string(kOperatorToken)}};
  if (!b.content_type.empty()) h.emplace_back("Content-Type", b.content_type);
  h.insert(h.end(), b.extra.begin(), b.extra.end());
  const Reply r = svc.request(b.method, b.target, h, b.body);
  EXPECT_EQ(r.status, b.status) << r.body.substr(0, 400);
  EXPECT_EQ(error_code(r), b.code) << r.body.substr(0, 400);
  const json message = body_json(r).value("/error/message"_json_pointer, json());
  EXPECT_TRUE(message.is_string() && !message.get<std::string>().empty()) << r.body.substr(0, 400);
  EXPECT_EQ(r.header("content-type").value_or(""), "application/json");
  const Snapshot after = snapshot(svc);
  EXPECT_TRUE(after == before) << "before: " << describe(before) << "\nafter:  " << describe(after);
}

/// The first problem of a 422 invalid_trajectory answer.
json first_problem(const Reply& r) {
  const json problems = body_json(r).value("/error/problems"_json_pointer, json());
  return problems.is_array() && !problems.empty() ? problems[0] : json::object();
}

class ApiBadInput : public SharedService<ApiBadInput> {
 public:
  static void tweak(ServeConfig& c) { c.http.max_body_bytes = 64 * 1024; }
};

TEST_F(ApiBadInput, ControlBodiesAreRefusedAndChangeNothing) {
  const std::string deep_small(4000, '[');  // under the 4 KiB of a control body
  const std::vector<Bad> battery = {
      {"malformed JSON", "POST", "/api/v1/mode", R"({"mode": )", "application/json", 400,
       "bad_json"},
      {"trailing garbage", "POST", "/api/v1/mode", R"({"mode": "off"} x)", "application/json", 400,
       "bad_json"},
      {"NaN", "POST", "/api/v1/mode", R"({"mode": NaN})", "application/json", 400, "bad_json"},
      {"Infinity", "POST", "/api/v1/mode", R"({"mode": Infinity})", "application/json", 400,
       "bad_json"},
      {"-Infinity", "POST", "/api/v1/mode", R"({"mode": -Infinity})", "application/json", 400,
       "bad_json"},
      {"1e400", "POST", "/api/v1/mode", R"({"mode": 1e400})", "application/json", 400, "bad_json"},
      {"huge integer (a number, not a mode name)", "POST", "/api/v1/mode",
       R"({"mode": 123456789012345678901234567890123456789})", "application/json", 400,
       "unknown_mode"},
      {"deep nesting", "POST", "/api/v1/mode", deep_small, "application/json", 400, "bad_json"},
      {"deep nesting, 10^5", "POST", "/api/v1/mode", std::string(100000, '['), "application/json",
       413, "body_too_large"},
      {"not an object", "POST", "/api/v1/mode", R"(["off"])", "application/json", 400, "bad_json"},
      {"a string", "POST", "/api/v1/mode", R"("off")", "application/json", 400, "bad_json"},
      {"invalid UTF-8", "POST", "/api/v1/mode", "{\"mode\": \"of\xff\"}", "application/json", 400,
       "bad_json"},
      {"text/plain", "POST", "/api/v1/mode", R"({"mode": "off"})", "text/plain", 415,
       "unsupported_media_type"},
      {"no Content-Type", "POST", "/api/v1/mode", R"({"mode": "off"})", "", 415,
       "unsupported_media_type"},
      {"form", "POST", "/api/v1/engage", "a=1", "application/x-www-form-urlencoded", 415,
       "unsupported_media_type"},
      {"control body > 4 KiB", "POST", "/api/v1/mode",
       R"({"mode": "off")" + std::string(5000, ' ') + "}", "application/json", 413,
       "body_too_large"},
      {"unknown mode", "POST", "/api/v1/mode", R"({"mode": "fast"})", "application/json", 400,
       "unknown_mode"},
      {"mode in upper case", "POST", "/api/v1/mode", R"({"mode": "OFF"})", "application/json", 400,
       "unknown_mode"},
      {"mode null", "POST", "/api/v1/mode", R"({"mode": null})", "application/json", 400,
       "unknown_mode"},
      {"missing mode", "POST", "/api/v1/mode", "{}", "application/json", 400, "missing_field"},
      {"unknown field", "POST", "/api/v1/mode", R"({"mode": "off", "force": true})",
       "application/json", 400, "unknown_field"},
      {"unknown field", "POST", "/api/v1/engage", R"({"force": true})", "application/json", 400,
       "unknown_field"},
      {"unknown field", "POST", "/api/v1/disengage", R"({"now": 1})", "application/json", 400,
       "unknown_field"},
      {"unknown field", "POST", "/api/v1/runs/start", R"({"controller": "off"})",
       "application/json", 400, "unknown_field"},
      {"unknown field", "POST", "/api/v1/runs/stop", R"({"id": 1})", "application/json", 400,
       "unknown_field"},
      {"body on activate", "POST", "/api/v1/trajectories/traj-1/activate", R"({"version": 1})",
       "application/json", 400, "unknown_field"},
  };
  for (const Bad& b : battery) check(*svc_, b);
}

TEST_F(ApiBadInput, OversizedRequestsAreRefusedByTheServer) {
  check(*svc_, {"body > http.max_body_bytes (64 KiB)", "POST", "/api/v1/trajectories",
                std::string(64 * 1024 + 1, ' '), "application/json", 413, "body_too_large"});
  check(*svc_, {"16 KiB header", "GET", "/api/v1/status", "", "", 431, "header_too_large",
                Headers{{"X-Padding", std::string(16 * 1024, 'a')}}});
}

TEST_F(ApiBadInput, UndrivableTrajectoriesAre422NamingTheIndex) {
  const struct {
    std::string what, body, content_type, code;
    int index;
    int line;  ///< 0: not checked
  } cases[] = {
      {"NaN (JSON)", R"({"points": [[0, 0], [NaN, 1], [20, 0]]})", "application/json", "bad_json",
       1, 1},
      {"nan (CSV)", "x_m,y_m\n0,0\n10,0\nnan,5\n20,0\n", "text/csv", "not_finite", 2, 4},
      {"1e400", R"({"points": [[0, 0], [10, 0], [1e400, 0]]})", "application/json", "not_finite", 2,
       1},
      {"hairpin", R"({"points": [[0, 0], [10, 0], [0, 1]]})", "application/json",
       "curvature_too_high", 1, 0},
      {"points 1 mm apart", R"({"points": [[0, 0], [10, 0], [10.001, 0], [20, 0]]})",
       "application/json", "too_close", 2, 0},
      {"1 m radius arc",
       R"({"segments": [{"type": "line", "start": [0, 0], "end": [10, 0]},
         {"type": "arc", "center": [10, 1], "radius": 1, "start_angle_deg": -90,
          "sweep_deg": 90}]})",
       "application/json", "curvature_too_high", 1, 0},
      {"gap between segments",
       R"({"segments": [{"type": "line", "start": [0, 0], "end": [10, 0]},
         {"type": "line", "start": [10.25, 0], "end": [20, 0]}]})",
       "application/json", "discontinuous", 1, 0},
      {"kilometres away", R"({"points": [[0, 0], [10, 0], [9000, 0]]})", "application/json",
       "out_of_field", 2, 0},
      {"quoted number", R"({"points": [[0, 0], ["12.5", 0]]})", "application/json", "bad_value", 1,
       0},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    const Snapshot before = snapshot(*svc_);
    const Reply r = svc_->post("/api/v1/trajectories?name=bad", c.body, c.content_type);
    ASSERT_EQ(r.status, 422) << r.body;
    EXPECT_EQ(error_code(r), "invalid_trajectory");
    const json p = first_problem(r);
    EXPECT_EQ(p["code"], c.code) << r.body;
    EXPECT_EQ(p["index"], c.index) << r.body;
    if (c.line != 0) {
      EXPECT_EQ(p["line"], c.line) << r.body;
    }
    EXPECT_FALSE(p["message"].get<std::string>().empty());
    EXPECT_TRUE(body_json(r)["error"]["omitted_problems"].is_number_integer()) << r.body;
    EXPECT_TRUE(snapshot(*svc_) == before);
  }
  // Nesting far deeper than any trajectory needs (but under the 64 KiB body limit).
  const Reply r = svc_->post("/api/v1/trajectories", std::string(60000, '['));
  ASSERT_EQ(r.status, 422) << r.body.substr(0, 400);
  EXPECT_EQ(first_problem(r)["code"], "bad_json");
  check(*svc_, {"image/png", "POST", "/api/v1/trajectories", "\x89PNG\r\n", "image/png", 415,
                "unsupported_media_type"});
  check(*svc_, {"empty body", "POST", "/api/v1/trajectories", "", "application/json", 422,
                "invalid_trajectory"});
  EXPECT_TRUE(svc_->get_json("/api/v1/trajectories")["trajectories"].empty());
}

TEST_F(ApiBadInput, UnknownIdsAre404) {
  for (const char* target :
       {"/api/v1/runs/999999", "/api/v1/runs/abc", "/api/v1/runs/0", "/api/v1/runs/-1",
        "/api/v1/runs/1.5", "/api/v1/runs/99999999999999999999", "/api/v1/runs/999999/samples",
        "/api/v1/runs/abc/summary", "/api/v1/runs/999999/events",
        "/api/v1/trajectories/traj-999"}) {
    check(*svc_, {"unknown id", "GET", target, "", "", 404, "not_found"});
  }
  check(*svc_, {"unknown trajectory", "POST", "/api/v1/trajectories/traj-999/activate", "", "", 404,
                "not_found"});
}

TEST_F(ApiBadInput, BadQueryParametersAre400) {
  const std::string run = std::to_string(svc_->status()["run"]["id"].get<std::int64_t>());
  const std::string samples = "/api/v1/runs/" + run + "/samples";
  for (const std::string& target : {
           std::string("/api/v1/runs?limit=0"),
           std::string("/api/v1/runs?limit=abc"),
           std::string("/api/v1/runs?limit=1001"),
           std::string("/api/v1/runs?limit="),
           std::string("/api/v1/runs?limit=10abc"),
           std::string("/api/v1/runs?offset=-1"),
           std::string("/api/v1/runs?from=yesterday"),
           std::string("/api/v1/runs?from=2026-13-01T00:00:00Z"),
           std::string("/api/v1/runs?to=2026-12-13T08:00:00"),
           std::string("/api/v1/runs?to=2026-12-13T08:00:00Z%20x"),
           std::string("/api/v1/runs?controller=fast"),
           std::string("/api/v1/runs?controller=off"),
           samples + "?every=0",
           samples + "?every=abc",
           samples + "?format=xml",
           samples + "?from_s=abc",
           samples + "?to_s=nan",
           samples + "?limit=0",
           "/api/v1/runs/" + run + "/events?limit=0",
           std::string("/api/v1/trajectories/traj-1?version=abc"),
           std::string("/api/v1/trajectories/traj-1?version=0"),
       }) {
    check(*svc_, {"bad parameter", "GET", target, "", "", 400, "bad_parameter"});
  }
  for (const std::string& target : {std::string("/api/v1/trajectories?dry_run=maybe"),
                                    std::string("/api/v1/trajectories?closed=2")}) {
    check(*svc_, {"bad parameter", "POST", target, R"({"points": [[0, 0], [10, 0]]})",
                  "application/json", 400, "bad_parameter"});
  }
}

// Known API bugs (reported, not fixed here): these fail until they are fixed. They come last in
// the suite and restore the state they may change.

// BUG: api_common.cpp parse_control_body parses with nlohmann::json::parse, which keeps the last
// of repeated keys: {"mode": "centralized", "mode": "off"} switches guidance off. The trajectory
// importer refuses duplicate keys (bad_json); a control body must be at least as strict (two
// parsers, e.g. a proxy's and this one, would read different modes).
TEST_F(ApiBadInput, DuplicateKeysInAControlBodyAreRefused) {
  check(*svc_, {"duplicate key", "POST", "/api/v1/mode",
                R"({"mode": "centralized", "mode": "off"})", "application/json", 400, "bad_json"});
  ASSERT_NO_FATAL_FAILURE(svc_->ensure_engaged("centralized"));
}

// BUG: api_common.cpp query_time_ms reads RFC 3339 with sscanf("%4d-%2d-%2d...") and timegm:
// fewer digits are accepted (year 26, "2026-1-5T8:0:0Z") and impossible dates are normalised
// (February 31 becomes March 3) instead of being refused.
TEST_F(ApiBadInput, ImpossibleOrMalformedRfc3339TimesAre400) {
  for (const char* target :
       {"/api/v1/runs?from=2026-02-31T08:00:00Z", "/api/v1/runs?from=26-12-13T08:00:00Z",
        "/api/v1/runs?from=2026-1-5T8:0:0Z"}) {
    check(*svc_, {"not an RFC 3339 time", "GET", target, "", "", 400, "bad_parameter"});
  }
}

TEST(ApiBadInputLarge, TrajectoryWithAMillionPointsIs422TooManyPoints) {
  LiveService svc([](ServeConfig& c) { c.http.max_body_bytes = 64u << 20; });
  ASSERT_TRUE(svc.wait_engaged());
  std::string body = R"({"points": [)";
  body.reserve(14'000'000);
  for (int i = 0; i < 1'000'000; ++i) {
    if (i > 0) body += ',';
    body += '[' + std::to_string(i % 1000) + ',' + std::to_string(i / 1000) + ']';
  }
  body += "]}";
  check(svc, {"10^6 points", "POST", "/api/v1/trajectories", body, "application/json", 422,
              "invalid_trajectory"});
  const Reply r = svc.post("/api/v1/trajectories", body);
  const json p = first_problem(r);
  EXPECT_EQ(p["code"], "too_many_points") << r.body.substr(0, 400);
  EXPECT_NE(p["message"].get<std::string>().find("1000000"), std::string::npos) << p.dump();
  // 10^5 brackets: refused by the parser's depth limit, not by recursion.
  const Reply deep = svc.post("/api/v1/trajectories", std::string(100000, '['));
  ASSERT_EQ(deep.status, 422) << deep.body.substr(0, 400);
  EXPECT_EQ(first_problem(deep)["code"], "bad_json");
  EXPECT_TRUE(svc.get_json("/api/v1/trajectories")["trajectories"].empty());
}

}  // namespace
}  // namespace hitch::app::api_test

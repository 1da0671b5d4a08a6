// Tests for the run-summary JSON (the `hitch sim --json` shape) and the terminal tables.

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "summary_json.hpp"

namespace hitch::app {
namespace {

using control::AgentId;
using control::RunSummary;
using nlohmann::json;

RunSummary example_summary() {
  RunSummary s;
  s.controller = "distributed";
  s.solver = "ipopt";
  s.scenario = "wet-grass";
  s.seed = 7;
  auto& m = s.metrics;
  m.samples = 1600;
  m.errors.tractor_straight = {0.012, 0.051, 1000};
  m.errors.tractor_curved = {0.25, 0.75, 600};
  m.errors.trailer_straight = {0.031, 0.0625, 990};
  m.errors.trailer_curved = {0.125, 0.5, 610};
  control::AgentTimingSummary tractor;
  tractor.agent = AgentId::kDistributedTractor;
  tractor.samples = 1600;
  tractor.preparation = {0.0, 0.0, 0.0};
  tractor.feedback = {0.002, 0.003, 0.004};
  tractor.overall = {0.0021, 0.0032, 0.0045};
  control::AgentTimingSummary trailer = tractor;
  trailer.agent = AgentId::kDistributedTrailer;
  trailer.feedback = {0.001, 0.0015, 0.002};
  m.timing = {tractor, trailer};
  m.solver_failures = 3;
  m.fallback_commands = 2;
  m.bound_violations = 1;
  m.preparation_wall = {0.00001, 0.00002, 0.00005};
  m.feedback_wall = {0.002, 0.0031, 0.0042};
  m.overall_wall = {0.00201, 0.0032, 0.0043};
  control::EstimatorSummary& e = s.estimator;
  e.solver = "rti";
  e.samples = 1600;
  e.failures = 1;
  e.preparation = {0.000025, 0.00003, 0.0002};
  e.feedback = {0.000004, 0.000005, 0.00002};
  e.overall = {0.000029, 0.000035, 0.00022};
  e.final_estimate = {0.93, 0.78, 0.77};
  e.mean_estimate = {0.9, 0.84, 0.76};
  e.final_truth = {0.94, 0.86, 0.88};
  e.mean_truth = {0.903, 0.851, 0.858};
  e.tractor_yaw_rad = {0.01, 0.04};
  e.trailer_yaw_rad = {0.011, 0.045};
  e.tractor_position_m = {0.013, 0.036};
  e.trailer_position_m = {0.011, 0.042};
  return s;
}

void expect_equal(const RunSummary& a, const RunSummary& b) {
  EXPECT_EQ(a.controller, b.controller);
  EXPECT_EQ(a.solver, b.solver);
  EXPECT_EQ(a.scenario, b.scenario);
  EXPECT_EQ(a.seed, b.seed);
  const auto& ma = a.metrics;
  const auto& mb = b.metrics;
  EXPECT_EQ(ma.samples, mb.samples);
  auto expect_error = [](const control::ErrorStats& x, const control::ErrorStats& y) {
    EXPECT_DOUBLE_EQ(x.mean_m, y.mean_m);
    EXPECT_DOUBLE_EQ(x.max_m, y.max_m);
    EXPECT_EQ(x.samples, y.samples);
  };
  expect_error(ma.errors.tractor_straight, mb.errors.tractor_straight);
  expect_error(ma.errors.tractor_curved, mb.errors.tractor_curved);
  expect_error(ma.errors.trailer_straight, mb.errors.trailer_straight);
  expect_error(ma.errors.trailer_curved, mb.errors.trailer_curved);
  ASSERT_EQ(ma.timing.size(), mb.timing.size());
  auto expect_timing = [](const control::TimingStats& x, const control::TimingStats& y) {
    EXPECT_DOUBLE_EQ(x.median_s, y.median_s);
    EXPECT_DOUBLE_EQ(x.p95_s, y.p95_s);
    EXPECT_DOUBLE_EQ(x.max_s, y.max_s);
  };
  for (std::size_t i = 0; i < ma.timing.size(); ++i) {
    EXPECT_EQ(ma.timing[i].agent, mb.timing[i].agent);
    EXPECT_EQ(ma.timing[i].samples, mb.timing[i].samples);
    expect_timing(ma.timing[i].preparation, mb.timing[i].preparation);
    expect_timing(ma.timing[i].feedback, mb.timing[i].feedback);
    expect_timing(ma.timing[i].overall, mb.timing[i].overall);
  }
  EXPECT_EQ(ma.solver_failures, mb.solver_failures);
  EXPECT_EQ(ma.fallback_commands, mb.fallback_commands);
  EXPECT_EQ(ma.bound_violations, mb.bound_violations);
  expect_timing(ma.preparation_wall, mb.preparation_wall);
  expect_timing(ma.feedback_wall, mb.feedback_wall);
  expect_timing(ma.overall_wall, mb.overall_wall);
  const control::EstimatorSummary& ea = a.estimator;
  const control::EstimatorSummary& eb = b.estimator;
  EXPECT_EQ(ea.solver, eb.solver);
  EXPECT_EQ(ea.samples, eb.samples);
  EXPECT_EQ(ea.failures, eb.failures);
  expect_timing(ea.preparation, eb.preparation);
  expect_timing(ea.feedback, eb.feedback);
  expect_timing(ea.overall, eb.overall);
  for (const auto& [x, y] :
       {std::pair{ea.final_estimate, eb.final_estimate},
        std::pair{ea.mean_estimate, eb.mean_estimate}, std::pair{ea.final_truth, eb.final_truth},
        std::pair{ea.mean_truth, eb.mean_truth}}) {
    EXPECT_DOUBLE_EQ(x.mu, y.mu);
    EXPECT_DOUBLE_EQ(x.kappa, y.kappa);
    EXPECT_DOUBLE_EQ(x.eta, y.eta);
  }
  for (const auto& [x, y] : {std::pair{ea.tractor_yaw_rad, eb.tractor_yaw_rad},
                             std::pair{ea.trailer_yaw_rad, eb.trailer_yaw_rad},
                             std::pair{ea.tractor_position_m, eb.tractor_position_m},
                             std::pair{ea.trailer_position_m, eb.trailer_position_m}}) {
    EXPECT_NEAR(x.mean, y.mean, 1e-15);
    EXPECT_NEAR(x.max, y.max, 1e-15);
  }
}

std::set<std::string> keys(const json& object) {
  std::set<std::string> out;
  for (const auto& item : object.items()) out.insert(item.key());
  return out;
}

// The message of the std::invalid_argument thrown by summary_from_json, or "" if none.
std::string parse_error(const json& j) {
  try {
    (void)summary_from_json(j);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(SummaryJson, RoundTripThroughText) {
  const RunSummary original = example_summary();
  const json parsed = json::parse(to_json(original).dump());
  expect_equal(summary_from_json(parsed), original);
}

TEST(SummaryJson, ExactKeyNames) {
  const json j = to_json(example_summary());
  EXPECT_EQ(keys(j),
            (std::set<std::string>{"controller", "solver", "scenario", "seed", "samples",
                                   "errors_m", "timing_ms", "solver_failures", "fallback_commands",
                                   "bound_violations", "sample_wall_ms", "estimator"}));
  EXPECT_EQ(keys(j["estimator"]),
            (std::set<std::string>{"solver", "samples", "failures", "timing_ms", "slip",
                                   "yaw_error_deg", "position_error_m"}));
  EXPECT_NEAR(j["estimator"]["yaw_error_deg"]["tractor"]["max"].get<double>(),
              0.04 * 180.0 / 3.14159265358979323846, 1e-9);
  EXPECT_DOUBLE_EQ(j["estimator"]["slip"]["eta"]["true_final"].get<double>(), 0.88);
  EXPECT_EQ(j["controller"], "distributed");
  EXPECT_EQ(j["solver"], "ipopt");
  EXPECT_EQ(j["scenario"], "wet-grass");
  EXPECT_EQ(j["seed"], 7);
  EXPECT_EQ(j["samples"], 1600);
  EXPECT_EQ(j["solver_failures"], 3);
  EXPECT_EQ(j["bound_violations"], 1);
  EXPECT_EQ(j["fallback_commands"], 2);

  EXPECT_EQ(keys(j["errors_m"]), (std::set<std::string>{"tractor", "trailer"}));
  for (const char* body : {"tractor", "trailer"}) {
    EXPECT_EQ(keys(j["errors_m"][body]), (std::set<std::string>{"straight", "curved"}));
    for (const char* part : {"straight", "curved"}) {
      EXPECT_EQ(keys(j["errors_m"][body][part]), (std::set<std::string>{"mean", "max", "samples"}));
    }
  }
  EXPECT_DOUBLE_EQ(j["errors_m"]["tractor"]["straight"]["mean"].get<double>(), 0.012);
  EXPECT_DOUBLE_EQ(j["errors_m"]["tractor"]["curved"]["max"].get<double>(), 0.75);
  EXPECT_DOUBLE_EQ(j["errors_m"]["trailer"]["straight"]["max"].get<double>(), 0.0625);
  EXPECT_DOUBLE_EQ(j["errors_m"]["trailer"]["curved"]["mean"].get<double>(), 0.125);
  EXPECT_EQ(j["errors_m"]["trailer"]["curved"]["samples"], 610);

  ASSERT_TRUE(j["timing_ms"].is_array());
  ASSERT_EQ(j["timing_ms"].size(), 2u);
  EXPECT_EQ(j["timing_ms"][0]["agent"], "distributed-tractor");
  EXPECT_EQ(j["timing_ms"][1]["agent"], "distributed-trailer");
  for (const auto& entry : j["timing_ms"]) {
    EXPECT_EQ(keys(entry),
              (std::set<std::string>{"agent", "samples", "preparation", "feedback", "overall"}));
    for (const char* phase : {"preparation", "feedback", "overall"}) {
      EXPECT_EQ(keys(entry[phase]), (std::set<std::string>{"median", "p95", "max"}));
    }
  }
}

TEST(SummaryJson, TimesAreMilliseconds) {
  const json j = to_json(example_summary());
  EXPECT_DOUBLE_EQ(j["timing_ms"][0]["feedback"]["median"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(j["timing_ms"][0]["feedback"]["p95"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(j["timing_ms"][0]["overall"]["max"].get<double>(), 4.5);
  EXPECT_DOUBLE_EQ(j["timing_ms"][1]["feedback"]["p95"].get<double>(), 1.5);
  // And back to seconds.
  EXPECT_DOUBLE_EQ(summary_from_json(j).metrics.timing[1].feedback.p95_s, 0.0015);
}

TEST(SummaryJson, AgentNamesForAllAgents) {
  RunSummary s = example_summary();
  s.metrics.timing.clear();
  for (int k = 0; k < control::kAgentCount; ++k) {
    control::AgentTimingSummary a;
    a.agent = static_cast<AgentId>(k);
    s.metrics.timing.push_back(a);
  }
  const json j = to_json(s);
  const char* names[] = {"centralized", "decentralized-tractor", "decentralized-trailer",
                         "distributed-tractor", "distributed-trailer"};
  for (int k = 0; k < control::kAgentCount; ++k) {
    EXPECT_EQ(j["timing_ms"][static_cast<std::size_t>(k)]["agent"], names[k]);
  }
  expect_equal(summary_from_json(j), s);
}

TEST(SummaryJson, ReadsAnExampleWithoutOptionalFields) {
  const json j = json::parse(R"({"controller": "centralized", "solver": "ipopt",
    "scenario": "wet-grass", "seed": 1, "samples": 1600,
    "errors_m": {"tractor": {"straight": {"mean": 0.0, "max": 0.0}, "curved": {"mean": 0.0, "max": 0.0}},
                 "trailer": {"straight": {"mean": 0.0, "max": 0.0}, "curved": {"mean": 0.0, "max": 0.0}}},
    "timing_ms": [{"agent": "centralized", "preparation": {"median": 0, "p95": 0, "max": 0},
                   "feedback": {"median": 0, "p95": 0, "max": 0}, "overall": {"median": 0, "p95": 0, "max": 0}}],
    "solver_failures": 0, "bound_violations": 0})");
  const RunSummary s = summary_from_json(j);
  EXPECT_EQ(s.controller, "centralized");
  EXPECT_EQ(s.seed, 1u);
  EXPECT_EQ(s.metrics.samples, 1600);
  ASSERT_EQ(s.metrics.timing.size(), 1u);
  EXPECT_EQ(s.metrics.timing[0].agent, AgentId::kCentralized);
  EXPECT_EQ(s.metrics.fallback_commands, 0);
}

TEST(SummaryJson, NonFiniteIsNullAndReadsBackAsNaN) {
  RunSummary s = example_summary();
  s.metrics.errors.tractor_curved.mean_m = std::nan("");
  const json parsed = json::parse(to_json(s).dump());
  EXPECT_TRUE(parsed["errors_m"]["tractor"]["curved"]["mean"].is_null());
  EXPECT_TRUE(std::isnan(summary_from_json(parsed).metrics.errors.tractor_curved.mean_m));
}

TEST(SummaryJson, ErrorNamesThePath) {
  const json good = to_json(example_summary());
  auto expect_path = [](const json& bad, const std::string& path) {
    const std::string message = parse_error(bad);
    EXPECT_NE(message.find("'" + path + "'"), std::string::npos) << message;
  };
  {
    json bad = good;
    bad["errors_m"]["tractor"]["curved"].erase("mean");
    expect_path(bad, "errors_m.tractor.curved.mean");
    EXPECT_NE(parse_error(bad).find("missing"), std::string::npos);
  }
  {
    json bad = good;
    bad["timing_ms"][1]["feedback"]["p95"] = "fast";
    expect_path(bad, "timing_ms[1].feedback.p95");
  }
  {
    json bad = good;
    bad["timing_ms"][0]["agent"] = "tractor";
    expect_path(bad, "timing_ms[0].agent");
  }
  {
    json bad = good;
    bad["seed"] = -1;
    expect_path(bad, "seed");
  }
  {
    json bad = good;
    bad["samples"] = 1.5;
    expect_path(bad, "samples");
  }
  {
    json bad = good;
    bad.erase("bound_violations");
    expect_path(bad, "bound_violations");
  }
  {
    json bad = good;
    bad["timing_ms"] = json::object();
    expect_path(bad, "timing_ms");
  }
  {
    json bad = good;
    bad["errors_m"]["trailer"] = 3;
    expect_path(bad, "errors_m.trailer");
  }
  expect_path(json::array(), "(root)");
}

TEST(CompareJson, RunsArrayRoundTrip) {
  RunSummary a = example_summary();
  RunSummary b = example_summary();
  b.controller = "centralized";
  b.seed = 9;
  const json j = compare_to_json({a, b});
  EXPECT_EQ(keys(j), (std::set<std::string>{"runs"}));
  ASSERT_EQ(j["runs"].size(), 2u);
  EXPECT_EQ(j["runs"][0], to_json(a));
  EXPECT_EQ(j["runs"][1], to_json(b));
  const auto back = compare_from_json(json::parse(j.dump()));
  ASSERT_EQ(back.size(), 2u);
  expect_equal(back[0], a);
  expect_equal(back[1], b);

  json bad = j;
  bad["runs"][1].erase("scenario");
  try {
    (void)compare_from_json(bad);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'runs[1].scenario'"), std::string::npos) << e.what();
  }
}

TEST(Tables, TableIRowsLabelledAndFormatted) {
  RunSummary centralized = example_summary();
  centralized.controller = "centralized";
  const std::string text = format_table_i({centralized}, true);
  EXPECT_NE(text.find("Table I"), std::string::npos);
  EXPECT_NE(text.find("simulated"), std::string::npos);
  EXPECT_NE(text.find("paper (field)"), std::string::npos);
  EXPECT_NE(text.find("0.012 /  0.051"), std::string::npos) << text;  // mean / max, 3 decimals
  EXPECT_NE(text.find("0.065"), std::string::npos) << text;           // paper, tractor straight
  EXPECT_NE(text.find("0.410"), std::string::npos) << text;           // paper, trailer curved
  EXPECT_EQ(text.back(), '\n');

  const std::string without = format_table_i({centralized}, false);
  EXPECT_EQ(without.find("paper (field)"), std::string::npos);
  EXPECT_EQ(without.find("0.065"), std::string::npos);
}

TEST(Tables, TableIIRowsInMilliseconds) {
  const std::string text = format_table_ii({example_summary()}, true);
  EXPECT_NE(text.find("Table II"), std::string::npos);
  EXPECT_NE(text.find("distributed-tractor"), std::string::npos);
  EXPECT_NE(text.find("median"), std::string::npos);
  EXPECT_NE(text.find("p95"), std::string::npos);
  EXPECT_NE(text.find("2.0000"), std::string::npos) << text;  // feedback median, ms
  EXPECT_NE(text.find("5.9236"), std::string::npos) << text;  // paper cDiNMPC preparation
  EXPECT_NE(text.find("3.9225"), std::string::npos) << text;  // paper iDiNMPC overall
  EXPECT_EQ(text.find("6.6632"), std::string::npos) << text;  // no centralized run, no its row
  EXPECT_EQ(format_table_ii({example_summary()}, false).find("paper (field)"), std::string::npos);
}

TEST(Tables, LinesStayWithin100Columns) {
  std::vector<RunSummary> runs;
  for (const char* c : {"centralized", "distributed", "decentralized"}) {
    RunSummary s = example_summary();
    s.controller = c;
    runs.push_back(s);
  }
  for (const std::string& text :
       {format_table_i(runs, true), format_table_ii(runs, true), format_estimator(runs)}) {
    std::size_t start = 0;
    while (start < text.size()) {
      const std::size_t end = text.find('\n', start);
      const std::size_t length = (end == std::string::npos ? text.size() : end) - start;
      EXPECT_LE(length, 100u) << text.substr(start, length);
      start = end == std::string::npos ? text.size() : end + 1;
    }
  }
}

}  // namespace
}  // namespace hitch::app

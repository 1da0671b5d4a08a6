// The /metrics exposition: the text format writer (numbers, escaping, histograms) and
// ServiceMetrics fed with synthetic telemetry, checked against the exposition grammar, the
// family rules (HELP and TYPE once, samples grouped), cumulative buckets and known values.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "api/prometheus_text.hpp"
#include "api/service_metrics.hpp"

namespace hitch::app {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

/// The value of the series written exactly as `series` (`name{labels}`), nullopt if absent.
std::optional<double> value_of(const std::string& text, const std::string& series) {
  for (const std::string& line : lines_of(text)) {
    if (line.empty() || line[0] == '#') continue;
    const std::size_t space = line.rfind(' ');
    if (line.compare(0, space, series) == 0 && space == series.size()) {
      return std::strtod(line.c_str() + space + 1, nullptr);
    }
  }
  return std::nullopt;
}

bool has_line(const std::string& text, const std::string& line) {
  for (const std::string& l : lines_of(text)) {
    if (l == line) return true;
  }
  return false;
}

const std::regex& sample_grammar() {
  static const std::string name = R"([a-zA-Z_:][a-zA-Z0-9_:]*)";
  static const std::string label = R"([a-zA-Z_][a-zA-Z0-9_]*="(?:[^"\\\n]|\\[\\"n])*")";
  static const std::string value =
      R"((?:[+-]?Inf|NaN|[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?))";
  static const std::regex re("^" + name + R"((?:\{)" + label + "(?:," + label + R"()*\})? )" +
                             value + "$");
  return re;
}

/// Every line is `# HELP name text`, `# TYPE name type` or a sample; returns the failures.
std::vector<std::string> grammar_violations(const std::string& text) {
  static const std::regex comment(
      R"(^# (?:HELP [a-zA-Z_:][a-zA-Z0-9_:]* .*|TYPE [a-zA-Z_:][a-zA-Z0-9_:]* (?:counter|gauge|histogram|summary|untyped))$)");
  std::vector<std::string> bad;
  if (text.empty() || text.back() != '\n') bad.emplace_back("<text does not end in a newline>");
  for (const std::string& line : lines_of(text)) {
    const bool ok = line.starts_with("#") ? std::regex_match(line, comment)
                                          : std::regex_match(line, sample_grammar());
    if (!ok) bad.push_back(line);
  }
  return bad;
}

std::string metric_name(const std::string& line) {
  return line.substr(0, std::min(line.find('{'), line.find(' ')));
}
/// The labels text without the braces and without le (the histogram series key).
std::string series_labels(const std::string& line) {
  const std::size_t open = line.find('{');
  if (open == std::string::npos || open > line.find(' ')) return "";
  std::string labels = line.substr(open + 1, line.rfind('}') - open - 1);
  return std::regex_replace(labels, std::regex(R"(,?le="[^"]*")"), "");
}

struct Family {
  std::string type;
  int help = 0;
  int type_lines = 0;
};

/// Checks the family rules; returns the families by name.
std::map<std::string, Family> check_families(const std::string& text) {
  std::map<std::string, Family> families;
  std::string current, previous_help;
  std::set<std::string> closed;
  for (const std::string& line : lines_of(text)) {
    if (line.starts_with("# HELP ")) {
      const std::string name = line.substr(7, line.find(' ', 7) - 7);
      ++families[name].help;
      previous_help = name;
      continue;
    }
    if (line.starts_with("# TYPE ")) {
      const std::size_t end = line.find(' ', 7);
      const std::string name = line.substr(7, end - 7);
      EXPECT_EQ(previous_help, name) << "TYPE without the HELP right before it: " << line;
      Family& f = families[name];
      ++f.type_lines;
      f.type = line.substr(end + 1);
      if (!current.empty()) closed.insert(current);
      EXPECT_FALSE(closed.contains(name)) << "family written twice: " << name;
      current = name;
      previous_help.clear();
      continue;
    }
    const std::string name = metric_name(line);
    if (current.empty()) {
      ADD_FAILURE() << "sample before any TYPE: " << line;
      continue;
    }
    const Family& f = families[current];
    if (f.type == "histogram") {
      EXPECT_TRUE(name == current + "_bucket" || name == current + "_sum" ||
                  name == current + "_count")
          << line << " outside its family " << current;
    } else {
      EXPECT_EQ(name, current) << line << " outside its family";
    }
  }
  for (const auto& [name, f] : families) {
    EXPECT_EQ(f.help, 1) << name;
    EXPECT_EQ(f.type_lines, 1) << name;
    EXPECT_EQ(f.type == "counter", name.ends_with("_total")) << name << " is a " << f.type;
  }
  return families;
}

/// For every histogram series: le increasing and ending in +Inf, counts non-decreasing,
/// +Inf == _count. Returns the number of series checked.
int check_histograms(const std::string& text) {
  struct Series {
    std::vector<std::pair<double, double>> buckets;  // (le, cumulative count)
    std::optional<double> count;
    bool sum = false;
  };
  std::map<std::string, Series> series;
  static const std::regex le_re(R"re(le="([^"]*)")re");
  for (const std::string& line : lines_of(text)) {
    if (line.starts_with("#")) continue;
    const std::string name = metric_name(line);
    const double v = std::strtod(line.c_str() + line.rfind(' ') + 1, nullptr);
    if (name.ends_with("_bucket")) {
      std::smatch m;
      EXPECT_TRUE(std::regex_search(line, m, le_re)) << line;
      const std::string key = name.substr(0, name.size() - 7) + "{" + series_labels(line) + "}";
      series[key].buckets.emplace_back(std::strtod(m[1].str().c_str(), nullptr), v);
    } else if (name.ends_with("_count")) {
      series[name.substr(0, name.size() - 6) + "{" + series_labels(line) + "}"].count = v;
    } else if (name.ends_with("_sum")) {
      series[name.substr(0, name.size() - 4) + "{" + series_labels(line) + "}"].sum = true;
    }
  }
  int checked = 0;
  for (const auto& [key, s] : series) {
    if (s.buckets.empty()) continue;  // a _count or _sum of something else
    ++checked;
    for (std::size_t i = 1; i < s.buckets.size(); ++i) {
      EXPECT_LT(s.buckets[i - 1].first, s.buckets[i].first) << key;
      EXPECT_LE(s.buckets[i - 1].second, s.buckets[i].second) << key << " le " << i;
    }
    EXPECT_EQ(s.buckets.back().first, kInf) << key;
    EXPECT_TRUE(s.count.has_value()) << key;
    EXPECT_EQ(s.buckets.back().second, s.count.value_or(-1.0)) << key;
    EXPECT_TRUE(s.sum) << key;
  }
  return checked;
}

runtime::SampleTelemetry make_sample(std::uint64_t index, double lateness_s = 0.0003) {
  runtime::SampleTelemetry t;
  t.index = index;
  t.lateness_s = lateness_s;
  t.loop_duration_s = 0.004;
  t.gnss_to_command_s = 0.06;
  t.tractor_gnss_age_s = 0.05;
  t.trailer_gnss_age_s = kInf;
  t.tractor_steer_age_s = 0.02;
  t.trailer_feedback_age_s = 0.03;
  t.mode = runtime::Mode::kDecentralized;
  t.state = runtime::SupervisorState::kEngaged;
  t.estimator_status = control::SolveStatus::kConverged;
  t.estimator_preparation_s = 0.0002;
  t.estimator_feedback_s = 0.0008;
  t.tractor_error_m = 0.125;
  t.trailer_error_m = 0.25;
  t.agents.count = 2;
  t.agents.items[0] = {control::AgentId::kDecentralizedTractor,
                       control::SolveStatus::kConverged,
                       1,
                       0.002,
                       0.0007,
                       0.0027,
                       false};
  t.agents.items[1] = {control::AgentId::kDecentralizedTrailer,
                       control::SolveStatus::kConverged,
                       1,
                       0.003,
                       0.0009,
                       0.0039,
                       false};
  t.link.received = 100 + index;
  t.link.accepted = 90 + index;
  t.link.decode_errors = 1;
  t.link.e2e_checksum = 2;
  t.link.e2e_repeated = 3;
  t.link.e2e_stale = 4;
  t.link.e2e_lost = 5;
  t.link.ignored = 6;
  return t;
}

MetricsInputs make_inputs() {
  MetricsInputs in;
  in.version = "1.2.3";
  in.uptime_s = 12.5;
  in.runtime.samples = 125;
  in.runtime.overruns = 1;
  in.runtime.telemetry_dropped = 7;
  in.runtime.events_dropped = 8;
  in.runtime.watchdog_trips = 2;
  in.runtime.send_failures = 3;
  in.runtime.receive_errors = 4;
  in.runtime.max_lateness_s = 0.0125;
  in.store.queued = 17;
  in.store.samples_written = 1000;
  in.store.events_written = 10;
  in.store.samples_dropped = 5;
  in.store.events_dropped = 1;
  in.store.samples_ignored = 40;
  in.store.batches = 33;
  in.store.last_batch_ms = 2.5;
  in.store.degraded = true;
  in.store.degraded_episodes = 1;
  in.http.connections_accepted = 9;
  in.http.connections_open = 2;
  in.http.requests = 20;
  in.http.websocket_upgrades = 1;
  in.http.responses_2xx = 15;
  in.http.responses_4xx = 4;
  in.http.responses_5xx = 1;
  in.http.rejected.host_refused = 3;
  in.http.rejected.too_many_connections = 1;
  in.stream.clients = 1;
  in.stream.sent = 500;
  in.stream.dropped = 6;
  return in;
}

// --- The text format writer ----------------------------------------------------------------

TEST(PrometheusText, FormatsNumbersAsPrometheusParsesThem) {
  EXPECT_EQ(format_number(kInf), "+Inf");
  EXPECT_EQ(format_number(-kInf), "-Inf");
  EXPECT_EQ(format_number(std::nan("")), "NaN");
  EXPECT_EQ(format_number(0.0), "0");
  EXPECT_EQ(format_number(0.0005), "0.0005");
  EXPECT_EQ(format_number(0.00025), "0.00025");
  EXPECT_EQ(format_number(0.0001), "0.0001");
  EXPECT_EQ(format_number(1.0), "1");
  EXPECT_EQ(format_number(100.0), "100");
  EXPECT_EQ(format_number(-2.5), "-2.5");
  EXPECT_EQ(format_number(1e-5), "1e-05");
  EXPECT_EQ(format_number(1.5e20), "1.5e+20");
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> exponent(-12.0, 18.0);
  for (int i = 0; i < 2000; ++i) {
    const double x = std::pow(10.0, exponent(rng)) * (i % 2 == 0 ? 1.0 : -1.0);
    const std::string s = format_number(x);
    EXPECT_EQ(std::strtod(s.c_str(), nullptr), x) << s;  // round trip
    EXPECT_TRUE(std::regex_match("m " + s, std::regex(R"(m [+-]?[0-9.]+(e[+-][0-9]+)?)"))) << s;
  }
}

TEST(PrometheusText, EscapesLabelValuesAndHelp) {
  EXPECT_EQ(escape_label_value(R"(a\b"c)"
                               "\nd"),
            R"(a\\b\"c\nd)");
  EXPECT_EQ(escape_help("a\\b\"c\nd"), R"(a\\b"c\nd)");
  PrometheusText w;
  w.family("x_total", "Line one\nline two \\ end", MetricType::kCounter);
  w.sample("x_total", {{"path", "C:\\dir\n\"q\""}, {"b", ""}}, std::uint64_t{3});
  EXPECT_EQ(w.text(),
            "# HELP x_total Line one\\nline two \\\\ end\n"
            "# TYPE x_total counter\n"
            "x_total{path=\"C:\\\\dir\\n\\\"q\\\"\",b=\"\"} 3\n");
  EXPECT_TRUE(grammar_violations(w.text()).empty());
}

TEST(PrometheusText, NamesAreValidated) {
  EXPECT_TRUE(is_valid_metric_name("hitch_loop:rate_5m"));
  EXPECT_FALSE(is_valid_metric_name("9lives"));
  EXPECT_FALSE(is_valid_metric_name("a-b"));
  EXPECT_FALSE(is_valid_metric_name(""));
  EXPECT_TRUE(is_valid_label_name("agent"));
  EXPECT_FALSE(is_valid_label_name("__name__"));
  EXPECT_FALSE(is_valid_label_name("a:b"));
}

TEST(PrometheusText, HistogramIsCumulativeWithInfEqualToCount) {
  PrometheusText w;
  const std::array<double, 3> bounds = {0.001, 0.01, 0.1};
  const std::array<std::uint64_t, 4> counts = {2, 0, 3, 4};
  w.family("d_seconds", "A duration.", MetricType::kHistogram);
  w.histogram("d_seconds", {{"agent", "a"}}, bounds, counts, 1.5);
  w.histogram("d_seconds", {}, bounds, counts, kInf);
  EXPECT_EQ(w.text(),
            "# HELP d_seconds A duration.\n"
            "# TYPE d_seconds histogram\n"
            "d_seconds_bucket{agent=\"a\",le=\"0.001\"} 2\n"
            "d_seconds_bucket{agent=\"a\",le=\"0.01\"} 2\n"
            "d_seconds_bucket{agent=\"a\",le=\"0.1\"} 5\n"
            "d_seconds_bucket{agent=\"a\",le=\"+Inf\"} 9\n"
            "d_seconds_sum{agent=\"a\"} 1.5\n"
            "d_seconds_count{agent=\"a\"} 9\n"
            "d_seconds_bucket{le=\"0.001\"} 2\n"
            "d_seconds_bucket{le=\"0.01\"} 2\n"
            "d_seconds_bucket{le=\"0.1\"} 5\n"
            "d_seconds_bucket{le=\"+Inf\"} 9\n"
            "d_seconds_sum +Inf\n"
            "d_seconds_count 9\n");
  EXPECT_TRUE(grammar_violations(w.text()).empty());
  EXPECT_EQ(check_histograms(w.text()), 2);
}

// --- ServiceMetrics --------------------------------------------------------------------------

TEST(ServiceMetrics, EveryLineFollowsTheExpositionGrammarAndEveryFamilyItsRules) {
  ServiceMetrics m;
  // Before any sample: the families are there, the latest-sample gauges have no samples.
  const std::string empty = m.render(make_inputs());
  EXPECT_TRUE(grammar_violations(empty).empty());
  check_families(empty);
  EXPECT_FALSE(value_of(empty, "hitch_mode{mode=\"off\"}").has_value());
  EXPECT_EQ(check_histograms(empty), 5);  // the agents' appear once they report

  runtime::RuntimeEvent e;
  e.kind = runtime::EventKind::kFaultRaised;
  e.faults = runtime::fault::kBusOff;
  m.on_event(e);
  for (std::uint64_t i = 0; i < 50; ++i) m.on_sample(make_sample(i, 1e-5 * static_cast<double>(i)));
  runtime::SampleTelemetry odd = make_sample(50, kInf);  // not observed
  odd.tractor_error_m = std::nan("");
  odd.tractor_gnss_age_s = -kInf;
  odd.loop_duration_s = 7.0;  // above the top bound
  m.on_sample(odd);
  const std::string text = m.render(make_inputs());
  const std::vector<std::string> bad = grammar_violations(text);
  EXPECT_TRUE(bad.empty()) << "first bad line: " << (bad.empty() ? "" : bad.front());
  const auto families = check_families(text);
  for (const char* f : {"hitch_build_info",
                        "hitch_uptime_seconds",
                        "hitch_loop_samples_total",
                        "hitch_loop_overruns_total",
                        "hitch_telemetry_dropped_total",
                        "hitch_watchdog_trips_total",
                        "hitch_can_send_failures_total",
                        "hitch_can_receive_errors_total",
                        "hitch_loop_max_lateness_seconds",
                        "hitch_loop_lateness_seconds",
                        "hitch_loop_duration_seconds",
                        "hitch_gnss_to_command_seconds",
                        "hitch_estimator_preparation_seconds",
                        "hitch_estimator_feedback_seconds",
                        "hitch_solver_preparation_seconds",
                        "hitch_solver_feedback_seconds",
                        "hitch_solver_failures_total",
                        "hitch_solver_fallbacks_total",
                        "hitch_samples_total",
                        "hitch_events_total",
                        "hitch_faults_raised_total",
                        "hitch_mode",
                        "hitch_supervisor_state",
                        "hitch_fault_active",
                        "hitch_tracking_error_meters",
                        "hitch_sensor_age_seconds",
                        "hitch_can_frames_total",
                        "hitch_store_queue_depth",
                        "hitch_store_rows_written_total",
                        "hitch_store_rows_dropped_total",
                        "hitch_store_samples_ignored_total",
                        "hitch_store_batches_total",
                        "hitch_store_last_batch_seconds",
                        "hitch_store_degraded",
                        "hitch_store_degraded_episodes_total",
                        "hitch_http_connections_open",
                        "hitch_http_connections_accepted_total",
                        "hitch_http_requests_total",
                        "hitch_http_responses_total",
                        "hitch_http_rejections_total",
                        "hitch_http_websocket_upgrades_total",
                        "hitch_stream_clients",
                        "hitch_stream_messages_sent_total",
                        "hitch_stream_messages_dropped_total"}) {
    EXPECT_TRUE(families.contains(f)) << f;
  }
  EXPECT_EQ(families.size(), 44u);
  EXPECT_EQ(check_histograms(text), 5 + 2 * 2);  // + two agents x (preparation, feedback)
  EXPECT_EQ(value_of(text, "hitch_loop_lateness_seconds_count"), 50.0);
  EXPECT_EQ(value_of(text, "hitch_loop_duration_seconds_count"), 51.0);
  EXPECT_EQ(value_of(text, "hitch_loop_duration_seconds_bucket{le=\"1\"}"), 50.0);
  EXPECT_TRUE(has_line(text, "hitch_tracking_error_meters{body=\"tractor\"} NaN"));
  EXPECT_TRUE(has_line(text, "hitch_sensor_age_seconds{sensor=\"tractor_gnss\"} -Inf"));
}

TEST(ServiceMetrics, HistogramsCountKnownValuesAndSumThem) {
  ServiceMetrics m;
  double sum = 0.0;
  for (std::uint64_t i = 0; i < 3; ++i) {
    m.on_sample(make_sample(i, 0.0003));
    sum += 0.0003;
  }
  runtime::SampleTelemetry at_bound = make_sample(3, 0.001);  // le is inclusive
  at_bound.gnss_to_command_s = -1.0;                          // no fix yet: not observed
  at_bound.estimator_status = control::SolveStatus::kNotRun;  // estimator did not run
  m.on_sample(at_bound);
  sum += 0.001;
  const std::string text = m.render(make_inputs());
  EXPECT_TRUE(has_line(text, "hitch_loop_lateness_seconds_bucket{le=\"0.00025\"} 0"));
  EXPECT_TRUE(has_line(text, "hitch_loop_lateness_seconds_bucket{le=\"0.0005\"} 3"));
  EXPECT_TRUE(has_line(text, "hitch_loop_lateness_seconds_bucket{le=\"0.001\"} 4"));
  EXPECT_TRUE(has_line(text, "hitch_loop_lateness_seconds_bucket{le=\"+Inf\"} 4"));
  EXPECT_TRUE(has_line(text, "hitch_loop_lateness_seconds_count 4"));
  EXPECT_DOUBLE_EQ(*value_of(text, "hitch_loop_lateness_seconds_sum"), sum);
  EXPECT_EQ(value_of(text, "hitch_gnss_to_command_seconds_count"), 3.0);
  EXPECT_DOUBLE_EQ(*value_of(text, "hitch_gnss_to_command_seconds_sum"), 0.06 + 0.06 + 0.06);
  EXPECT_EQ(value_of(text, "hitch_gnss_to_command_seconds_bucket{le=\"0.05\"}"), 0.0);
  EXPECT_EQ(value_of(text, "hitch_gnss_to_command_seconds_bucket{le=\"0.1\"}"), 3.0);
  EXPECT_EQ(value_of(text, "hitch_estimator_preparation_seconds_count"), 3.0);
  EXPECT_EQ(value_of(text, "hitch_estimator_feedback_seconds_bucket{le=\"0.001\"}"), 3.0);
  EXPECT_EQ(value_of(text, "hitch_estimator_feedback_seconds_bucket{le=\"0.0005\"}"), 0.0);
  // Every bound of kHistogramBoundsS is written.
  for (const double b : kHistogramBoundsS) {
    EXPECT_TRUE(
        value_of(text, "hitch_loop_duration_seconds_bucket{le=\"" + format_number(b) + "\"}")
            .has_value())
        << b;
  }
  check_histograms(text);
}

TEST(ServiceMetrics, PerAgentSolverTimesFailuresAndFallbacks) {
  ServiceMetrics m;
  for (std::uint64_t i = 0; i < 4; ++i) m.on_sample(make_sample(i));
  runtime::SampleTelemetry bad = make_sample(4);
  bad.agents.items[1].status = control::SolveStatus::kMaxIterations;
  bad.agents.items[1].used_fallback = true;
  m.on_sample(bad);
  bad.agents.items[1].status = control::SolveStatus::kNumericalFailure;
  m.on_sample(bad);
  runtime::SampleTelemetry central = make_sample(6);
  central.mode = runtime::Mode::kCentralized;
  central.agents.count = 1;
  central.agents.items[0] = {};
  central.agents.items[0].agent = control::AgentId::kCentralized;
  central.agents.items[0].status = control::SolveStatus::kAcceptable;
  central.agents.items[0].preparation_s = 0.012;
  central.agents.items[0].feedback_s = 0.03;
  central.agents.items[1].agent = control::AgentId::kDistributedTrailer;  // beyond count
  m.on_sample(central);
  const std::string text = m.render(make_inputs());

  const std::string tractor = "{agent=\"decentralized-tractor\"";
  const std::string trailer = "{agent=\"decentralized-trailer\"";
  EXPECT_EQ(value_of(text, "hitch_solver_preparation_seconds_count" + tractor + "}"), 6.0);
  EXPECT_EQ(value_of(text, "hitch_solver_feedback_seconds_count" + trailer + "}"), 6.0);
  EXPECT_EQ(value_of(text, "hitch_solver_preparation_seconds_bucket" + trailer + ",le=\"0.0025\"}"),
            0.0);
  EXPECT_EQ(value_of(text, "hitch_solver_preparation_seconds_bucket" + trailer + ",le=\"0.005\"}"),
            6.0);
  EXPECT_DOUBLE_EQ(*value_of(text, "hitch_solver_preparation_seconds_sum" + tractor + "}"),
                   6 * 0.002);
  EXPECT_EQ(
      value_of(text, "hitch_solver_feedback_seconds_bucket{agent=\"centralized\",le=\"0.025\"}"),
      0.0);
  EXPECT_EQ(
      value_of(text, "hitch_solver_feedback_seconds_bucket{agent=\"centralized\",le=\"0.05\"}"),
      1.0);
  EXPECT_EQ(text.find("distributed-"), std::string::npos) << "agents never fed have no series";

  EXPECT_TRUE(has_line(text,
                       "hitch_solver_failures_total{agent=\"decentralized-trailer\","
                       "status=\"max_iterations\"} 1"));
  EXPECT_TRUE(has_line(text,
                       "hitch_solver_failures_total{agent=\"decentralized-trailer\","
                       "status=\"numerical_failure\"} 1"));
  EXPECT_EQ(text.find("status=\"converged\""), std::string::npos);
  EXPECT_EQ(text.find("status=\"acceptable\""), std::string::npos);
  EXPECT_TRUE(has_line(text, "hitch_solver_fallbacks_total" + trailer + "} 2"));
  EXPECT_TRUE(has_line(text, "hitch_solver_fallbacks_total" + tractor + "} 0"));
  EXPECT_TRUE(has_line(text, "hitch_solver_fallbacks_total{agent=\"centralized\"} 0"));

  EXPECT_TRUE(has_line(text, "hitch_samples_total{mode=\"decentralized\",state=\"engaged\"} 6"));
  EXPECT_TRUE(has_line(text, "hitch_samples_total{mode=\"centralized\",state=\"engaged\"} 1"));
  EXPECT_TRUE(has_line(text, "hitch_samples_total{mode=\"off\",state=\"standby\"} 0"));
  check_histograms(text);
}

TEST(ServiceMetrics, LatestSampleGauges) {
  ServiceMetrics m;
  m.on_sample(make_sample(0));
  runtime::SampleTelemetry t = make_sample(1);
  t.mode = runtime::Mode::kDistributed;
  t.state = runtime::SupervisorState::kSafeState;
  t.faults = runtime::fault::kTrailerGnssStale | runtime::fault::kSendFailure;
  t.tractor_error_m = 0.5;
  m.on_sample(t);
  const std::string text = m.render(make_inputs());
  EXPECT_TRUE(has_line(text, "hitch_mode{mode=\"distributed\"} 1"));
  for (const char* mode : {"off", "centralized", "decentralized"}) {
    EXPECT_TRUE(has_line(text, std::string("hitch_mode{mode=\"") + mode + "\"} 0")) << mode;
  }
  EXPECT_TRUE(has_line(text, "hitch_supervisor_state{state=\"safe_state\"} 1"));
  EXPECT_TRUE(has_line(text, "hitch_supervisor_state{state=\"engaged\"} 0"));
  EXPECT_TRUE(has_line(text, "hitch_fault_active{fault=\"trailer_gnss_stale\"} 1"));
  EXPECT_TRUE(has_line(text, "hitch_fault_active{fault=\"send_failure\"} 1"));
  EXPECT_TRUE(has_line(text, "hitch_fault_active{fault=\"bus_off\"} 0"));
  int fault_lines = 0, active = 0;
  for (const std::string& line : lines_of(text)) {
    if (!line.starts_with("hitch_fault_active{")) continue;
    ++fault_lines;
    active += line.ends_with(" 1") ? 1 : 0;
  }
  EXPECT_EQ(fault_lines, runtime::fault::kCount);
  EXPECT_EQ(active, 2);
  EXPECT_TRUE(has_line(text, "hitch_tracking_error_meters{body=\"tractor\"} 0.5"));
  EXPECT_TRUE(has_line(text, "hitch_tracking_error_meters{body=\"trailer\"} 0.25"));
  EXPECT_TRUE(has_line(text, "hitch_sensor_age_seconds{sensor=\"trailer_gnss\"} +Inf"));
  EXPECT_TRUE(has_line(text, "hitch_sensor_age_seconds{sensor=\"tractor_gnss\"} 0.05"));
  EXPECT_TRUE(has_line(text, "hitch_sensor_age_seconds{sensor=\"tractor_steer\"} 0.02"));
  EXPECT_TRUE(has_line(text, "hitch_sensor_age_seconds{sensor=\"trailer_feedback\"} 0.03"));
  EXPECT_TRUE(has_line(text, "hitch_can_frames_total{kind=\"received\"} 101"));  // the latest
  EXPECT_TRUE(has_line(text, "hitch_can_frames_total{kind=\"accepted\"} 91"));
  EXPECT_TRUE(has_line(text, "hitch_can_frames_total{kind=\"decode_error\"} 1"));
  EXPECT_TRUE(has_line(text, "hitch_can_frames_total{kind=\"e2e_checksum\"} 2"));
  EXPECT_TRUE(has_line(text, "hitch_can_frames_total{kind=\"e2e_repeated\"} 3"));
  EXPECT_TRUE(has_line(text, "hitch_can_frames_total{kind=\"e2e_stale\"} 4"));
  EXPECT_TRUE(has_line(text, "hitch_can_frames_total{kind=\"e2e_lost\"} 5"));
  EXPECT_TRUE(has_line(text, "hitch_can_frames_total{kind=\"ignored\"} 6"));
}

TEST(ServiceMetrics, EventsByKindAndRaisedFaultsByName) {
  ServiceMetrics m;
  runtime::RuntimeEvent e;
  e.kind = runtime::EventKind::kStarted;
  m.on_event(e);
  e.kind = runtime::EventKind::kFaultRaised;
  e.faults = runtime::fault::kTractorGnssStale | runtime::fault::kWatchdog;
  m.on_event(e);
  e.faults = runtime::fault::kWatchdog;
  m.on_event(e);
  e.kind = runtime::EventKind::kFaultCleared;  // clearing does not count as raised
  e.faults = runtime::fault::kBusOff;
  m.on_event(e);
  const std::string text = m.render(make_inputs());
  EXPECT_TRUE(has_line(text, "hitch_events_total{kind=\"started\"} 1"));
  EXPECT_TRUE(has_line(text, "hitch_events_total{kind=\"fault_raised\"} 2"));
  EXPECT_TRUE(has_line(text, "hitch_events_total{kind=\"fault_cleared\"} 1"));
  EXPECT_TRUE(has_line(text, "hitch_events_total{kind=\"stopped\"} 0"));
  EXPECT_TRUE(has_line(text, "hitch_faults_raised_total{fault=\"tractor_gnss_stale\"} 1"));
  EXPECT_TRUE(has_line(text, "hitch_faults_raised_total{fault=\"watchdog\"} 2"));
  EXPECT_TRUE(has_line(text, "hitch_faults_raised_total{fault=\"bus_off\"} 0"));
}

TEST(ServiceMetrics, RendersTheInputsSnapshotWithEscapedVersion) {
  ServiceMetrics m;
  MetricsInputs in = make_inputs();
  in.version = "1.0 \"dev\"\\x\ny";
  const std::string text = m.render(in);
  EXPECT_TRUE(has_line(text, R"(hitch_build_info{version="1.0 \"dev\"\\x\ny"} 1)"));
  EXPECT_TRUE(grammar_violations(text).empty());
  for (const char* line : {
           "hitch_uptime_seconds 12.5",
           "hitch_loop_samples_total 125",
           "hitch_loop_overruns_total 1",
           "hitch_telemetry_dropped_total{queue=\"telemetry\"} 7",
           "hitch_telemetry_dropped_total{queue=\"events\"} 8",
           "hitch_watchdog_trips_total 2",
           "hitch_can_send_failures_total 3",
           "hitch_can_receive_errors_total 4",
           "hitch_loop_max_lateness_seconds 0.0125",
           "hitch_store_queue_depth 17",
           "hitch_store_rows_written_total{kind=\"sample\"} 1000",
           "hitch_store_rows_written_total{kind=\"event\"} 10",
           "hitch_store_rows_dropped_total{kind=\"sample\"} 5",
           "hitch_store_rows_dropped_total{kind=\"event\"} 1",
           "hitch_store_samples_ignored_total 40",
           "hitch_store_batches_total 33",
           "hitch_store_last_batch_seconds 0.0025",
           "hitch_store_degraded 1",
           "hitch_store_degraded_episodes_total 1",
           "hitch_http_connections_open 2",
           "hitch_http_connections_accepted_total 9",
           "hitch_http_requests_total 20",
           "hitch_http_responses_total{class=\"2xx\"} 15",
           "hitch_http_responses_total{class=\"3xx\"} 0",
           "hitch_http_responses_total{class=\"4xx\"} 4",
           "hitch_http_responses_total{class=\"5xx\"} 1",
           "hitch_http_rejections_total{reason=\"host_refused\"} 3",
           "hitch_http_rejections_total{reason=\"too_many_connections\"} 1",
           "hitch_http_rejections_total{reason=\"header_too_large\"} 0",
           "hitch_http_websocket_upgrades_total 1",
           "hitch_stream_clients 1",
           "hitch_stream_messages_sent_total 500",
           "hitch_stream_messages_dropped_total 6",
       }) {
    EXPECT_TRUE(has_line(text, line)) << line;
  }
}

TEST(ServiceMetrics, FeedingAndRenderingConcurrentlyGivesConsistentSnapshots) {
  ServiceMetrics m;
  constexpr std::uint64_t kSamples = 20000;
  std::atomic<bool> done{false};
  std::thread feeder([&] {
    runtime::RuntimeEvent e;
    e.kind = runtime::EventKind::kFaultRaised;
    e.faults = runtime::fault::kE2eErrors;
    for (std::uint64_t i = 0; i < kSamples; ++i) {
      m.on_sample(make_sample(i, 1e-6 * static_cast<double>(i % 1000)));
      if (i % 100 == 0) m.on_event(e);
    }
    done = true;
  });
  int renders = 0;
  double last_count = 0.0;
  while (!done.load() || renders < 3) {
    const std::string text = m.render(make_inputs());
    ++renders;
    const double count = value_of(text, "hitch_loop_lateness_seconds_count").value_or(-1.0);
    const double samples =
        value_of(text, "hitch_samples_total{mode=\"decentralized\",state=\"engaged\"}")
            .value_or(-1.0);
    EXPECT_EQ(count, samples) << "one snapshot";
    EXPECT_EQ(value_of(text, "hitch_loop_lateness_seconds_bucket{le=\"+Inf\"}"), count);
    EXPECT_GE(count, last_count) << "counters never go back";
    last_count = count;
    if (renders % 50 == 0) {
      EXPECT_TRUE(grammar_violations(text).empty());
    }
  }
  feeder.join();
  const std::string text = m.render(make_inputs());
  EXPECT_EQ(value_of(text, "hitch_loop_lateness_seconds_count"), static_cast<double>(kSamples));
  EXPECT_EQ(value_of(text, "hitch_faults_raised_total{fault=\"e2e_errors\"}"), kSamples / 100.0);
  EXPECT_GE(renders, 3);
  check_histograms(text);
}

}  // namespace
}  // namespace hitch::app

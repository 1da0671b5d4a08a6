/// \file
/// The configuration of `hitch serve` (serve_config.hpp): the example files in deploy/ are the
/// defaults, TOML and JSON give the same configuration, every error names the key (and the value
/// or the file), no error and no dump contains a token, the command-line overrides and the
/// engage_at_start rule. HITCH_SOURCE_DIR is defined by tests/app/CMakeLists.txt.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cli.hpp"
#include "hitch/control/ocp/agent_ocps.hpp"
#include "serve_config.hpp"
#include "support/invalid_argument.hpp"

namespace {

namespace fs = std::filesystem;
using hitch::app::apply_serve_overrides;
using hitch::app::default_serve_config;
using hitch::app::HttpConfig;
using hitch::app::load_serve_config;
using hitch::app::serve_config_json;
using hitch::app::ServeConfig;
using hitch::app::ServeOverrides;
using hitch::testing::invalid_argument_message;

const fs::path kSource{HITCH_SOURCE_DIR};

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A fresh directory per test, removed at the end.
class ServeConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("hitch_serve_config_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Writes `text` to `name` in the test directory and returns its path.
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  /// The message of load_serve_config() on a TOML file with `text`.
  std::string toml_error(const std::string& text) const {
    const fs::path p = write("hitch.toml", text);
    return invalid_argument_message([&] { (void)load_serve_config(p); });
  }
  std::string json_error(const std::string& text) const {
    const fs::path p = write("hitch.json", text);
    return invalid_argument_message([&] { (void)load_serve_config(p); });
  }

  fs::path dir_;
};

/// Dotted names of the leaves of a JSON object ("loop.period_s").
void leaf_keys(const nlohmann::json& j, const std::string& prefix, std::set<std::string>& out) {
  for (const auto& [k, v] : j.items()) {
    const std::string name = prefix.empty() ? k : prefix + "." + k;
    if (v.is_object()) {
      leaf_keys(v, name, out);
    } else {
      out.insert(name);
    }
  }
}

std::set<std::string> schema_keys() {
  std::set<std::string> keys;
  leaf_keys(nlohmann::json::parse(serve_config_json(default_serve_config())), "", keys);
  return keys;
}

/// Keys of the example TOML by a line scan: `[section]` headers and `key = value` lines, also
/// commented-out ones (`# key = value`).
std::set<std::string> example_toml_keys(const std::string& text) {
  std::set<std::string> keys;
  std::istringstream in(text);
  std::string section;
  for (std::string line; std::getline(in, line);) {
    if (line.size() > 2 && line.front() == '[') {
      section = line.substr(1, line.find(']') - 1);
      continue;
    }
    std::string body = line.rfind("# ", 0) == 0 ? line.substr(2) : line;
    const auto eq = body.find(" = ");
    if (eq == std::string::npos || body.find(' ') < eq) continue;
    keys.insert(section + "." + body.substr(0, eq));
  }
  return keys;
}

TEST(ServeConfigDefaults, AreValidAndMatchTheStructs) {
  const ServeConfig c = default_serve_config();
  EXPECT_NO_THROW(hitch::app::validate_serve_config(c));
  EXPECT_EQ(serve_config_json(c), serve_config_json(ServeConfig{}));
  EXPECT_EQ(c.transport, "inproc");
  EXPECT_TRUE(c.runtime.engage_at_start);  // inproc: the simulation drives off by itself
  EXPECT_FALSE(c.engage_at_start_set);
  EXPECT_EQ(c.runtime.controller.horizon.dt_s, c.runtime.loop.period_s);
  EXPECT_EQ(c.runtime.estimator.sample_time_s, c.runtime.loop.period_s);
  EXPECT_EQ(c.http_listen, "127.0.0.1:8080");
  EXPECT_EQ(c.data_dir, "./data");
  EXPECT_EQ(c.agent_threads, hitch::app::kDefaultAgentThreads);
  const HttpConfig& h = c.http;
  EXPECT_TRUE(h.token.empty());
  EXPECT_TRUE(h.token_file.empty());
  EXPECT_TRUE(h.read_token.empty());
  EXPECT_FALSE(h.open_reads);
  EXPECT_EQ(h.static_dir, "auto");
  EXPECT_TRUE(h.allowed_origins.empty());
  EXPECT_TRUE(h.allowed_hosts.empty());
  EXPECT_EQ(h.threads, 2);
  EXPECT_EQ(h.max_body_bytes, 4U << 20);
  EXPECT_EQ(h.max_connections, 64U);
  EXPECT_EQ(h.stream_rate_hz, 10.0);
  EXPECT_EQ(h.stream_queue_capacity, 32U);
}

TEST(ServeConfigExamples, TomlIsExactlyTheDefaults) {
  const ServeConfig d = default_serve_config();
  const ServeConfig c = load_serve_config(kSource / "deploy/hitch.example.toml");
  // The important fields one by one (so a failure says which), then everything via the dump.
  const auto& r = c.runtime;
  const auto& rd = d.runtime;
  EXPECT_EQ(r.initial_mode, rd.initial_mode);
  EXPECT_EQ(r.engage_at_start, rd.engage_at_start);
  EXPECT_FALSE(c.engage_at_start_set);  // commented out on purpose in the example
  EXPECT_EQ(r.speed_mps, rd.speed_mps);
  EXPECT_EQ(r.controller.horizon.horizon_steps, rd.controller.horizon.horizon_steps);
  EXPECT_EQ(r.controller.horizon.integrator_substeps, rd.controller.horizon.integrator_substeps);
  EXPECT_EQ(r.controller.solver, rd.controller.solver);
  EXPECT_EQ(r.controller.rti.qp, rd.controller.rti.qp);
  EXPECT_EQ(r.controller.rti.max_qp_iterations, rd.controller.rti.max_qp_iterations);
  EXPECT_EQ(r.controller.weights.centralized_q, rd.controller.weights.centralized_q);
  EXPECT_EQ(r.controller.weights.centralized_r, rd.controller.weights.centralized_r);
  EXPECT_EQ(r.controller.weights.tractor_r, rd.controller.weights.tractor_r);
  EXPECT_EQ(r.controller.weights.rho_trailer, rd.controller.weights.rho_trailer);
  EXPECT_EQ(r.controller.limits.tractor_max_rad, rd.controller.limits.tractor_max_rad);  // exact
  EXPECT_EQ(r.controller.limits.trailer_max_rad, rd.controller.limits.trailer_max_rad);
  EXPECT_EQ(r.estimator.horizon_samples, rd.estimator.horizon_samples);
  EXPECT_EQ(r.estimator.solver, rd.estimator.solver);
  EXPECT_EQ(r.estimator.tractor_gnss_sigma_m, rd.estimator.tractor_gnss_sigma_m);
  EXPECT_EQ(r.estimator.yaw_noise_sigma_rad, rd.estimator.yaw_noise_sigma_rad);
  EXPECT_EQ(r.estimator.slip_min, rd.estimator.slip_min);
  EXPECT_EQ(r.estimator.slip_max, rd.estimator.slip_max);
  EXPECT_EQ(r.estimator.prior_yaw_sigma_rad, rd.estimator.prior_yaw_sigma_rad);
  EXPECT_EQ(r.estimator.slip_walk_sigma.kappa, rd.estimator.slip_walk_sigma.kappa);
  EXPECT_EQ(r.loop.period_s, rd.loop.period_s);
  EXPECT_EQ(r.loop.telemetry_capacity, rd.loop.telemetry_capacity);
  EXPECT_EQ(r.supervisor.max_gnss_age_s, rd.supervisor.max_gnss_age_s);
  EXPECT_EQ(r.supervisor.watchdog_timeout_s, rd.supervisor.watchdog_timeout_s);
  EXPECT_EQ(r.supervisor.max_fallback_samples, rd.supervisor.max_fallback_samples);
  EXPECT_EQ(r.field_origin.latitude_deg, rd.field_origin.latitude_deg);
  EXPECT_EQ(r.field_origin.longitude_deg, rd.field_origin.longitude_deg);
  EXPECT_EQ(r.field_origin.height_m, rd.field_origin.height_m);
  EXPECT_EQ(r.addresses.controller, rd.addresses.controller);
  EXPECT_EQ(r.addresses.tractor_gnss, rd.addresses.tractor_gnss);
  EXPECT_EQ(r.addresses.trailer_gnss, rd.addresses.trailer_gnss);
  EXPECT_EQ(r.tractor_angle_source, rd.tractor_angle_source);
  EXPECT_EQ(c.transport, d.transport);
  EXPECT_EQ(c.scenario, d.scenario);
  EXPECT_EQ(c.seed, d.seed);
  EXPECT_EQ(c.http_listen, d.http_listen);
  EXPECT_EQ(c.data_dir, d.data_dir);
  EXPECT_EQ(c.log_level, d.log_level);
  EXPECT_EQ(c.agent_threads, d.agent_threads);
  EXPECT_EQ(c.http.token, d.http.token);
  EXPECT_EQ(c.http.token_file, d.http.token_file);
  EXPECT_EQ(c.http.read_token, d.http.read_token);
  EXPECT_EQ(c.http.open_reads, d.http.open_reads);
  EXPECT_EQ(c.http.static_dir, d.http.static_dir);
  EXPECT_EQ(c.http.allowed_origins, d.http.allowed_origins);
  EXPECT_EQ(c.http.allowed_hosts, d.http.allowed_hosts);
  EXPECT_EQ(c.http.threads, d.http.threads);
  EXPECT_EQ(c.http.max_body_bytes, d.http.max_body_bytes);
  EXPECT_EQ(c.http.max_connections, d.http.max_connections);
  EXPECT_EQ(c.http.stream_rate_hz, d.http.stream_rate_hz);
  EXPECT_EQ(c.http.stream_queue_capacity, d.http.stream_queue_capacity);
  EXPECT_EQ(serve_config_json(c), serve_config_json(d));
}

TEST(ServeConfigExamples, JsonIsTheSameAsToml) {
  const ServeConfig t = load_serve_config(kSource / "deploy/hitch.example.toml");
  const ServeConfig j = load_serve_config(kSource / "deploy/hitch.example.json");
  EXPECT_EQ(j.runtime.addresses.controller, t.runtime.addresses.controller);
  EXPECT_EQ(j.runtime.controller.limits.tractor_max_rad,
            t.runtime.controller.limits.tractor_max_rad);
  EXPECT_EQ(j.engage_at_start_set, t.engage_at_start_set);
  EXPECT_EQ(serve_config_json(j), serve_config_json(t));
}

TEST(ServeConfigExamples, PaperWeightsFileSetsThePapersWeightsAndNothingElse) {
  const ServeConfig c = load_serve_config(kSource / "deploy/tuning/paper-weights.toml");
  ServeConfig expected = default_serve_config();
  expected.runtime.controller.weights = hitch::control::paper_weights();
  EXPECT_EQ(serve_config_json(c), serve_config_json(expected));
  EXPECT_NE(serve_config_json(c), serve_config_json(default_serve_config()));
}

TEST(ServeConfigExamples, ListEveryKeyAndTheDocsDescribeIt) {
  const std::set<std::string> keys = schema_keys();
  EXPECT_EQ(example_toml_keys(read_text(kSource / "deploy/hitch.example.toml")), keys);

  // The JSON example omits guidance.engage_at_start (JSON has no comments; see the TOML).
  std::set<std::string> json_keys;
  leaf_keys(nlohmann::json::parse(read_text(kSource / "deploy/hitch.example.json")), "", json_keys);
  json_keys.insert("guidance.engage_at_start");
  EXPECT_EQ(json_keys, keys);

  const std::string docs = read_text(kSource / "docs/configuration.md");
  for (const std::string& k : keys) {
    EXPECT_NE(docs.find("`" + k + "`"), std::string::npos) << k << " is not in configuration.md";
  }
}

TEST_F(ServeConfigTest, TomlAndJsonGiveTheSameNonDefaultConfig) {
  const fs::path toml = write("a.toml", R"(
[guidance]
initial_mode = "distributed"
engage_at_start = false
speed_mps = 1.5
[controller]
horizon_steps = 20
solver = "ipopt"
agent_threads = 2
[controller.weights]
tractor_q = [2, 2.5, 0]
[controller.limits]
tractor_max_deg = 30
[estimator]
steer_hold = "zero-order"
[estimator.slip_walk_sigma]
eta = 0.001
[loop]
period_s = 0.05
[vehicle]
transport = "udp://127.0.0.1:20000"
[vehicle.addresses]
controller = 0x90
[simulation]
seed = 0x10
[log]
level = "debug"
)");
  const fs::path json = write("a.json", R"({
  "guidance": {"initial_mode": "distributed", "engage_at_start": false, "speed_mps": 1.5},
  "controller": {"horizon_steps": 20, "solver": "ipopt", "agent_threads": 2,
                 "weights": {"tractor_q": [2, 2.5, 0]}, "limits": {"tractor_max_deg": 30}},
  "estimator": {"steer_hold": "zero-order", "slip_walk_sigma": {"eta": 0.001}},
  "loop": {"period_s": 0.05},
  "vehicle": {"transport": "udp://127.0.0.1:20000", "addresses": {"controller": 144}},
  "simulation": {"seed": 16},
  "log": {"level": "debug"}
})");
  const ServeConfig t = load_serve_config(toml);
  const ServeConfig j = load_serve_config(json);
  EXPECT_EQ(serve_config_json(t), serve_config_json(j));
  EXPECT_EQ(t.runtime.initial_mode, hitch::runtime::Mode::kDistributed);
  EXPECT_EQ(t.runtime.speed_mps, 1.5);
  EXPECT_EQ(t.runtime.controller.solver, hitch::control::SolverKind::kIpopt);
  EXPECT_EQ(t.runtime.controller.weights.tractor_q[1], 2.5);
  EXPECT_DOUBLE_EQ(t.runtime.controller.limits.tractor_max_rad, hitch::control::deg_to_rad(30));
  EXPECT_EQ(t.runtime.estimator.steer_hold, hitch::control::MheSteerHold::kZeroOrder);
  EXPECT_EQ(t.runtime.estimator.slip_walk_sigma.eta, 0.001);
  EXPECT_EQ(t.runtime.loop.period_s, 0.05);
  EXPECT_EQ(t.runtime.controller.horizon.dt_s, 0.05);  // follows the loop period
  EXPECT_EQ(t.runtime.estimator.sample_time_s, 0.05);
  EXPECT_EQ(t.runtime.addresses.controller, 0x90);
  EXPECT_EQ(t.seed, 16U);
  EXPECT_EQ(t.agent_threads, 2);
  EXPECT_EQ(t.log_level, "debug");
  EXPECT_TRUE(t.engage_at_start_set);
  EXPECT_FALSE(t.runtime.engage_at_start);
}

TEST_F(ServeConfigTest, TheDumpLoadsBackUnchanged) {
  ServeConfig c = load_serve_config(write("b.toml", R"(
[controller.limits]
tractor_max_deg = 33.3
[vehicle]
transport = "can0"
[vehicle.field_origin]
latitude_deg = -33.9
longitude_deg = 151.2
)"));
  const std::string dump = serve_config_json(c);
  const ServeConfig back = load_serve_config(write("b.json", dump));
  EXPECT_EQ(serve_config_json(back), dump);
  EXPECT_NEAR(back.runtime.controller.limits.tractor_max_rad,
              c.runtime.controller.limits.tractor_max_rad, 1e-12);
}

TEST_F(ServeConfigTest, AnEmptyFileGivesTheDefaults) {
  EXPECT_EQ(serve_config_json(load_serve_config(write("e.toml", ""))),
            serve_config_json(default_serve_config()));
  EXPECT_EQ(serve_config_json(load_serve_config(write("e.json", "{}"))),
            serve_config_json(default_serve_config()));
}

TEST_F(ServeConfigTest, UnknownKeysAndSectionsNameTheDottedKey) {
  const std::string typo = toml_error("[loop]\nperiod_s = 0.1\nperod_s = 0.2\n");
  EXPECT_NE(typo.find("config: unknown key 'loop.perod_s' in "), std::string::npos) << typo;
  EXPECT_NE(typo.find("hitch.toml (line 3)"), std::string::npos) << typo;

  const std::string nested = toml_error("[controller.weights]\ntractor_rr = 1\n");
  EXPECT_NE(nested.find("unknown key 'controller.weights.tractor_rr'"), std::string::npos)
      << nested;

  const std::string section = toml_error("[lop]\nperiod_s = 0.1\n");
  EXPECT_NE(section.find("unknown section 'lop'"), std::string::npos) << section;

  const std::string top = toml_error("period_s = 0.1\n");
  EXPECT_NE(top.find("unknown key 'period_s'"), std::string::npos) << top;

  const std::string json = json_error(R"({"supervisor": {"max_gnss_age": 0.3}})");
  EXPECT_NE(json.find("unknown key 'supervisor.max_gnss_age' in "), std::string::npos) << json;
  EXPECT_NE(json.find("hitch.json"), std::string::npos) << json;
}

TEST_F(ServeConfigTest, WrongTypesNameTheKeyAndTheValue) {
  const std::string str = toml_error("[loop]\nperiod_s = \"0.1\"\n");
  EXPECT_NE(str.find("config: loop.period_s must be a number (got string \"0.1\")"),
            std::string::npos)
      << str;
  const std::string frac = toml_error("[controller]\nhorizon_steps = 30.5\n");
  EXPECT_NE(frac.find("controller.horizon_steps must be an integer (got 30.5)"), std::string::npos)
      << frac;
  const std::string flag = json_error(R"({"loop": {"align_to_gnss": "yes"}})");
  EXPECT_NE(flag.find("loop.align_to_gnss must be true or false (got string \"yes\")"),
            std::string::npos)
      << flag;
  const std::string table = toml_error("loop = 3\n");
  EXPECT_NE(table.find("config: loop must be a table"), std::string::npos) << table;
  const std::string array = toml_error("[controller.weights]\ntractor_q = [1, 1]\n");
  EXPECT_NE(array.find("controller.weights.tractor_q must be an array of 3 numbers (got an "
                       "array of 2)"),
            std::string::npos)
      << array;
  const std::string text = json_error(R"({"vehicle": {"transport": 5}})");
  EXPECT_NE(text.find("vehicle.transport must be a string (got 5)"), std::string::npos) << text;
  const std::string null = json_error(R"({"http": {"listen": null}})");
  EXPECT_NE(null.find("http.listen must be a string (got null)"), std::string::npos) << null;
}

TEST_F(ServeConfigTest, OutOfRangeValuesNameTheKeyAndTheValue) {
  const std::string period = toml_error("[loop]\nperiod_s = 2\n");
  EXPECT_NE(period.find("config: loop.period_s must be in (0.01, 1] (got 2)"), std::string::npos)
      << period;
  const std::string nan = toml_error("[guidance]\nspeed_mps = nan\n");
  EXPECT_NE(nan.find("guidance.speed_mps must be in (0, 10] (got nan)"), std::string::npos) << nan;
  const std::string element = toml_error("[controller.weights]\ntractor_s = [1, -1, 0]\n");
  EXPECT_NE(element.find("controller.weights.tractor_s[1] must be finite and >= 0 (got -1)"),
            std::string::npos)
      << element;
  const std::string address = toml_error("[vehicle.addresses]\ntrailer_gnss = 0xFE\n");
  EXPECT_NE(address.find("vehicle.addresses.trailer_gnss must be an integer in [0, 253] (got "
                         "254)"),
            std::string::npos)
      << address;
  const std::string threads = toml_error("[controller]\nagent_threads = 3\n");
  EXPECT_NE(threads.find("controller.agent_threads must be an integer in [1, 2] (got 3)"),
            std::string::npos)
      << threads;
  const std::string deg = toml_error("[controller.limits]\ntrailer_max_deg = 90\n");
  EXPECT_NE(deg.find("controller.limits.trailer_max_deg must be in (0, 90) (got 90)"),
            std::string::npos)
      << deg;
  const std::string big = json_error(R"({"simulation": {"seed": 18446744073709551615}})");
  EXPECT_NE(big.find("simulation.seed must be an integer >= 0 (got 18446744073709551615)"),
            std::string::npos)
      << big;
  const std::string negative = json_error(R"({"simulation": {"seed": -1}})");
  EXPECT_NE(negative.find("simulation.seed must be an integer >= 0 (got -1)"), std::string::npos)
      << negative;
}

TEST_F(ServeConfigTest, CombinationsNameBothKeysAndValues) {
  const std::string phase = toml_error("[loop]\nperiod_s = 0.05\ngnss_phase_s = 0.06\n");
  EXPECT_EQ(phase.rfind("config: loop.gnss_phase_s (0.06) must be < loop.period_s (0.05) in ", 0),
            0U)
      << phase;
  EXPECT_NE(phase.find("hitch.toml"), std::string::npos) << phase;
  const std::string step = toml_error("[loop]\nphase_step_s = 0.02\n");
  EXPECT_EQ(step.rfind("config: loop.phase_step_s (0.02) must be <= loop.period_s / 10", 0), 0U)
      << step;
  const std::string watchdog = toml_error("[supervisor]\nwatchdog_timeout_s = 0.1\n");
  EXPECT_EQ(
      watchdog.rfind("config: supervisor.watchdog_timeout_s (0.1) must be > loop.period_s", 0), 0U)
      << watchdog;
  const std::string slip = toml_error("[estimator]\nslip_min = 1.0\nslip_max = 0.9\n");
  EXPECT_EQ(slip.rfind("config: estimator.slip_max (0.9) must be > estimator.slip_min (1)", 0), 0U)
      << slip;
  const std::string tol = toml_error("[controller.ipopt]\nacceptable_tolerance = 1e-9\n");
  EXPECT_EQ(tol.rfind("config: controller.ipopt.acceptable_tolerance (1e-09) must be >= "
                      "controller.ipopt.tolerance (1e-08)",
                      0),
            0U)
      << tol;
}

TEST_F(ServeConfigTest, BadNamesListTheKnownOnes) {
  const std::string mode = toml_error("[guidance]\ninitial_mode = \"central\"\n");
  EXPECT_NE(mode.find("guidance.initial_mode must be one of off, centralized, decentralized, "
                      "distributed (got string \"central\")"),
            std::string::npos)
      << mode;
  const std::string solver = toml_error("[controller]\nsolver = \"osqp\"\n");
  EXPECT_NE(solver.find("controller.solver must be one of rti, ipopt"), std::string::npos)
      << solver;
  const std::string source = toml_error("[vehicle]\ntractor_angle_source = \"gyro\"\n");
  EXPECT_NE(source.find("vehicle.tractor_angle_source must be one of machine-info, angle-sensor"),
            std::string::npos)
      << source;
  const std::string scenario = toml_error("[simulation]\nscenario = \"mud\"\n");
  EXPECT_NE(scenario.find("simulation.scenario: unknown scenario 'mud'"), std::string::npos)
      << scenario;
  const std::string level = toml_error("[log]\nlevel = \"verbose\"\n");
  EXPECT_NE(level.find("log.level: unknown level 'verbose'"), std::string::npos) << level;
}

TEST_F(ServeConfigTest, BusAddressesMustBeDistinct) {
  const std::string e = toml_error("[vehicle.addresses]\ntrailer_gnss = 0x1C\n");
  EXPECT_NE(e.find("vehicle.addresses.tractor_gnss and vehicle.addresses.trailer_gnss are both "
                   "28 (0x1C)"),
            std::string::npos)
      << e;
}

TEST_F(ServeConfigTest, TransportAndHttpAddressesAreParsed) {
  const std::string uri = toml_error("[vehicle]\ntransport = \"tcp://1.2.3.4:5\"\n");
  EXPECT_EQ(uri.rfind("config: vehicle.transport: transport 'tcp://1.2.3.4:5'", 0), 0U) << uri;
  EXPECT_NE(uri.find("(line 2)"), std::string::npos) << uri;
  const std::string http = toml_error("[http]\nlisten = \"localhost\"\n");
  EXPECT_NE(http.find("http.listen: 'localhost' needs the form HOST:PORT"), std::string::npos)
      << http;
  const std::string dir = toml_error("[data]\ndir = \"\"\n");
  EXPECT_NE(dir.find("data.dir: must not be empty"), std::string::npos) << dir;
}

// ---- [http] and [stream] ----------------------------------------------------------------------

constexpr const char* kToken = "Op3rator-T0ken-0123456789abcdef";  // 30 characters
constexpr const char* kReadToken = "Re4d-only-T0ken-fedcba9876543210";

TEST_F(ServeConfigTest, HttpAndStreamKeysParseInTomlAndJson) {
  const fs::path toml = write("h.toml", std::string(R"(
[loop]
period_s = 0.05
[http]
listen = "0.0.0.0:9090"
token = ")") + kToken + R"("
token_file = "/var/lib/hitch/token"
read_token = ")" + kReadToken + R"("
open_reads = true
static_dir = "/usr/share/hitch/web"
allowed_origins = ["http://tablet.local:8080", "https://[::1]", "https://fleet.example.com"]
allowed_hosts = ["tractor-7.local:8080", "*"]
threads = 4
max_body_bytes = 1024
max_connections = 1024
[stream]
rate_hz = 20
queue_capacity = 4096
)");
  const fs::path json = write("h.json", std::string(R"({
  "loop": {"period_s": 0.05},
  "http": {"listen": "0.0.0.0:9090", "token": ")") +
                                            kToken + R"(",
           "token_file": "/var/lib/hitch/token", "read_token": ")" +
                                            kReadToken + R"(",
           "open_reads": true, "static_dir": "/usr/share/hitch/web",
           "allowed_origins": ["http://tablet.local:8080", "https://[::1]",
                               "https://fleet.example.com"],
           "allowed_hosts": ["tractor-7.local:8080", "*"],
           "threads": 4, "max_body_bytes": 1024, "max_connections": 1024},
  "stream": {"rate_hz": 20.0, "queue_capacity": 4096}
})");
  for (const fs::path& file : {toml, json}) {
    SCOPED_TRACE(file.string());
    const ServeConfig c = load_serve_config(file);
    const HttpConfig& h = c.http;
    EXPECT_EQ(c.http_listen, "0.0.0.0:9090");
    EXPECT_EQ(h.token, kToken);
    EXPECT_EQ(h.token_file, "/var/lib/hitch/token");
    EXPECT_EQ(h.read_token, kReadToken);
    EXPECT_TRUE(h.open_reads);
    EXPECT_EQ(h.static_dir, "/usr/share/hitch/web");
    EXPECT_EQ(h.allowed_origins,
              (std::vector<std::string>{"http://tablet.local:8080", "https://[::1]",
                                        "https://fleet.example.com"}));
    EXPECT_EQ(h.allowed_hosts, (std::vector<std::string>{"tractor-7.local:8080", "*"}));
    EXPECT_EQ(h.threads, 4);
    EXPECT_EQ(h.max_body_bytes, 1024U);
    EXPECT_EQ(h.max_connections, 1024U);
    EXPECT_EQ(h.stream_rate_hz, 20.0);  // = 1 / 0.05, the bound itself
    EXPECT_EQ(h.stream_queue_capacity, 4096U);
  }
  EXPECT_EQ(serve_config_json(load_serve_config(toml)), serve_config_json(load_serve_config(json)));
}

TEST_F(ServeConfigTest, HttpDumpListsEveryKeyAndHidesTheTokens) {
  ServeConfig c = default_serve_config();
  c.http.token = kToken;
  c.http.read_token = kReadToken;
  c.http.allowed_hosts = {"a.local"};
  const std::string dump = serve_config_json(c);
  EXPECT_EQ(dump.find(kToken), std::string::npos) << dump;
  EXPECT_EQ(dump.find(kReadToken), std::string::npos) << dump;
  const auto j = nlohmann::ordered_json::parse(dump);
  EXPECT_EQ(j["http"]["token"], "***");
  EXPECT_EQ(j["http"]["read_token"], "***");
  EXPECT_EQ(j["http"]["allowed_hosts"], nlohmann::json::array({"a.local"}));
  // File order: listen first, the other [http] keys after it, [stream] right after [http].
  std::vector<std::string> http_keys;
  for (const auto& [k, v] : j["http"].items()) http_keys.push_back(k);
  EXPECT_EQ(http_keys,
            (std::vector<std::string>{"listen", "token", "token_file", "read_token", "open_reads",
                                      "static_dir", "allowed_origins", "allowed_hosts", "threads",
                                      "max_body_bytes", "max_connections"}));
  std::vector<std::string> sections;
  for (const auto& [k, v] : j.items()) sections.push_back(k);
  const auto http = std::find(sections.begin(), sections.end(), "http");
  ASSERT_NE(http, sections.end());
  ASSERT_NE(http + 1, sections.end());
  EXPECT_EQ(*(http + 1), "stream");

  // Loading the dump back asks for the tokens, without printing anything of them.
  const std::string back = json_error(dump);
  EXPECT_NE(back.find("config: http.token is \"***\", the placeholder of a configuration dump"),
            std::string::npos)
      << back;
  // Empty tokens are written as they are, so the defaults round-trip (TheDumpLoadsBackUnchanged).
  const auto d = nlohmann::json::parse(serve_config_json(default_serve_config()));
  EXPECT_EQ(d["http"]["token"], "");
  EXPECT_EQ(d["http"]["read_token"], "");
}

TEST_F(ServeConfigTest, TokensAreNeverInAMessage) {
  // Each value is a bad token that contains "s3cr3t"; no message may show any of it.
  const std::vector<std::pair<std::string, std::size_t>> bad{
      {"s3cr3t", 6},
      {"s3cr3t with spaces inside", 25},
      {"s3cr3t\\ttab-and-more-text", 24},  // the escape \t in the file: a tab in the value
      {"s3cr3t-" + std::string(250, 'x'), 257},
      {"s3cr3t-\u00e9-non-ascii-text", 24},  // UTF-8: the e-acute is two bytes
  };
  for (const char* key : {"token", "read_token"}) {
    for (const auto& [value, length] : bad) {
      SCOPED_TRACE(std::string(key) + " = " + value);
      const std::string expected = "config: http." + std::string(key) +
                                   " must be 16 to 256 printable characters without spaces (got " +
                                   std::to_string(length) + " characters)";
      const std::string t = toml_error("[http]\n" + std::string(key) + " = \"" + value + "\"\n");
      EXPECT_EQ(t.rfind(expected + " in ", 0), 0U) << t;
      EXPECT_NE(t.find("(line 2)"), std::string::npos) << t;
      EXPECT_EQ(t.find("s3cr3t"), std::string::npos) << t;
      const std::string j =
          json_error(R"({"http": {")" + std::string(key) + R"(": ")" + value + R"("}})");
      EXPECT_EQ(j.rfind(expected + " in ", 0), 0U) << j;
      EXPECT_EQ(j.find("s3cr3t"), std::string::npos) << j;
    }
    // A wrong type shows the type, not the value.
    const std::string number = toml_error("[http]\n" + std::string(key) + " = 73173173173\n");
    EXPECT_NE(number.find("http." + std::string(key) + " must be a string (got an integer)"),
              std::string::npos)
        << number;
    EXPECT_EQ(number.find("73173173173"), std::string::npos) << number;
  }
  // The same token twice: refused, neither printed.
  const std::string same = toml_error("[http]\ntoken = \"" + std::string(kToken) +
                                      "\"\nread_token = \"" + kToken + "\"\n");
  EXPECT_EQ(same.rfind("config: http.read_token must differ from http.token", 0), 0U) << same;
  EXPECT_EQ(same.find(kToken), std::string::npos) << same;
  // A JSON syntax error inside a token (a raw tab): nlohmann's "last read" quote is dropped.
  const std::string syntax = json_error("{\"http\": {\"token\": \"s3cr3t-abc\tdefghijklmnop\"}}");
  EXPECT_NE(syntax.find("parse error"), std::string::npos) << syntax;
  EXPECT_EQ(syntax.find("s3cr3t"), std::string::npos) << syntax;
  // The same checks on a ServeConfig built in code.
  ServeConfig c = default_serve_config();
  c.http.token = "s3cr3t short";
  const std::string code = invalid_argument_message([&] { hitch::app::validate_serve_config(c); });
  EXPECT_EQ(code,
            "config: http.token must be 16 to 256 printable characters without spaces (got 12 "
            "characters)");
  c.http.token = kToken;
  c.http.read_token = kToken;
  EXPECT_EQ(invalid_argument_message([&] {
              hitch::app::validate_serve_config(c);
            }).rfind("config: http.read_token must differ from http.token", 0),
            0U);
  // And the start-up summary says where the token comes from, never what it is.
  c.http.read_token = kReadToken;
  const std::string summary = hitch::app::describe(c);
  EXPECT_EQ(summary.find(kToken), std::string::npos) << summary;
  EXPECT_EQ(summary.find(kReadToken), std::string::npos) << summary;
  EXPECT_NE(summary.find("token from config"), std::string::npos) << summary;
  EXPECT_NE(summary.find("read-only token set"), std::string::npos) << summary;
}

TEST_F(ServeConfigTest, HttpValidationErrorsNameTheKey) {
  struct Case {
    std::string toml;      // the [http] or [stream] lines
    std::string expected;  // the start of the message, after "config: "
  };
  const std::vector<Case> cases{
      {"[http]\nopen_reads = \"yes\"", "http.open_reads must be true or false (got string"},
      {"[http]\ntoken_file = 3", "http.token_file must be a string (got 3)"},
      {"[http]\nstatic_dir = false", "http.static_dir must be a string (got false)"},
      {"[http]\nallowed_origins = \"http://a\"",
       "http.allowed_origins must be an array of strings (got string \"http://a\")"},
      {"[http]\nallowed_origins = [\"http://a\", 5]",
       "http.allowed_origins[1] must be a string (got 5)"},
      {"[http]\nallowed_origins = [\"ftp://a\"]",
       "http.allowed_origins[0]: origin 'ftp://a' must start with http:// or https://"},
      {"[http]\nallowed_origins = [\"tablet.local\"]",
       "http.allowed_origins[0]: origin 'tablet.local' must start with http:// or https://"},
      {"[http]\nallowed_origins = [\"http://a.local:8080/\"]",
       "http.allowed_origins[0]: origin 'http://a.local:8080/' must not have a path"},
      {"[http]\nallowed_origins = [\"https://a.local/app\"]",
       "http.allowed_origins[0]: origin 'https://a.local/app' must not have a path"},
      {"[http]\nallowed_origins = [\"http://Tablet.local\"]",
       "http.allowed_origins[0]: origin 'http://Tablet.local' must be lower case"},
      {"[http]\nallowed_origins = [\"http://\"]",
       "http.allowed_origins[0]: origin 'http://' has no host"},
      {"[http]\nallowed_origins = [\"http://:80\"]",
       "http.allowed_origins[0]: origin 'http://:80' has no host"},
      {"[http]\nallowed_origins = [\"http://a:0\"]",
       "http.allowed_origins[0]: origin 'http://a:0' has a bad port"},
      {"[http]\nallowed_origins = [\"http://a:65536\"]",
       "http.allowed_origins[0]: origin 'http://a:65536' has a bad port"},
      {"[http]\nallowed_origins = [\"http://a:\"]",
       "http.allowed_origins[0]: origin 'http://a:' has a bad port"},
      {"[http]\nallowed_origins = [\"*\"]",
       "http.allowed_origins[0]: origin '*' must start with http:// or https://"},
      {"[http]\nallowed_hosts = [\"\"]", "http.allowed_hosts[0]: must not be empty"},
      {"[http]\nallowed_hosts = [\"a\", \"b c\"]",
       "http.allowed_hosts[1]: host 'b c' must not contain spaces or '/'"},
      {"[http]\nallowed_hosts = [\"http://a\"]",
       "http.allowed_hosts[0]: host 'http://a' must not contain spaces or '/'"},
      {"[http]\nthreads = 0", "http.threads must be an integer in [1, 16] (got 0)"},
      {"[http]\nthreads = 17", "http.threads must be an integer in [1, 16] (got 17)"},
      {"[http]\nthreads = 2.0", "http.threads must be an integer (got 2)"},
      {"[http]\nmax_body_bytes = 1023",
       "http.max_body_bytes must be an integer in [1024, 268435456] (got 1023)"},
      {"[http]\nmax_body_bytes = 268435457",
       "http.max_body_bytes must be an integer in [1024, 268435456] (got 268435457)"},
      {"[http]\nmax_connections = 0",
       "http.max_connections must be an integer in [1, 1024] (got 0)"},
      {"[http]\nmax_connections = 1025",
       "http.max_connections must be an integer in [1, 1024] (got 1025)"},
      {"[http]\nmax_connections = -1",
       "http.max_connections must be an integer in [1, 1024] (got -1)"},
      {"[http]\nlistens = \"127.0.0.1:1\"", "unknown key 'http.listens'"},
      {"[stream]\nrate_hz = 0", "stream.rate_hz must be finite and > 0 (got 0)"},
      {"[stream]\nrate_hz = -1", "stream.rate_hz must be finite and > 0 (got -1)"},
      {"[stream]\nrate_hz = inf", "stream.rate_hz must be finite and > 0 (got inf)"},
      {"[stream]\nrate_hz = \"10\"", "stream.rate_hz must be a number (got string \"10\")"},
      {"[stream]\nqueue_capacity = 0",
       "stream.queue_capacity must be an integer in [1, 4096] (got 0)"},
      {"[stream]\nqueue_capacity = 4097",
       "stream.queue_capacity must be an integer in [1, 4096] (got 4097)"},
      {"[stream]\nqueue = 1", "unknown key 'stream.queue'"},
      {"stream = 1", "stream must be a table"},
  };
  for (const Case& k : cases) {
    const std::string e = toml_error(k.toml + "\n");
    EXPECT_EQ(e.rfind("config: " + k.expected, 0), 0U) << k.toml << "\n -> " << e;
    if (k.toml.find('\n') != std::string::npos) {
      EXPECT_NE(e.find("hitch.toml (line 2)"), std::string::npos) << e;
    }
  }
  // The same through JSON, a few of them (JSON has no line numbers).
  EXPECT_EQ(
      json_error(R"({"http": {"allowed_origins": ["http://a/"]}})")
          .rfind("config: http.allowed_origins[0]: origin 'http://a/' must not have a path", 0),
      0U);
  EXPECT_EQ(json_error(R"({"http": {"allowed_hosts": [null]}})")
                .rfind("config: http.allowed_hosts[0] must be a string (got null)", 0),
            0U);
  EXPECT_EQ(json_error(R"({"http": {"max_connections": 18446744073709551615}})")
                .rfind("config: http.max_connections must be an integer in [1, 1024] (got "
                       "18446744073709551615)",
                       0),
            0U);
  EXPECT_EQ(json_error(R"({"http": {"open_reads": 1}})")
                .rfind("config: http.open_reads must be true or false (got 1)", 0),
            0U);
  EXPECT_EQ(json_error(R"({"stream": {"queue_capacity": 1.5}})")
                .rfind("config: stream.queue_capacity must be an integer (got 1.5)", 0),
            0U);
  EXPECT_EQ(json_error(R"({"stream": {"rates_hz": 1}})")
                .rfind("config: unknown key 'stream.rates_hz'", 0),
            0U);
}

TEST(ServeConfigHttp, ValidateChecksAConfigBuiltInCode) {
  const auto error = [](void (*change)(ServeConfig&)) {
    ServeConfig c = default_serve_config();
    change(c);
    return invalid_argument_message([&] { hitch::app::validate_serve_config(c); });
  };
  EXPECT_EQ(error([](ServeConfig& c) { c.http.threads = 0; }),
            "config: http.threads must be an integer in [1, 16] (got 0)");
  EXPECT_EQ(error([](ServeConfig& c) { c.http.max_body_bytes = 1 << 29; }),
            "config: http.max_body_bytes must be an integer in [1024, 268435456] (got 536870912)");
  EXPECT_EQ(error([](ServeConfig& c) { c.http.max_connections = 0; }),
            "config: http.max_connections must be an integer in [1, 1024] (got 0)");
  EXPECT_EQ(error([](ServeConfig& c) { c.http.stream_queue_capacity = 5000; }),
            "config: stream.queue_capacity must be an integer in [1, 4096] (got 5000)");
  EXPECT_EQ(error([](ServeConfig& c) { c.http.stream_rate_hz = std::nan(""); }),
            "config: stream.rate_hz must be finite and > 0 (got nan)");
  EXPECT_EQ(error([](ServeConfig& c) {
              c.http.allowed_origins = {"http://ok", "http://x/"};
            }).rfind("config: http.allowed_origins[1]: origin 'http://x/' must not have a path", 0),
            0U);
  EXPECT_EQ(error([](ServeConfig& c) {
              c.http.allowed_hosts = {"a/b"};
            }).rfind("config: http.allowed_hosts[0]: host 'a/b'", 0),
            0U);
  EXPECT_EQ(error([](ServeConfig& c) { c.http.token_file = std::string("a\0b", 3); }),
            "config: http.token_file: must not contain a NUL character");
  EXPECT_EQ(error([](ServeConfig& c) {
              c.http.open_reads = true;
              c.http.static_dir = "web";
              c.http.allowed_origins = {"https://[::1]:8443", "http://192.168.1.20"};
              c.http.allowed_hosts = {"*", "[::1]:8080", "tractor.local"};
            }),
            "");
}

TEST_F(ServeConfigTest, StreamRateAboveTheLoopRateIsRefused) {
  const std::string above = toml_error("[stream]\nrate_hz = 10.5\n");
  EXPECT_EQ(above.rfind("config: stream.rate_hz (10.5) must be <= 1 / loop.period_s (10)", 0), 0U)
      << above;
  EXPECT_NE(above.find("hitch.toml"), std::string::npos) << above;
  const std::string slower =
      json_error(R"({"loop": {"period_s": 0.2}, "supervisor": {"watchdog_timeout_s": 0.5}})");
  // 10 Hz (the default) is above a 5 Hz loop: the default rate does not follow the period.
  EXPECT_EQ(slower.rfind("config: stream.rate_hz (10) must be <= 1 / loop.period_s (5)", 0), 0U)
      << slower;
  EXPECT_EQ(load_serve_config(write("r.toml",
                                    "[loop]\nperiod_s = 0.2\n[supervisor]\n"
                                    "watchdog_timeout_s = 0.5\n[stream]\nrate_hz = 5\n"))
                .http.stream_rate_hz,
            5.0);
  EXPECT_EQ(load_serve_config(write("s.toml", "[stream]\nrate_hz = 0.5\n")).http.stream_rate_hz,
            0.5);
  // At the bound, with the rounding of 1 / period_s.
  EXPECT_NO_THROW((void)load_serve_config(
      write("t.toml", "[loop]\nperiod_s = 0.03\n[stream]\nrate_hz = 33.333333333333336\n")));
}

TEST(ServeConfigDescribe, SaysWhereTheTokenComesFromAndWhatIsOpen) {
  ServeConfig c = default_serve_config();
  const std::string plain = hitch::app::describe(c);
  EXPECT_NE(plain.find("token from ./data/api-token"), std::string::npos) << plain;
  EXPECT_EQ(plain.find("reads open"), std::string::npos) << plain;
  EXPECT_NE(plain.find("the built dashboard"), std::string::npos) << plain;  // "auto"
  c.http.static_dir = "";
  EXPECT_NE(hitch::app::describe(c).find("no dashboard"), std::string::npos);
  c.http.token_file = "/etc/hitch/api-token";
  c.http.open_reads = true;
  c.http.static_dir = "/usr/share/hitch/web";
  const std::string open = hitch::app::describe(c);
  EXPECT_NE(open.find("token from /etc/hitch/api-token"), std::string::npos) << open;
  EXPECT_NE(open.find("reads open to the network"), std::string::npos) << open;
  EXPECT_NE(open.find("dashboard from /usr/share/hitch/web"), std::string::npos) << open;
}

TEST_F(ServeConfigTest, FileErrorsNameThePath) {
  const fs::path missing = dir_ / "missing.toml";
  const std::string e = invalid_argument_message([&] { (void)load_serve_config(missing); });
  EXPECT_EQ(e, "config: cannot read '" + missing.string() + "' (No such file or directory)");

  fs::create_directories(dir_ / "d.toml");
  const std::string d = invalid_argument_message([&] { (void)load_serve_config(dir_ / "d.toml"); });
  EXPECT_NE(d.find("cannot read"), std::string::npos) << d;

  const fs::path yaml = write("hitch.yaml", "loop: {}\n");
  const std::string y = invalid_argument_message([&] { (void)load_serve_config(yaml); });
  EXPECT_EQ(y, "config: '" + yaml.string() + "' has an unknown extension (use .toml or .json)");

  const std::string syntax = toml_error("[loop\nperiod_s = 0.1\n");
  EXPECT_EQ(syntax.rfind("config: " + (dir_ / "hitch.toml").string() + ":1:", 0), 0U) << syntax;

  const std::string json = json_error("{\"loop\": {\"period_s\": 0.1,}}");
  EXPECT_NE(json.find("parse error"), std::string::npos) << json;

  const std::string dup = json_error(R"({"loop": {"period_s": 0.1, "period_s": 0.2}})");
  EXPECT_NE(dup.find("config: duplicate key 'loop.period_s'"), std::string::npos) << dup;

  const std::string array = json_error("[1, 2]");
  EXPECT_NE(array.find("the document must be an object"), std::string::npos) << array;
}

TEST(ServeConfigEngage, DefaultFollowsTheTransportUnlessSet) {
  ServeConfig c = default_serve_config();
  EXPECT_TRUE(c.runtime.engage_at_start);
  apply_serve_overrides(c, ServeOverrides{.can_interface = "can0"});
  EXPECT_EQ(c.transport, "socketcan://can0");
  EXPECT_FALSE(c.runtime.engage_at_start);  // a real bus: an operator engages
  apply_serve_overrides(c, ServeOverrides{.transport = "inproc"});
  EXPECT_TRUE(c.runtime.engage_at_start);

  ServeConfig set = default_serve_config();
  set.runtime.engage_at_start = true;
  set.engage_at_start_set = true;  // as if the file said engage_at_start = true
  apply_serve_overrides(set, ServeOverrides{.transport = "udp://127.0.0.1:20000"});
  EXPECT_TRUE(set.runtime.engage_at_start);
}

TEST_F(ServeConfigTest, EngageDefaultFromTheFile) {
  EXPECT_FALSE(load_serve_config(write("c.toml", "[vehicle]\ntransport = \"can0\"\n"))
                   .runtime.engage_at_start);
  EXPECT_TRUE(load_serve_config(write("d.toml", "[vehicle]\ntransport = \"inproc\"\n"))
                  .runtime.engage_at_start);
  const ServeConfig off =
      load_serve_config(write("e.toml", "[guidance]\nengage_at_start = false\n"));
  EXPECT_FALSE(off.runtime.engage_at_start);
  EXPECT_TRUE(off.engage_at_start_set);
  const ServeConfig on = load_serve_config(
      write("f.toml", "[guidance]\nengage_at_start = true\n[vehicle]\ntransport = \"can0\"\n"));
  EXPECT_TRUE(on.runtime.engage_at_start);
}

TEST(ServeConfigOverrides, ReplaceTheFileValues) {
  ServeConfig c = default_serve_config();
  apply_serve_overrides(c, ServeOverrides{.http_listen = "0.0.0.0:9000",
                                          .data_dir = "/var/lib/hitch",
                                          .scenario = "ideal",
                                          .seed = 42});
  EXPECT_EQ(c.http_listen, "0.0.0.0:9000");
  EXPECT_EQ(c.data_dir, "/var/lib/hitch");
  EXPECT_EQ(c.scenario, "ideal");
  EXPECT_EQ(c.seed, 42U);
  EXPECT_NE(hitch::app::describe(c).find("NOT loopback"), std::string::npos);

  apply_serve_overrides(c, ServeOverrides{.transport = "udp://127.0.0.1:20000?local=20001"});
  EXPECT_EQ(c.transport, "udp://127.0.0.1:20000?local=20001");
}

TEST(ServeConfigOverrides, BadFlagsNameTheFlagAndLeaveTheConfigAlone) {
  ServeConfig c = default_serve_config();
  const std::string before = serve_config_json(c);
  const auto error = [&](const ServeOverrides& o) {
    return invalid_argument_message([&] { apply_serve_overrides(c, o); });
  };
  EXPECT_NE(error({.can_interface = "can0", .transport = "inproc"})
                .find("--can and --transport are mutually exclusive"),
            std::string::npos);
  EXPECT_NE(
      error({.can_interface = "udp://1.2.3.4:5"}).find("--can takes a SocketCAN interface name"),
      std::string::npos);
  EXPECT_EQ(error({.transport = "bogus://x"}).rfind("--transport: transport 'bogus://x'", 0), 0U);
  EXPECT_EQ(error({.http_listen = "1.2.3:80"}).rfind("--http: ", 0), 0U);
  EXPECT_EQ(error({.data_dir = ""}), "--data: must not be empty");
  EXPECT_EQ(error({.scenario = "mud"}).rfind("--scenario: unknown scenario 'mud'", 0), 0U);
  EXPECT_NE(error({.can_interface = "can0", .seed = 3})
                .find("--seed applies only to the embedded simulation"),
            std::string::npos);
  EXPECT_EQ(serve_config_json(c), before);
}

TEST(ServeConfigFlags, ParseIntoTheOverrides) {
  const auto parse = [](std::vector<std::string> args, std::string& config, ServeOverrides& o) {
    CLI::App app;
    hitch::app::add_serve_flags(app, config, o);
    std::reverse(args.begin(), args.end());  // CLI11 takes them last first
    app.parse(args);
  };
  std::string config;
  ServeOverrides o;
  parse({"--config", "/etc/hitch/hitch.toml", "--http", "0.0.0.0:80", "--data", "/var/lib/hitch",
         "--can", "can1", "--seed", "7"},
        config, o);
  EXPECT_EQ(config, "/etc/hitch/hitch.toml");
  EXPECT_EQ(o.http_listen, "0.0.0.0:80");
  EXPECT_EQ(o.data_dir, "/var/lib/hitch");
  EXPECT_EQ(o.can_interface, "can1");
  EXPECT_EQ(o.seed, 7U);
  EXPECT_FALSE(o.transport.has_value());
  EXPECT_FALSE(o.scenario.has_value());

  ServeOverrides both;
  EXPECT_THROW(parse({"--can", "can0", "--transport", "inproc"}, config, both), CLI::ParseError);
  ServeOverrides negative;
  EXPECT_THROW(parse({"--seed", "-3"}, config, negative), CLI::ParseError);
}

TEST(ServeConfigDescribe, SummarisesTheImportantSettings) {
  const std::string s = hitch::app::describe(default_serve_config());
  for (const char* part : {"transport inproc", "scenario wet-grass", "seed 1", "centralized",
                           "engages at start", "rti", "period 0.1 s", "127.0.0.1:8080", "./data"}) {
    EXPECT_NE(s.find(part), std::string::npos) << part << " not in: " << s;
  }
  EXPECT_EQ(s.find("NOT loopback"), std::string::npos);
  EXPECT_EQ(s.find('\n'), std::string::npos);
}

}  // namespace

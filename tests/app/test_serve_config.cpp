/// \file
/// The configuration of `hitch serve` (serve_config.hpp): the example files in deploy/ are the
/// defaults, TOML and JSON give the same configuration, every error names the key (and the value
/// or the file), the command-line overrides and the engage_at_start rule. HITCH_SOURCE_DIR is
/// defined by tests/app/CMakeLists.txt.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "cli.hpp"
#include "serve_config.hpp"
#include "support/invalid_argument.hpp"

namespace {

namespace fs = std::filesystem;
using hitch::app::apply_serve_overrides;
using hitch::app::default_serve_config;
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

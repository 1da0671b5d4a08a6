/// \file
/// End-to-end tests of the `hitch` executable (HITCH_EXE): help, version, argument errors, and
/// short `sim` / `compare` runs (the shipped control loop against the virtual vehicle) with their
/// JSON and CSV outputs, trajectory files and seed ranges. Each test spawns the binary with
/// posix_spawn, capturing stdout, stderr and the exit code. Short laps keep them fast.

#include <gtest/gtest.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/hitch_process.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using hitch::testing::Outcome;
using hitch::testing::read_text;

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, sep)) cells.push_back(cell);
  if (!line.empty() && line.back() == sep) cells.emplace_back();
  return cells;
}

std::vector<std::string> read_lines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

/// The columns the CSV must have, in order (see csv_writer.hpp).
const std::vector<std::string> kCsvColumns{"index",
                                           "time_s",
                                           "x_t_m",
                                           "y_t_m",
                                           "psi_t_rad",
                                           "x_i_m",
                                           "y_i_m",
                                           "psi_i_rad",
                                           "est_x_t_m",
                                           "est_y_t_m",
                                           "est_psi_t_rad",
                                           "est_x_i_m",
                                           "est_y_i_m",
                                           "est_psi_i_rad",
                                           "delta_t_rad",
                                           "delta_i_rad",
                                           "meas_delta_t_rad",
                                           "meas_delta_i_rad",
                                           "mu",
                                           "kappa",
                                           "eta",
                                           "est_mu",
                                           "est_kappa",
                                           "est_eta",
                                           "estimator_status",
                                           "estimator_preparation_ms",
                                           "estimator_feedback_ms",
                                           "ref_tractor_x_m",
                                           "ref_tractor_y_m",
                                           "ref_tractor_yaw_rad",
                                           "ref_trailer_x_m",
                                           "ref_trailer_y_m",
                                           "ref_trailer_yaw_rad",
                                           "cmd_delta_t_rad",
                                           "cmd_delta_i_rad",
                                           "tractor_error_m",
                                           "tractor_on_curve",
                                           "trailer_error_m",
                                           "trailer_on_curve",
                                           "agent0_name",
                                           "agent0_status",
                                           "agent0_iterations",
                                           "agent0_preparation_ms",
                                           "agent0_feedback_ms",
                                           "agent0_overall_ms",
                                           "agent0_fallback",
                                           "agent1_name",
                                           "agent1_status",
                                           "agent1_iterations",
                                           "agent1_preparation_ms",
                                           "agent1_feedback_ms",
                                           "agent1_overall_ms",
                                           "agent1_fallback",
                                           "state",
                                           "faults",
                                           "trip_faults",
                                           "steering",
                                           "est_tractor_error_m",
                                           "est_trailer_error_m"};

using CliTest = hitch::testing::HitchProcessTest;

// ---------------------------------------------------------------------------------------------
// Help and version

TEST_F(CliTest, AppHelpListsSubcommandsAndExitsZero) {
  const Outcome o = run({"--help"});
  EXPECT_EQ(o.exit_code, 0) << o.err;
  for (const char* word : {"sim", "compare", "bench", "--version", "--help"}) {
    EXPECT_NE(o.out.find(word), std::string::npos) << word << "\n" << o.out;
  }
}

TEST_F(CliTest, SimHelpMentionsEveryFlag) {
  const Outcome o = run({"sim", "--help"});
  EXPECT_EQ(o.exit_code, 0) << o.err;
  for (const char* flag :
       {"--controller", "--scenario", "--seed",    "--laps",      "--json",      "--csv",
        "--horizon",    "--dt",       "--solver",  "--qp",        "--estimator", "rti",
        "ipopt",        "riccati",    "condensed", "centralized", "wet-grass",   "--agent-threads",
        "--trajectory", "--start-s"}) {
    EXPECT_NE(o.out.find(flag), std::string::npos) << flag << "\n" << o.out;
  }
}

TEST_F(CliTest, CompareHelpMentionsEveryFlag) {
  const Outcome o = run({"compare", "--help"});
  EXPECT_EQ(o.exit_code, 0) << o.err;
  for (const char* flag : {"--scenario", "--seed", "--seeds", "--laps", "--json", "--horizon",
                           "--dt", "--agent-threads", "--trajectory", "--start-s"}) {
    EXPECT_NE(o.out.find(flag), std::string::npos) << flag << "\n" << o.out;
  }
  EXPECT_EQ(o.out.find("--csv"), std::string::npos) << o.out;
}

TEST_F(CliTest, VersionPrintsTheProjectVersion) {
  const Outcome o = run({"--version"});
  EXPECT_EQ(o.exit_code, 0) << o.err;
  ASSERT_FALSE(o.out.empty());
  EXPECT_TRUE(std::isdigit(static_cast<unsigned char>(o.out[0]))) << o.out;
  EXPECT_NE(o.out.find('.'), std::string::npos) << o.out;
}

TEST_F(CliTest, NoSubcommandPrintsHelpAndExitsTwo) {
  const Outcome o = run({});
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE((o.out + o.err).find("Usage"), std::string::npos) << o.out << o.err;
}

// ---------------------------------------------------------------------------------------------
// Bad arguments: non-zero exit, a message naming the option and value, and no simulation.

struct BadArgs {
  std::string name;
  std::vector<std::string> args;
  std::vector<std::string> mentions;  ///< Substrings stderr must contain.
  bool ours;  ///< Our validation (exit 2, "hitch: error:") rather than a CLI11 parse error.
};

/// gtest prints parameters in test names and failures: say the case name, not the bytes.
void PrintTo(const BadArgs& b, std::ostream* os) { *os << b.name; }

class CliBadArgsTest : public CliTest, public ::testing::WithParamInterface<BadArgs> {};

TEST_P(CliBadArgsTest, FailsWithAMessageNamingTheOption) {
  std::vector<std::string> args = GetParam().args;
  for (auto& a : args) {
    if (a.rfind("@DIR@", 0) == 0) a = (dir_ / a.substr(5)).string();
  }
  const Outcome o = run(args);
  EXPECT_NE(o.exit_code, 0);
  EXPECT_NE(o.exit_code, -1);
  if (GetParam().ours) {
    EXPECT_EQ(o.exit_code, 2);
    EXPECT_NE(o.err.find("hitch: error: "), std::string::npos) << o.err;
  }
  for (const auto& m : GetParam().mentions) {
    EXPECT_NE(o.err.find(m), std::string::npos) << "missing '" << m << "' in:\n" << o.err;
  }
  EXPECT_EQ(o.err.find("hitch: running"), std::string::npos) << "simulated anyway:\n" << o.err;
}

const std::vector<std::string> kSim{"sim", "--controller", "centralized", "--scenario", "ideal"};

std::vector<std::string> sim_with(std::vector<std::string> extra) {
  std::vector<std::string> a = kSim;
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

INSTANTIATE_TEST_SUITE_P(
    Cli, CliBadArgsTest,
    ::testing::Values(
        BadArgs{"UnknownController",
                {"sim", "--controller", "foo", "--scenario", "ideal"},
                {"--controller", "'foo'", "centralized, decentralized, distributed"},
                true},
        BadArgs{"UnknownScenario",
                {"sim", "--controller", "centralized", "--scenario", "mud"},
                {"--scenario", "'mud'", "wet-grass"},
                true},
        BadArgs{"CompareUnknownScenario",
                {"compare", "--scenario", "mud"},
                {"--scenario", "'mud'"},
                true},
        BadArgs{"UnknownSolver", sim_with({"--solver", "acados"}), {"--solver", "'acados'"}, true},
        BadArgs{"UnknownQp", sim_with({"--qp", "qpoases"}), {"--qp", "'qpoases'", "riccati"}, true},
        BadArgs{"UnknownEstimator",
                sim_with({"--estimator", "ekf"}),
                {"--estimator", "'ekf'", "ipopt"},
                true},
        BadArgs{"AgentThreadsThree",
                sim_with({"--agent-threads", "3"}),
                {"--agent-threads", "got 3"},
                true},
        BadArgs{"CompareAgentThreadsZero",
                {"compare", "--scenario", "ideal", "--agent-threads", "0"},
                {"--agent-threads", "got 0"},
                true},
        BadArgs{"ZeroLaps", sim_with({"--laps", "0"}), {"--laps", "got 0"}, true},
        BadArgs{"NegativeLaps", sim_with({"--laps", "-2"}), {"--laps", "got -2"}, true},
        BadArgs{
            "CompareZeroLaps", {"compare", "--scenario", "ideal", "--laps", "0"}, {"--laps"}, true},
        BadArgs{"ZeroHorizon", sim_with({"--horizon", "0"}), {"--horizon", "got 0"}, true},
        BadArgs{"NegativeDt", sim_with({"--dt", "-1"}), {"--dt", "got -1"}, true},
        BadArgs{"ZeroDt", sim_with({"--dt", "0"}), {"--dt", "got 0"}, true},
        BadArgs{"DtLongerThanTheLoopAllows", sim_with({"--dt", "2"}), {"--dt", "got 2"}, true},
        BadArgs{"MissingTrajectory",
                sim_with({"--trajectory", "@DIR@no/such/path.csv"}),
                {"--trajectory", "no/such/path.csv"},
                true},
        BadArgs{"CompareMissingTrajectory",
                {"compare", "--scenario", "ideal", "--trajectory", "@DIR@nothing.json"},
                {"--trajectory", "nothing.json"},
                true},
        BadArgs{"StartSNotANumber", sim_with({"--start-s", "x"}), {"--start-s", "x"}, false},
        BadArgs{"SeedsBackwards",
                {"compare", "--scenario", "ideal", "--seeds", "5-2"},
                {"--seeds", "'5-2'"},
                true},
        BadArgs{"SeedsNotARange",
                {"compare", "--scenario", "ideal", "--seeds", "3"},
                {"--seeds", "'3'"},
                true},
        BadArgs{"SeedsAndSeed",
                {"compare", "--scenario", "ideal", "--seeds", "1-2", "--seed", "4"},
                {"--seed"},
                false},
        BadArgs{"JsonInMissingDirectory",
                sim_with({"--json", "@DIR@no/such/dir/run.json"}),
                {"--json", "no/such/dir/run.json"},
                true},
        BadArgs{"CsvInMissingDirectory",
                sim_with({"--csv", "@DIR@no/such/dir/run.csv"}),
                {"--csv", "no/such/dir/run.csv"},
                true},
        BadArgs{"CompareJsonInMissingDirectory",
                {"compare", "--scenario", "ideal", "--json", "@DIR@no/such/dir/c.json"},
                {"--json", "no/such/dir/c.json"},
                true},
        BadArgs{
            "UnknownHessian", sim_with({"--hessian", "newton"}), {"--hessian", "'newton'"}, true},
        BadArgs{"NegativeBumpSigma",
                sim_with({"--bump-sigma", "-1"}),
                {"bump_yaw_rate_sigma_radps"},
                true},
        BadArgs{"ZeroRhoTrailer", sim_with({"--rho-trailer", "0"}), {"rho_trailer"}, true},
        BadArgs{"NegativeSeed", sim_with({"--seed", "-3"}), {"--seed", "-3"}, false},
        BadArgs{"LapsNotANumber", sim_with({"--laps", "abc"}), {"--laps", "abc"}, false},
        BadArgs{"MissingController", {"sim", "--scenario", "ideal"}, {"--controller"}, false},
        BadArgs{"UnknownSubcommand", {"simulate"}, {"simulate"}, false},
        BadArgs{"SetWithoutValue",
                sim_with({"--set", "controller.horizon_steps"}),
                {"--set 'controller.horizon_steps'", "expected KEY=VALUE"},
                true},
        BadArgs{"SetOutsideTheLoopSections",
                sim_with({"--set", "http.port=1"}),
                {"--set 'http.port=1'", "[controller]"},
                true},
        BadArgs{"SetUnknownKey",
                sim_with({"--set", "controller.horizon=20"}),
                {"--set", "controller.horizon"},
                true},
        BadArgs{"SetOutOfRange",
                sim_with({"--set", "controller.horizon_steps=0"}),
                {"--set", "horizon_steps"},
                true},
        BadArgs{"SetWrongType",
                sim_with({"--set", "controller.model.actuator_lag=maybe"}),
                {"--set", "actuator_lag"},
                true},
        BadArgs{"MissingConfig",
                sim_with({"--config", "@DIR@no/such/hitch.toml"}),
                {"--config", "no/such/hitch.toml"},
                true}),
    [](const ::testing::TestParamInfo<BadArgs>& param_info) { return param_info.param.name; });

// ---------------------------------------------------------------------------------------------
// Runs

/// Every key of the summary shape (summary_json.hpp) is present with the right type.
void expect_summary_shape(const json& s) {
  for (const char* key : {"controller", "solver", "scenario"}) {
    ASSERT_TRUE(s.contains(key) && s[key].is_string()) << key;
  }
  for (const char* key : {"seed", "samples", "solver_failures", "bound_violations"}) {
    ASSERT_TRUE(s.contains(key) && s[key].is_number_integer()) << key;
  }
  for (const char* body : {"tractor", "trailer"}) {
    for (const char* part : {"straight", "curved"}) {
      const json& e = s.at("errors_m").at(body).at(part);
      EXPECT_TRUE(e.at("mean").is_number()) << body << "." << part;
      EXPECT_TRUE(e.at("max").is_number()) << body << "." << part;
    }
  }
  ASSERT_TRUE(s.at("timing_ms").is_array());
  ASSERT_FALSE(s.at("timing_ms").empty());
  for (const json& a : s.at("timing_ms")) {
    EXPECT_TRUE(a.at("agent").is_string());
    for (const char* phase : {"preparation", "feedback", "overall"}) {
      for (const char* stat : {"median", "p95", "max"}) {
        EXPECT_TRUE(a.at(phase).at(stat).is_number()) << phase << "." << stat;
      }
    }
  }
}

TEST_F(CliTest, SimWritesJsonAndCsvThatAgree) {
  const fs::path json_path = file("run.json");
  const fs::path csv_path = file("run.csv");
  const Outcome o = run(sim_with(
      {"--laps", "0.05", "--seed", "7", "--json", json_path.string(), "--csv", csv_path.string()}));
  ASSERT_EQ(o.exit_code, 0) << o.err;
  for (const char* text : {"Table I", "Table II", "simulated", "paper (field)", "centralized"}) {
    EXPECT_NE(o.out.find(text), std::string::npos) << text << "\n" << o.out;
  }
  EXPECT_EQ(o.err.find("MPI_ABORT"), std::string::npos) << o.err;

  const json s = json::parse(read_text(json_path));
  expect_summary_shape(s);
  EXPECT_EQ(s.at("controller"), "centralized");
  EXPECT_EQ(s.at("scenario"), "ideal");
  EXPECT_EQ(s.at("solver"), "rti");  // the default
  EXPECT_EQ(s.at("seed").get<int>(), 7);
  EXPECT_EQ(s.at("timing_ms").size(), 1u);
  EXPECT_EQ(s.at("timing_ms")[0].at("agent"), "centralized");
  EXPECT_EQ(s.at("bound_violations").get<int>(), 0);

  const json& sim = s.at("simulation");
  EXPECT_EQ(sim.at("ended"), "laps_completed");
  EXPECT_EQ(sim.at("state"), "engaged");
  EXPECT_EQ(sim.at("path").at("name"), "figure-8");
  EXPECT_TRUE(sim.at("path").at("closed").get<bool>());
  EXPECT_DOUBLE_EQ(sim.at("start_s_m").get<double>(), 5.0);
  const int engaged_at = sim.at("engaged_at_sample").get<int>();
  EXPECT_GT(engaged_at, 0);
  EXPECT_LE(engaged_at, 20);

  // Every sample is a row, warm-up included; the summary counts the engaged ones.
  const std::vector<std::string> lines = read_lines(csv_path);
  ASSERT_GE(lines.size(), 2u);
  EXPECT_EQ(split(lines[0], ','), kCsvColumns);
  const int samples = s.at("samples").get<int>();
  EXPECT_GT(samples, 0);
  EXPECT_EQ(static_cast<int>(lines.size()) - 1, sim.at("samples").get<int>());
  int engaged = 0;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> cells = split(lines[i], ',');
    ASSERT_EQ(cells.size(), kCsvColumns.size()) << "row " << i << ": " << lines[i];
    EXPECT_EQ(cells[0], std::to_string(i - 1));
    EXPECT_EQ(cells[46], "");  // agent1_name: slot unused
    EXPECT_EQ(cells[52], "");  // agent1_fallback
    const bool is_engaged = cells[53] == "engaged";
    EXPECT_EQ(is_engaged, static_cast<int>(i) - 1 >= engaged_at) << "row " << i;
    EXPECT_EQ(cells[56], is_engaged ? "1" : "0");  // steering
    if (!is_engaged) continue;
    ++engaged;
    EXPECT_EQ(cells[24], "converged");    // estimator_status
    EXPECT_EQ(cells[39], "centralized");  // agent0_name
    EXPECT_EQ(cells[54], "0");            // faults
  }
  EXPECT_EQ(engaged, samples);
}

/// A trajectory file in `dir`.
std::string write_file(const fs::path& path, const std::string& text) {
  std::ofstream(path) << text;
  return path.string();
}

TEST_F(CliTest, SimFollowsAClosedTrajectoryFileForItsLaps) {
  // A 20 m x 10 m headland loop with 6 m turns: about 78 m.
  const std::string loop = write_file(file("loop.json"), R"({"name": "headland loop",
    "closed": true, "segments": [
      {"type": "line", "start": [0, -6], "end": [20, -6]},
      {"type": "arc", "center": [20, 0], "radius": 6, "start_angle_deg": -90, "sweep_deg": 180},
      {"type": "line", "start": [20, 6], "end": [0, 6]},
      {"type": "arc", "center": [0, 0], "radius": 6, "start_angle_deg": 90, "sweep_deg": 180}]})");
  const fs::path json_path = file("run.json");
  const Outcome o = run({"sim", "--controller", "centralized", "--scenario", "wet-grass",
                         "--trajectory", loop, "--laps", "0.5", "--json", json_path.string()});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_NE(o.out.find("path headland loop (closed"), std::string::npos) << o.out;
  EXPECT_EQ(o.err.find("warning"), std::string::npos) << o.err;
  const json s = json::parse(read_text(json_path));
  expect_summary_shape(s);
  const json& sim = s.at("simulation");
  EXPECT_EQ(sim.at("ended"), "laps_completed");
  EXPECT_EQ(sim.at("path").at("name"), "headland loop");
  EXPECT_NEAR(sim.at("path").at("length_m").get<double>(), 40.0 + 12.0 * 3.14159265, 1e-3);
  EXPECT_GE(sim.at("laps").get<double>(), 0.5);
  EXPECT_GT(s.at("errors_m").at("tractor").at("curved").at("samples").get<int>(), 50);
  EXPECT_LT(s.at("errors_m").at("tractor").at("straight").at("mean").get<double>(), 0.1);
}

TEST_F(CliTest, SimFollowsAnOpenCsvTrajectoryFromItsStart) {
  std::string csv = "x_m,y_m\n";
  for (int i = 0; i <= 40; ++i) csv += std::to_string(i) + ",0\n";
  const std::string line = write_file(file("row.csv"), csv);
  const fs::path json_path = file("run.json");
  const Outcome o = run({"sim", "--controller", "decentralized", "--scenario", "ideal",
                         "--trajectory", line, "--start-s", "3", "--json", json_path.string()});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const json s = json::parse(read_text(json_path));
  const json& sim = s.at("simulation");
  EXPECT_EQ(sim.at("path").at("name"), "row");  // the file's stem
  EXPECT_FALSE(sim.at("path").at("closed").get<bool>());
  EXPECT_DOUBLE_EQ(sim.at("start_s_m").get<double>(), 3.0);
  EXPECT_GE(sim.at("engaged_at_sample").get<int>(), 0);
  // Driven to its end: 37 m from s = 3 m, where guidance hands the steering back.
  EXPECT_NEAR(sim.at("progress_m").get<double>(), 37.0, 0.5);
  EXPECT_EQ(sim.at("ended").get<std::string>(), "path_complete") << sim;
  EXPECT_EQ(o.err.find("warning"), std::string::npos) << o.err;
  EXPECT_GT(s.at("samples").get<int>(), 300);
  EXPECT_LT(s.at("errors_m").at("tractor").at("straight").at("max").get<double>(), 0.1);
}

/// errors_m and samples of a `sim --json` run: the deterministic part of the summary.
json deterministic_part(const json& s) {
  return json{{"errors_m", s.at("errors_m")}, {"samples", s.at("samples")}};
}

/// The field pattern of deploy/examples/ (eight 40 m passes 3 m apart, bulb turns of radius
/// 4.5 m) in each upload format is driven to its end in wet grass within the field goals:
/// trailer <= 0.03 m mean on the passes, <= 0.06 m mean and 0.20 m max on the turns.
TEST_F(CliTest, SimDrivesTheFieldPatternToItsEndInEveryUploadFormat) {
  for (const char* name :
       {"headland-8x40m.geojson", "headland-8x40m-segments.json", "headland-8x40m-points.json",
        "headland-8x40m-field.csv", "headland-8x40m-wgs84.csv"}) {
    SCOPED_TRACE(name);
    const fs::path json_path = file("field.json");
    const Outcome o =
        run({"sim", "--controller", "centralized", "--scenario", "wet-grass", "--trajectory",
             std::string(HITCH_EXAMPLES_DIR) + "/" + name, "--json", json_path.string()});
    ASSERT_EQ(o.exit_code, 0) << o.err;
    EXPECT_EQ(o.err.find("warning"), std::string::npos) << o.err;
    const json s = json::parse(read_text(json_path));
    const json& sim = s.at("simulation");
    EXPECT_EQ(sim.at("ended").get<std::string>(), "path_complete") << sim;
    EXPECT_FALSE(sim.at("path").at("closed").get<bool>());
    const double length_m = sim.at("path").at("length_m").get<double>();
    EXPECT_GT(length_m, 8 * 40.0);
    EXPECT_NEAR(sim.at("progress_m").get<double>() + sim.at("start_s_m").get<double>(), length_m,
                0.5);
    EXPECT_EQ(s.at("solver_failures").get<int>(), 0);
    EXPECT_EQ(s.at("bound_violations").get<int>(), 0);
    const json& trailer = s.at("errors_m").at("trailer");
    EXPECT_GT(trailer.at("curved").at("samples").get<int>(), 500);
    EXPECT_LE(trailer.at("straight").at("mean").get<double>(), 0.03);
    EXPECT_LE(trailer.at("curved").at("mean").get<double>(), 0.06);
    EXPECT_LE(trailer.at("curved").at("max").get<double>(), 0.20);
    EXPECT_LE(trailer.at("straight").at("max").get<double>(), 0.20);
  }
}

/// --config and --set reach the simulated loop: the same key through either gives the same run,
/// a different one from the default, and the header shows what ran.
TEST_F(CliTest, ConfigAndSetConfigureTheSimulatedLoop) {
  const auto sim = [&](const std::string& tag, std::vector<std::string> extra) {
    const fs::path p = file(tag + ".json");
    std::vector<std::string> args{"sim",        "--controller", "centralized",
                                  "--scenario", "wet-grass",    "--laps",
                                  "0.1",        "--json",       p.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    const Outcome o = run(args);
    EXPECT_EQ(o.exit_code, 0) << o.err;
    return std::make_pair(o, deterministic_part(json::parse(read_text(p))));
  };
  const auto [plain_out, plain] = sim("plain", {});
  const auto [set_out, set] = sim("set", {"--set", "controller.model.actuator_lag=true", "--set",
                                          "controller.horizon_steps=20"});
  const std::string toml = write_file(file("lag.toml"),
                                      "[controller]\nhorizon_steps = 20\n\n"
                                      "[controller.model]\nactuator_lag = true\n");
  const auto [toml_out, from_toml] = sim("toml", {"--config", toml});
  const std::string json_config =
      write_file(file("lag.json"),
                 R"({"controller": {"horizon_steps": 20, "model": {"actuator_lag": true}}})");
  const auto [json_out, from_json] = sim("json", {"--config", json_config});
  EXPECT_NE(plain, set) << "the lag model and N = 20 changed nothing";
  EXPECT_EQ(set, from_toml);
  EXPECT_EQ(set, from_json);
  EXPECT_NE(plain_out.out.find("N = 30"), std::string::npos) << plain_out.out;
  for (const Outcome* o : {&set_out, &toml_out, &json_out}) {
    EXPECT_NE(o->out.find("N = 20"), std::string::npos) << o->out;
  }
  // --set comes after --config: it wins.
  const auto [both_out, both] =
      sim("both", {"--config", toml, "--set", "controller.horizon_steps=30", "--set",
                   "controller.model.actuator_lag=false"});
  EXPECT_EQ(both, plain);
  EXPECT_NE(both_out.out.find("N = 30"), std::string::npos) << both_out.out;
}

TEST_F(CliTest, ARejectedTrajectoryFileExitsTwoListingItsProblems) {
  const std::string bad = write_file(file("bad.csv"), "x_m,y_m\n0,0\n1,zero\n2,0\n");
  const Outcome o = run(sim_with({"--trajectory", bad}));
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.err.find("hitch: error: --trajectory: '" + bad + "' was rejected"), std::string::npos)
      << o.err;
  EXPECT_NE(o.err.find("line 3"), std::string::npos) << o.err;
  EXPECT_EQ(o.err.find("hitch: running"), std::string::npos) << o.err;

  // Too short a start on an open path: the trailer would begin before the path.
  const std::string row = write_file(file("row.csv"), "x_m,y_m\n0,0\n10,0\n20,0\n");
  const Outcome start = run(sim_with({"--trajectory", row, "--start-s", "1"}));
  EXPECT_EQ(start.exit_code, 2);
  EXPECT_NE(start.err.find("--start-s must be in [2.4, 20) m on the open path 'row'"),
            std::string::npos)
      << start.err;
}

TEST_F(CliTest, SameSeedGivesIdenticalErrors) {
  for (const char* scenario : {"ideal", "wet-grass"}) {
    std::vector<json> parts;
    for (int i = 0; i < 2; ++i) {
      const fs::path p = file("det" + std::to_string(i) + ".json");
      const Outcome o = run({"sim", "--controller", "distributed", "--scenario", scenario, "--laps",
                             "0.05", "--seed", "11", "--json", p.string()});
      ASSERT_EQ(o.exit_code, 0) << o.err;
      parts.push_back(deterministic_part(json::parse(read_text(p))));
    }
    EXPECT_EQ(parts[0], parts[1]) << scenario;
  }
}

/// The agents of a phase are independent (one plan exchange per sample), so running them on two
/// threads must give bit-identical closed loops.
TEST_F(CliTest, TwoAgentThreadsGiveTheSameRunAsOne) {
  for (const char* controller : {"distributed", "decentralized"}) {
    std::vector<json> parts;
    for (const char* threads : {"1", "2"}) {
      const fs::path p = file(std::string("threads") + threads + ".json");
      const Outcome o = run({"sim", "--controller", controller, "--scenario", "wet-grass", "--laps",
                             "0.05", "--agent-threads", threads, "--json", p.string()});
      ASSERT_EQ(o.exit_code, 0) << o.err;
      parts.push_back(deterministic_part(json::parse(read_text(p))));
    }
    EXPECT_EQ(parts[0], parts[1]) << controller;
  }
}

TEST_F(CliTest, CompareRunsTheThreeStructures) {
  const fs::path json_path = file("compare.json");
  const Outcome o = run({"compare", "--scenario", "ideal", "--laps", "0.03", "--seed", "2",
                         "--json", json_path.string()});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_NE(o.out.find("paper (field)"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("simulated"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("Table I"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("Table II"), std::string::npos) << o.out;

  const json c = json::parse(read_text(json_path));
  ASSERT_TRUE(c.at("runs").is_array());
  ASSERT_EQ(c.at("runs").size(), 3u);
  std::set<std::string> names;
  for (const json& r : c.at("runs")) {
    expect_summary_shape(r);
    names.insert(r.at("controller").get<std::string>());
    EXPECT_EQ(r.at("scenario"), "ideal");
    EXPECT_EQ(r.at("seed").get<int>(), 2);
  }
  EXPECT_EQ(names, (std::set<std::string>{"centralized", "decentralized", "distributed"}));
}

TEST_F(CliTest, CompareOverSeedsReportsEachSeedTheMeansAndThePaperOrdering) {
  const fs::path json_path = file("seeds.json");
  const Outcome o = run({"compare", "--scenario", "ideal", "--laps", "0.03", "--seeds", "4-5",
                         "--json", json_path.string()});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  for (const char* text : {"Table I per seed", "mean of 2", "paper (field)",
                           "centralized <= distributed", "Trailer at least as good", "Table II"}) {
    EXPECT_NE(o.out.find(text), std::string::npos) << text << "\n" << o.out;
  }
  const json c = json::parse(read_text(json_path));
  ASSERT_EQ(c.at("runs").size(), 6u);
  std::multiset<int> seeds;
  for (const json& r : c.at("runs")) {
    expect_summary_shape(r);
    seeds.insert(r.at("seed").get<int>());
  }
  EXPECT_EQ(seeds, (std::multiset<int>{4, 4, 4, 5, 5, 5}));
  EXPECT_EQ(c.at("seeds").at("first").get<int>(), 4);
  EXPECT_EQ(c.at("seeds").at("last").get<int>(), 5);
  ASSERT_EQ(c.at("mean").size(), 3u);
  for (const json& m : c.at("mean")) {
    EXPECT_EQ(m.at("seeds").get<int>(), 2);
    // The mean of the two seeds' means.
    double sum = 0.0;
    for (const json& r : c.at("runs")) {
      if (r.at("controller") == m.at("controller")) {
        sum += r.at("errors_m").at("trailer").at("curved").at("mean").get<double>();
      }
    }
    EXPECT_NEAR(m.at("errors_m").at("trailer").at("curved").at("mean").get<double>(), sum / 2,
                1e-12);
  }
  ASSERT_EQ(c.at("paper_order").at("pairs").size(), 3u);
  for (const json& p : c.at("paper_order").at("pairs")) {
    EXPECT_EQ(p.at("seeds").get<int>(), 2);
    EXPECT_LE(p.at("trailer_straight").get<int>(), 2);
  }
  EXPECT_EQ(c.at("paper_order").at("trailer_at_least_tractor_on_straights").size(), 3u);
}

}  // namespace

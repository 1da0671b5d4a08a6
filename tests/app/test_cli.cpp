/// \file
/// End-to-end tests of the `hitch` executable (HITCH_EXE): help, version, argument errors, and
/// short `sim` / `compare` runs with their JSON and CSV outputs. Each test spawns the binary with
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

/// The columns the CSV must have, in order (see the issue and csv_writer.hpp).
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
                                           "agent1_fallback"};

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
  for (const char* flag : {"--controller", "--scenario", "--seed", "--laps", "--json", "--csv",
                           "--horizon", "--dt", "--solver", "--qp", "--estimator", "rti", "ipopt",
                           "riccati", "condensed", "centralized", "wet-grass", "--agent-threads"}) {
    EXPECT_NE(o.out.find(flag), std::string::npos) << flag << "\n" << o.out;
  }
}

TEST_F(CliTest, CompareHelpMentionsEveryFlag) {
  const Outcome o = run({"compare", "--help"});
  EXPECT_EQ(o.exit_code, 0) << o.err;
  for (const char* flag :
       {"--scenario", "--seed", "--laps", "--json", "--horizon", "--dt", "--agent-threads"}) {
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
        BadArgs{"UnknownSubcommand", {"simulate"}, {"simulate"}, false}),
    [](const ::testing::TestParamInfo<BadArgs>& param_info) { return param_info.param.name; });

// ---------------------------------------------------------------------------------------------
// Runs

/// Every key of the issue's summary shape is present with the right type.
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

  const std::vector<std::string> lines = read_lines(csv_path);
  ASSERT_GE(lines.size(), 2u);
  EXPECT_EQ(split(lines[0], ','), kCsvColumns);
  const int samples = s.at("samples").get<int>();
  EXPECT_GT(samples, 0);
  EXPECT_EQ(static_cast<int>(lines.size()) - 1, samples);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> cells = split(lines[i], ',');
    ASSERT_EQ(cells.size(), kCsvColumns.size()) << "row " << i << ": " << lines[i];
    EXPECT_EQ(cells[0], std::to_string(i - 1));
    EXPECT_EQ(cells[24], "converged");    // estimator_status
    EXPECT_EQ(cells[39], "centralized");  // agent0_name
    EXPECT_EQ(cells[46], "");             // agent1_name: slot unused
    EXPECT_EQ(cells[52], "");             // agent1_fallback
  }
}

/// errors_m and samples of a `sim --json` run: the deterministic part of the summary.
json deterministic_part(const json& s) {
  return json{{"errors_m", s.at("errors_m")}, {"samples", s.at("samples")}};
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

}  // namespace

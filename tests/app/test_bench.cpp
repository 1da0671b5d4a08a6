/// \file
/// End-to-end tests of `hitch bench` (HITCH_EXE): short runs exit 0, print the tables and write
/// the documented JSON shape (bench.hpp) with finite positive times; bad arguments exit 2
/// naming the flag, before anything runs. No timing assertions: the goals are reported by the
/// benchmark itself, a shared machine makes them meaningless as test conditions.

#include <gtest/gtest.h>

#include <cmath>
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

class BenchTest : public hitch::testing::HitchProcessTest {
 protected:
  /// Runs `hitch bench <args>`.
  Outcome bench(std::vector<std::string> args) const {
    args.insert(args.begin(), "bench");
    return run(args);
  }
};

void expect_positive(const json& v, const std::string& where) {
  ASSERT_TRUE(v.is_number()) << where << ": " << v;
  EXPECT_TRUE(std::isfinite(v.get<double>())) << where;
  EXPECT_GT(v.get<double>(), 0.0) << where;
}

/// {"preparation"|"feedback"|"overall": {"median", "p95", "max"}}, all > 0 except where
/// `zero_preparation` (Ipopt has no preparation phase: exactly 0).
void expect_phases(const json& p, const std::string& where, bool zero_preparation = false) {
  for (const char* phase : {"preparation", "feedback", "overall"}) {
    for (const char* stat : {"median", "p95", "max"}) {
      const std::string at = where + "." + phase + "." + stat;
      if (zero_preparation && std::string(phase) == "preparation") {
        EXPECT_EQ(p.at(phase).at(stat).get<double>(), 0.0) << at;
      } else {
        expect_positive(p.at(phase).at(stat), at);
      }
    }
  }
}

const std::set<std::string> kAgents{"centralized", "distributed-tractor", "distributed-trailer",
                                    "decentralized-tractor", "decentralized-trailer"};

/// The parts of the documented shape that every run has.
void expect_common_shape(const json& j, bool with_ipopt) {
  for (const char* key : {"scenario", "qp"}) EXPECT_TRUE(j.at(key).is_string()) << key;
  for (const char* key : {"seed", "horizon_steps", "agent_threads"}) {
    EXPECT_TRUE(j.at(key).is_number_integer()) << key;
  }
  EXPECT_EQ(j.at("ipopt").get<bool>(), with_ipopt);

  ASSERT_TRUE(j.at("agents").is_array());
  std::set<std::string> names;
  for (const json& a : j.at("agents")) {
    const std::string name = a.at("agent").get<std::string>();
    names.insert(name);
    EXPECT_GT(a.at("samples").get<int>(), 0) << name;
    expect_phases(a.at("rti_us"), name + ".rti_us");
    for (const char* phase : {"preparation", "feedback", "overall"}) {
      expect_positive(a.at("paper_ms").at(phase), name + ".paper_ms");
      expect_positive(a.at("paper_over_rti").at(phase), name + ".paper_over_rti");
    }
    if (with_ipopt) {
      expect_phases(a.at("ipopt_us"), name + ".ipopt_us", true);
      expect_positive(a.at("ipopt_over_rti").at("feedback"), name + ".ipopt_over_rti");
      expect_positive(a.at("ipopt_over_rti").at("overall"), name + ".ipopt_over_rti");
    } else {
      EXPECT_TRUE(a.at("ipopt_us").is_null()) << name;
      EXPECT_TRUE(a.at("ipopt_over_rti").is_null()) << name;
    }
  }
  EXPECT_EQ(names, kAgents);

  // One row for centralized, one per thread count for the two two-agent structures.
  ASSERT_EQ(j.at("sample_wall_us").size(), 5u);
  std::multiset<std::string> structures;
  for (const json& w : j.at("sample_wall_us")) {
    const std::string s = w.at("structure").get<std::string>();
    structures.insert(s);
    const int threads = w.at("agent_threads").get<int>();
    EXPECT_TRUE(threads == 1 || threads == 2) << s;
    EXPECT_GT(w.at("samples").get<int>(), 0) << s;
    for (const char* stat : {"median", "p95", "max"}) expect_positive(w.at(stat), s + "." + stat);
  }
  EXPECT_EQ(structures.count("centralized"), 1u);
  EXPECT_EQ(structures.count("distributed"), 2u);
  EXPECT_EQ(structures.count("decentralized"), 2u);

  for (const char* when : {"before", "after"}) {
    const json& load = j.at("load_average").at(when);
    EXPECT_TRUE(load.is_null() || (load.is_number() && load.get<double>() >= 0.0)) << when;
  }

  ASSERT_TRUE(j.at("goals").is_array());
  EXPECT_EQ(j.at("goals").size(), 7u);
  for (const json& g : j.at("goals")) {
    EXPECT_TRUE(g.at("goal").is_string());
    expect_positive(g.at("limit"), "goal limit");
    EXPECT_EQ(g.at("value").is_null(), g.at("met").is_null()) << g;
    if (!g.at("value").is_null()) {
      expect_positive(g.at("value"), g.at("goal").get<std::string>());
      EXPECT_TRUE(g.at("met").is_boolean());
    }
  }
}

void expect_tables(const Outcome& o) {
  for (const char* text : {"hitch bench", "Per-agent", "paper/rti", "Wall time", "Timing goals",
                           "centralized", "decentralized-trailer", "distributed-tractor"}) {
    EXPECT_NE(o.out.find(text), std::string::npos) << text << "\n" << o.out;
  }
  EXPECT_EQ(o.err.find("MPI_ABORT"), std::string::npos) << o.err;
}

TEST_F(BenchTest, HelpMentionsEveryFlag) {
  const Outcome o = bench({"--help"});
  EXPECT_EQ(o.exit_code, 0) << o.err;
  for (const char* flag :
       {"--scenario", "--seed", "--laps", "--horizon", "--dt", "--qp", "--agent-threads", "--json",
        "--skip-ipopt", "--scaling", "--no-scaling", "wet-grass"}) {
    EXPECT_NE(o.out.find(flag), std::string::npos) << flag << "\n" << o.out;
  }
}

TEST_F(BenchTest, QuickRunWithoutIpoptOrScaling) {
  const fs::path json_path = file("bench.json");
  const Outcome o =
      bench({"--laps", "0.05", "--skip-ipopt", "--no-scaling", "--json", json_path.string()});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  expect_tables(o);
  EXPECT_EQ(o.out.find("Horizon scaling"), std::string::npos) << o.out;

  const json j = json::parse(read_text(json_path));
  expect_common_shape(j, false);
  EXPECT_EQ(j.at("scenario"), "wet-grass");  // the default
  EXPECT_EQ(j.at("qp"), "riccati");
  EXPECT_EQ(j.at("horizon_steps").get<int>(), 30);
  EXPECT_DOUBLE_EQ(j.at("laps").get<double>(), 0.05);
  EXPECT_TRUE(j.at("scaling").is_null());
  int unmeasured = 0;
  for (const json& g : j.at("goals")) unmeasured += g.at("value").is_null() ? 1 : 0;
  EXPECT_EQ(unmeasured, 2);  // ipopt/rti and N = 120
}

TEST_F(BenchTest, SmallRunWithIpoptAndScaling) {
  const fs::path json_path = file("bench.json");
  const Outcome o = bench(
      {"--laps", "0.02", "--seed", "3", "--agent-threads", "2", "--json", json_path.string()});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  expect_tables(o);
  EXPECT_NE(o.out.find("Horizon scaling"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("condensed"), std::string::npos) << o.out;

  const json j = json::parse(read_text(json_path));
  expect_common_shape(j, true);
  EXPECT_EQ(j.at("seed").get<int>(), 3);
  EXPECT_EQ(j.at("agent_threads").get<int>(), 2);
  const json& scaling = j.at("scaling");
  EXPECT_DOUBLE_EQ(scaling.at("laps").get<double>(), 0.02);  // min(0.25, --laps)
  ASSERT_EQ(scaling.at("rows").size(), 16u);                 // 2 series x 2 QP methods x 4 horizons
  std::set<int> horizons;
  std::set<std::string> series, qps;
  for (const json& r : scaling.at("rows")) {
    horizons.insert(r.at("horizon_steps").get<int>());
    series.insert(r.at("series").get<std::string>());
    qps.insert(r.at("qp").get<std::string>());
    expect_positive(r.at("dt_s"), "dt_s");
    EXPECT_GT(r.at("samples").get<int>(), 0);
    for (const char* key : {"preparation_us", "feedback_us", "overall_us"}) {
      expect_positive(r.at(key), key);
    }
    if (r.at("series") == "N*Ts=3s") {
      EXPECT_NEAR(r.at("horizon_steps").get<int>() * r.at("dt_s").get<double>(), 3.0, 1e-9);
    } else {
      EXPECT_DOUBLE_EQ(r.at("dt_s").get<double>(), 0.1);
    }
  }
  EXPECT_EQ(horizons, (std::set<int>{15, 30, 60, 120}));
  EXPECT_EQ(series, (std::set<std::string>{"N*Ts=3s", "Ts=0.1s"}));
  EXPECT_EQ(qps, (std::set<std::string>{"riccati", "condensed"}));
  for (const json& g : j.at("goals")) EXPECT_FALSE(g.at("value").is_null()) << g;
}

struct BadBenchArgs {
  std::string name;
  std::vector<std::string> args;
  std::vector<std::string> mentions;  ///< Substrings stderr must contain.
};

void PrintTo(const BadBenchArgs& b, std::ostream* os) { *os << b.name; }

class BenchBadArgsTest : public BenchTest, public ::testing::WithParamInterface<BadBenchArgs> {};

TEST_P(BenchBadArgsTest, ExitsTwoNamingTheFlag) {
  std::vector<std::string> args = GetParam().args;
  for (auto& a : args) {
    if (a.rfind("@DIR@", 0) == 0) a = (dir_ / a.substr(5)).string();
  }
  const Outcome o = bench(args);
  EXPECT_EQ(o.exit_code, 2) << o.err;
  for (const auto& m : GetParam().mentions) {
    EXPECT_NE(o.err.find(m), std::string::npos) << "missing '" << m << "' in:\n" << o.err;
  }
  EXPECT_EQ(o.err.find("hitch: running"), std::string::npos) << "ran anyway:\n" << o.err;
}

INSTANTIATE_TEST_SUITE_P(
    Bench, BenchBadArgsTest,
    ::testing::Values(
        BadBenchArgs{"AgentThreadsThree", {"--agent-threads", "3"}, {"--agent-threads", "got 3"}},
        BadBenchArgs{"AgentThreadsZero", {"--agent-threads", "0"}, {"--agent-threads", "got 0"}},
        BadBenchArgs{"ZeroLaps", {"--laps", "0"}, {"--laps", "got 0"}},
        BadBenchArgs{"UnknownQp", {"--qp", "qpoases"}, {"--qp", "'qpoases'"}},
        BadBenchArgs{"UnknownScenario", {"--scenario", "mud"}, {"--scenario", "'mud'"}},
        BadBenchArgs{"ZeroHorizon", {"--horizon", "0"}, {"--horizon", "got 0"}},
        BadBenchArgs{"NegativeDt", {"--dt", "-1"}, {"--dt", "got -1"}},
        BadBenchArgs{"NegativeSeed", {"--seed", "-3"}, {"--seed", "-3"}},
        BadBenchArgs{"JsonInMissingDirectory",
                     {"--json", "@DIR@no/such/dir/b.json"},
                     {"--json", "no/such/dir/b.json"}},
        BadBenchArgs{"UnknownFlag", {"--threads", "2"}, {"--threads"}}),
    [](const ::testing::TestParamInfo<BadBenchArgs>& param_info) { return param_info.param.name; });

}  // namespace

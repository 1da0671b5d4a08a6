#include "bench.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "bench_results.hpp"
#include "hitch/simulation/run.hpp"
#include "steady_clock.hpp"
#include "thread_pair_runner.hpp"

namespace hitch::app {
namespace {

using namespace bench_detail;  // NOLINT: the bench's own private types

// ---------------------------------------------------------------------------------------------
// Measuring

std::string describe_run(const simulation::SimulationOptions& o, int agent_threads) {
  const control::ControllerOptions& c = o.runtime.controller;
  return std::string(control::to_string(c.structure)) + " (" +
         std::string(control::to_string(c.solver)) +
         ", N = " + std::to_string(c.horizon.horizon_steps) + ", " +
         std::string(control::to_string(c.rti.qp)) + ", " + std::to_string(agent_threads) +
         " agent thread(s))";
}

/// One simulated run of the shipped loop timed with the SteadyClock, the agents one after the
/// other or on two threads. Everything comes from the loop's telemetry over the engaged
/// samples: the agents' phases and the whole sample's wall time (preparation_wall +
/// feedback_wall of the controller).
LapTimes run_lap(const simulation::SimulationOptions& options, int agent_threads) {
  const SteadyClock clock;
  std::unique_ptr<ThreadPairRunner> pair;
  if (agent_threads == 2) pair = std::make_unique<ThreadPairRunner>();

  const std::string what = describe_run(options, agent_threads);
  std::cerr << "hitch: running " << what << " on " << options.vehicle.scenario.name << "...\n";
  const simulation::SimulationResult r =
      simulation::run_simulation(options, &clock, nullptr, pair.get());
  LapTimes lap;
  lap.samples = r.summary.metrics.samples;
  lap.solver_failures = r.summary.metrics.solver_failures;
  lap.agents = r.summary.metrics.timing;
  lap.sample_wall = r.summary.metrics.overall_wall;
  if (r.end != simulation::RunEnd::kLapsCompleted) {
    std::cerr << "hitch: warning: " << what << ": " << simulation::describe_end(r) << "\n";
  }
  if (lap.solver_failures > 0) {
    std::cerr << "hitch: warning: " << what << ": " << lap.solver_failures
              << " agent-samples without a successful solve\n";
  }
  return lap;
}

/// Runs structure `s` with `solver` from now on.
void select(simulation::SimulationOptions& options, ControllerStructure s,
            control::SolverKind solver) {
  options.runtime.controller.structure = s;
  options.runtime.initial_mode = runtime::mode_of(s);
  options.runtime.controller.solver = solver;
}

StructureTimes measure_structure(simulation::SimulationOptions options, ControllerStructure s,
                                 const BenchArgs& args) {
  StructureTimes t;
  t.structure = s;
  select(options, s, control::SolverKind::kRti);
  const bool two_agents = s != ControllerStructure::kCentralized;
  t.rti_threads = two_agents ? args.agent_threads : 1;
  t.rti = run_lap(options, t.rti_threads);
  if (two_agents) t.rti_other = run_lap(options, 3 - t.rti_threads);
  if (!args.skip_ipopt) {
    select(options, s, control::SolverKind::kIpopt);
    t.ipopt = run_lap(options, 1);
  }
  return t;
}

}  // namespace

double bench_detail::scaling_laps(const BenchArgs& args) {
  return std::min(kScalingMaxLaps, args.laps);
}

namespace {

std::vector<ScalingRow> measure_scaling(simulation::SimulationOptions options,
                                        const BenchArgs& args) {
  select(options, ControllerStructure::kCentralized, control::SolverKind::kRti);
  options.laps = scaling_laps(args);
  std::vector<ScalingRow> rows;
  for (const bool fixed_length : {true, false}) {
    for (const RtiQpMethod qp : kQpMethods) {
      for (const int n : kScalingHorizons) {
        ScalingRow row;
        row.series = fixed_length ? "N*Ts=3s" : "Ts=0.1s";
        row.qp = qp;
        row.horizon_steps = n;
        row.dt_s = fixed_length ? kScalingHorizonLength_s / n : kScalingFixedDt_s;
        options.runtime.controller.rti.qp = qp;
        options.runtime.controller.horizon.horizon_steps = n;
        set_sample_time(options, row.dt_s);
        const LapTimes lap = run_lap(options, 1);
        row.samples = lap.samples;
        row.solver_failures = lap.solver_failures;
        if (!lap.agents.empty()) row.times = lap.agents.front();
        rows.push_back(row);
      }
    }
  }
  return rows;
}

// ---------------------------------------------------------------------------------------------
// Arguments and files

/// The options of the runs, validated by the same code as `sim` (messages name the flags).
simulation::SimulationOptions make_options(const BenchArgs& args) {
  RunArgs run;
  run.scenario = args.scenario;
  run.seed = args.seed;
  run.laps = args.laps;
  run.horizon_steps = args.horizon_steps;
  run.dt_s = args.dt_s;
  run.qp = args.qp;
  run.agent_threads = args.agent_threads;
  run.config_path = args.config_path;
  run.settings = args.settings;
  return make_run_plan(run, false).options;
}

/// The 1-minute load average (/proc/loadavg), NaN where unavailable: printed with the figures,
/// because on a shared 2-core machine it says how much the timings can be trusted.
double load_average() {
  std::ifstream in("/proc/loadavg");
  double one_minute = kNaN;
  if (!(in >> one_minute)) return kNaN;
  return one_minute;
}

/// Opens --json before anything runs (std::invalid_argument naming the flag and the path).
std::unique_ptr<std::ofstream> open_json(const std::string& path) {
  if (path.empty()) return nullptr;
  errno = 0;
  auto out = std::make_unique<std::ofstream>(path, std::ios::out | std::ios::trunc);
  if (!out->is_open()) {
    const int err = errno;
    throw std::invalid_argument("--json: cannot open '" + path + "' for writing" +
                                (err != 0 ? std::string(" (") + std::strerror(err) + ")" : ""));
  }
  return out;
}

void write_json(std::ofstream& out, const std::string& path, const json& j) {
  out << j.dump(2) << '\n';
  out.close();
  if (out.fail()) throw std::runtime_error("--json: writing '" + path + "' failed");
}

}  // namespace

CLI::App* add_bench_subcommand(CLI::App& app, BenchArgs& a) {
  CLI::App* cmd =
      app.add_subcommand("bench", "Time the real-time iteration against Ipopt and the paper");
  cmd->add_option(
         "--scenario", a.scenario,
         "Plant scenario: " +
             [] {
               std::string s;
               for (const auto& n : control::scenario_names()) s += (s.empty() ? "" : ", ") + n;
               return s;
             }())
      ->capture_default_str()
      ->type_name("NAME");
  cmd->add_option("--seed", a.seed, "Seed of the plant's random processes")
      ->check(digits_only())
      ->capture_default_str()
      ->type_name("N");
  cmd->add_option("--laps", a.laps,
                  "Laps of each per-agent run, in (0, 1000]; scaling rows use min(0.25, X)")
      ->capture_default_str()
      ->type_name("X");
  cmd->add_option("--horizon", a.horizon_steps, "Prediction horizon N of the per-agent runs")
      ->capture_default_str()
      ->type_name("N");
  cmd->add_option("--dt", a.dt_s, "Sample time Ts of the per-agent runs, s, > 0")
      ->capture_default_str()
      ->type_name("S");
  cmd->add_option("--qp", a.qp, "QP method of the rti solver: riccati, condensed")
      ->capture_default_str()
      ->type_name("NAME");
  cmd->add_option("--agent-threads", a.agent_threads,
                  std::string(kAgentThreadsHelp) +
                      ". Here: the threads of the per-agent table; the wall-time table has both")
      ->capture_default_str()
      ->type_name("1|2");
  cmd->add_option("--config", a.config_path, kConfigHelp)->type_name("FILE");
  cmd->add_option("--set", a.settings, kSetHelp)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->type_name("KEY=VALUE");
  cmd->add_option("--json", a.json_path, "Write the figures as JSON (times in us)")
      ->type_name("FILE");
  cmd->add_flag("--skip-ipopt", a.skip_ipopt, "Do not run Ipopt (quick runs; no ipopt/rti)");
  cmd->add_flag("--scaling,!--no-scaling", a.scaling,
                "Measure the horizon scaling (default) or not");
  return cmd;
}

int run_bench(const BenchArgs& args) {
  const simulation::SimulationOptions options = make_options(args);
  const std::unique_ptr<std::ofstream> json_file = open_json(args.json_path);
  const double load_before = load_average();

  std::vector<StructureTimes> all;
  for (const ControllerStructure s : kStructures)
    all.push_back(measure_structure(options, s, args));
  std::optional<std::vector<ScalingRow>> scaling;
  if (args.scaling) scaling = measure_scaling(options, args);
  const std::vector<Goal> goals =
      evaluate_goals(all, scaling ? *scaling : std::vector<ScalingRow>{});

  const double load_after = load_average();
  if (json_file) {
    write_json(*json_file, args.json_path,
               bench_json(args, all, scaling, goals, load_before, load_after));
  }
  char head[256];
  std::snprintf(head, sizeof head,
                "hitch bench: scenario %s, seed %llu, %g lap(s), N = %d, Ts = %g s, qp %s, "
                "agent threads %d%s\n",
                args.scenario.c_str(), static_cast<unsigned long long>(args.seed), args.laps,
                args.horizon_steps, args.dt_s, args.qp.c_str(), args.agent_threads,
                args.skip_ipopt ? ", without ipopt" : "");
  char load[160];
  std::snprintf(load, sizeof load,
                "Load average (1 min) %.2f before, %.2f after; quote medians, the machine is "
                "shared and noisy.\n\n",
                load_before, load_after);
  std::cout << head << load << format_agents(all, args) << "\n" << format_walls(all) << "\n";
  if (scaling) std::cout << format_scaling(*scaling, args) << "\n";
  std::cout << format_goals(goals);
  return kExitOk;
}

}  // namespace hitch::app

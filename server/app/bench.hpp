#pragma once
/// \file
/// `hitch bench`: the real-time iteration's timing against Ipopt and the paper,
/// measured in one invocation on simulated runs of the shipped control loop against the virtual
/// vehicle (hitch::simulation), timed with the SteadyClock. Every figure is over the engaged
/// samples.
///
/// 1. Per structure and agent: preparation / feedback / overall median, p95 and max over the
///    lap for rti (with --qp and --agent-threads) and ipopt, the ratio ipopt/rti of the medians
///    and the paper's Table II as ratios paper/rti. Then the wall time of a whole sample
///    (preparation_wall + feedback_wall) per structure with the agents on one and on two
///    threads.
/// 2. Horizon scaling (unless --no-scaling): the centralized rti step for N = 15, 30, 60, 120,
///    once with N * Ts = 3 s and once with Ts = 0.1 s, riccati and condensed, over min(0.25,
///    --laps) lap each.
/// 3. The timing goals and whether each is met.
///
/// JSON (--json), times in MICROSECONDS, ratios dimensionless:
/// ```
/// {"scenario": "wet-grass", "seed": 1, "laps": 1, "horizon_steps": 30, "dt_s": 0.1,
///  "qp": "riccati", "agent_threads": 1, "ipopt": true,
///  "agents": [{"structure": "centralized", "agent": "centralized", "samples": 1778,
///              "solver_failures": 0,                          // of the rti run's agents
///              "rti_us": {"preparation": {"median": 0, "p95": 0, "max": 0},
///                         "feedback": {...}, "overall": {...}},
///              "ipopt_us": {...same shape...},               // null with --skip-ipopt
///              "ipopt_over_rti": {"feedback": 0, "overall": 0},  // null with --skip-ipopt
///              "paper_ms": {"preparation": 0, "feedback": 0, "overall": 0},
///              "paper_over_rti": {"preparation": 0, "feedback": 0, "overall": 0}}, ...],
///  "sample_wall_us": [{"structure": "centralized", "agent_threads": 1, "samples": 1778,
///                      "median": 0, "p95": 0, "max": 0}, ...],
///  "scaling": {"laps": 0.25,                                  // null with --no-scaling
///              "rows": [{"series": "N*Ts=3s" | "Ts=0.1s", "qp": "riccati" | "condensed",
///                        "horizon_steps": 15, "dt_s": 0.2, "samples": 0, "solver_failures": 0,
///                        "preparation_us": 0, "feedback_us": 0, "overall_us": 0}, ...]},
///  "goals": [{"goal": "...", "value": 0, "limit": 0, "met": true}, ...],
///  "load_average": {"before": 0.5, "after": 0.7}}  // 1-minute, /proc/loadavg; null if absent
/// ```
/// Ipopt does its whole solve in the feedback phase, so there is no preparation ratio. The
/// scaling rows hold medians. A goal that was not measured (--skip-ipopt, --no-scaling) has
/// "value" and "met" null. "sample_wall_us" has one row for the centralized structure (one
/// agent, no second thread) and two (agent_threads 1 and 2) for each of the other two.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "cli.hpp"

namespace hitch::app {

/// Options of `hitch bench` as typed on the command line.
struct BenchArgs {
  std::string scenario = "wet-grass";  ///< --scenario
  std::uint64_t seed = 1;              ///< --seed
  double laps = 1.0;                   ///< --laps: of the per-agent and wall-time runs.
  int horizon_steps = control::HorizonOptions{}.horizon_steps;  ///< --horizon
  double dt_s = control::HorizonOptions{}.dt_s;                 ///< --dt, s
  std::string qp = "riccati";                                   ///< --qp
  int agent_threads = kDefaultAgentThreads;                     ///< --agent-threads
  std::string json_path;                                        ///< --json; empty = none.
  bool skip_ipopt = false;                                      ///< --skip-ipopt
  bool scaling = true;                                          ///< --scaling / --no-scaling
  std::string config_path;            ///< --config FILE, as for sim (RunArgs::config_path).
  std::vector<std::string> settings;  ///< --set KEY=VALUE, as for sim (RunArgs::settings).
};

/// Adds the `bench` subcommand and its options, bound to `args`, to `app`.
CLI::App* add_bench_subcommand(CLI::App& app, BenchArgs& args);

/// Runs the benchmark: tables on stdout, progress on stderr, JSON to --json. Throws
/// std::invalid_argument naming the flag for bad arguments or an unwritable --json file
/// (before anything runs), std::runtime_error on a write error.
[[nodiscard]] int run_bench(const BenchArgs& args);

}  // namespace hitch::app

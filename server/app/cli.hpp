#pragma once
/// \file
/// The `hitch` command line (CLI11): `hitch sim` runs the shipped control loop against the
/// virtual vehicle on simulated time (hitch::simulation; sim_command.hpp), `hitch compare` the
/// three NMPC structures on the same scenario and seeds next to the paper's field figures,
/// `hitch bench` times the real-time iteration (bench.hpp), `hitch serve` runs the on-vehicle
/// service (serve_command.hpp) and `hitch vehicle` the virtual vehicle as a CAN node
/// (vehicle_command.hpp).
///
/// Exit codes: 0 success (and `--help`, `--version`); 2 bad arguments (CLI11 parse errors,
/// unknown controller/scenario/solver, out-of-range numbers, an output file that cannot be
/// opened, any std::invalid_argument from option validation), also when no subcommand is given;
/// 1 any other failure.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "hitch/simulation/options.hpp"

namespace hitch::app {

inline constexpr int kExitOk = 0;       ///< Success.
inline constexpr int kExitFailure = 1;  ///< Runtime failure (e.g. a write error).
inline constexpr int kExitUsage = 2;    ///< Bad arguments.

/// --agent-threads default: 1 (the agents of a structure one after the other), chosen by
/// measurement with `hitch bench` on the 2-core development machine (docs/benchmarks.md): an
/// agent's phase takes ~10 us, but between samples the worker thread goes to sleep, and waking
/// it costs ~60 us here, so a whole decentralized sample takes ~68 us on two threads against
/// ~21 us on one. Two threads only win (0.8x) when the worker busy-waits through the whole
/// sample period, i.e. burns a core, which a 10 Hz loop on two cores cannot afford.
inline constexpr int kDefaultAgentThreads = 1;

/// Help text of --agent-threads (sim, compare, bench).
inline constexpr const char* kAgentThreadsHelp =
    "Threads for the two agents of a structure: 1 (one after the other) or 2 (a worker thread; "
    "rti solver only, Ipopt is not thread-safe). Default 1, measured: waking the worker for a "
    "~10 us agent phase costs ~60 us on a 2-core computer (docs/benchmarks.md)";

/// Help texts of --config and --set (sim, compare, bench).
inline constexpr const char* kConfigHelp =
    "A hitch serve configuration file (TOML or JSON): the keys it sets in [guidance], "
    "[controller], [estimator], [loop], [supervisor] and [vehicle] apply to the simulated loop, "
    "on top of the other flags";
inline constexpr const char* kSetHelp =
    "KEY=VALUE: one key of the configuration file in those sections, after --config "
    "(repeatable), e.g. controller.model.actuator_lag=true";

/// Throws std::invalid_argument "--agent-threads must be 1 or 2 (got N)" for other values.
void check_agent_threads(int agent_threads);

/// Options of `sim` and `compare` as typed on the command line (names, not enums), so that the
/// messages of make_run_plan() can name the flag and the value.
struct RunArgs {
  std::string controller;  ///< --controller: "centralized", "decentralized", "distributed".
  std::string scenario;    ///< --scenario: one of control::scenario_names().
  std::uint64_t seed = 1;  ///< --seed: seed of every random process of the plant.
  /// --seeds A-B (compare only): every seed from A to B instead of --seed; empty: --seed.
  std::string seeds;
  double laps = 1.0;  ///< --laps: laps of a closed path to drive, in (0, 1000].
  /// --trajectory: a trajectory file (trajectory_file.hpp) to follow instead of the figure-8.
  std::string trajectory_path;
  /// --start-s: the tractor starts on the path at this arc length, m, aligned with it, the
  /// trailer L_d + L_i behind; on an open path in [L_d + L_i, length).
  double start_s_m = 5.0;
  int horizon_steps = control::HorizonOptions{}.horizon_steps;  ///< --horizon: N >= 1.
  /// --dt: sample time Ts = the loop's period, s, in (0.01, 1] (runtime::LoopOptions).
  double dt_s = control::HorizonOptions{}.dt_s;
  std::string solver = "rti";  ///< --solver: "rti" (real-time iteration) or "ipopt".
  std::string qp = "riccati";  ///< --qp: the RTI's QP method, "riccati" or "condensed".
  /// --estimator: the moving horizon estimator's solver, "rti" (real-time Gauss-Newton) or
  /// "ipopt" (the same NLP to convergence, the reference).
  std::string estimator = "rti";
  std::string hessian = "gauss-newton";  ///< --hessian: Ipopt's Hessian, or "exact".
  /// --model: the kinematics the controllers and the estimator predict with, "steered-axle" or
  /// "paper" (eq. 1); empty = the scenario's plant kinematics (paper only for `ideal`).
  std::string model;
  /// --agent-threads: 1, or 2 to run the two agents of a structure on two threads
  /// (ThreadPairRunner; used by the rti solver only, Ipopt is not thread-safe).
  int agent_threads = kDefaultAgentThreads;
  /// --bump-sigma: overrides the scenario's bump yaw-rate std, rad/s, when bump_sigma_set.
  double bump_sigma_radps = 0.0;
  bool bump_sigma_set = false;
  /// --rho-trailer: rho_2 of the cooperative distributed tractor (eq. 28), > 0.
  double rho_trailer = control::NmpcWeights{}.rho_trailer;
  std::string json_path;  ///< --json: summary output file; empty = none.
  std::string csv_path;   ///< --csv: per-sample output file (sim only); empty = none.
  /// --config FILE: a `hitch serve` configuration file (TOML or JSON); the keys it sets in
  /// [guidance], [controller], [estimator], [loop], [supervisor] and [vehicle] apply to the
  /// simulated control loop (so that it runs what a vehicle is configured with), on top of the
  /// flags above; its other sections are read and checked but not used. Empty: none.
  std::string config_path;
  /// --set KEY=VALUE (repeatable, after --config): one key of the configuration file's schema
  /// in those sections, e.g. controller.model.actuator_lag=true or
  /// controller.weights.trailer_q=[1,1,0]; VALUE is a TOML value (a bare word is a string).
  std::vector<std::string> settings;
};

/// What one simulated run of `sim`, `compare` or `bench` runs.
struct RunPlan {
  /// The simulation: the runtime's defaults with the flags applied (the controllers, the
  /// estimator solver and the kinematics it assumes, matched to the scenario's plant as the
  /// scenario's own speed; loop period Ts; engage at start), the vehicle (scenario, seed,
  /// start), the path (always set: the figure-8 or the trajectory) and the laps.
  simulation::SimulationOptions options;
  std::string path_name;  ///< "figure-8" or the trajectory's name.
};

/// Sets the sample time Ts (--dt) of `options`: the controllers' shooting interval, the loop's
/// period, and what the runtime and the vehicle bound by the period (the GNSS phase step at
/// most period / 10, the watchdog and the vehicle's command timeout at least twice the period;
/// otherwise their defaults). Does not validate.
void set_sample_time(simulation::SimulationOptions& options, double dt_s);

/// Checks `args` and builds the run; `args.controller` is used (and checked) only when
/// `with_controller` (else the structure is centralized). Reads and imports --trajectory.
/// Throws std::invalid_argument whose message names the flag and the value, e.g. "--laps must
/// be finite and in (0, 1000] (got 0)" or "--scenario: unknown scenario 'x' (known: ideal,
/// wet-grass, constant-slip)"; then validates the simulation options. Does not touch the
/// output files.
[[nodiscard]] RunPlan make_run_plan(const RunArgs& args, bool with_controller);

/// A CLI11 validator accepting decimal digits only: CLI11 would wrap "-3" into a huge unsigned
/// seed. Its message: "must be a non-negative integer (got '-3')".
CLI::Validator digits_only();

/// Parses the command line and runs the subcommand; returns the exit code (see the file
/// comment). Tables go to stdout, progress and errors ("hitch: error: <message>") to stderr.
/// Catches every std::exception.
[[nodiscard]] int run_cli(int argc, char** argv);

}  // namespace hitch::app

#pragma once
/// \file
/// The `hitch` command line (CLI11): `hitch sim` runs one closed loop on the figure-8, `hitch
/// compare` runs the three NMPC structures on the same scenario and seed and prints them next to
/// the paper's field figures.
///
/// Exit codes: 0 success (and `--help`, `--version`); 2 bad arguments (CLI11 parse errors,
/// unknown controller/scenario/solver, out-of-range numbers, an output file that cannot be
/// opened, any std::invalid_argument from option validation), also when no subcommand is given;
/// 1 any other failure.

#include <cstdint>
#include <string>

#include "hitch/control/sim/closed_loop.hpp"

namespace hitch::app {

inline constexpr int kExitOk = 0;       ///< Success.
inline constexpr int kExitFailure = 1;  ///< Runtime failure (e.g. a write error).
inline constexpr int kExitUsage = 2;    ///< Bad arguments.

/// Options of `sim` and `compare` as typed on the command line (names, not enums), so that the
/// messages of make_closed_loop_options() can name the flag and the value.
struct RunArgs {
  std::string controller;  ///< --controller: "centralized", "decentralized", "distributed".
  std::string scenario;    ///< --scenario: one of control::scenario_names().
  std::uint64_t seed = 1;  ///< --seed: seed of every random process of the plant.
  double laps = 1.0;       ///< --laps: figure-8 laps to drive, in (0, 1000].
  int horizon_steps = control::HorizonOptions{}.horizon_steps;  ///< --horizon: N >= 1.
  double dt_s = control::HorizonOptions{}.dt_s;                 ///< --dt: sample time Ts, s; > 0.
  std::string solver = "ipopt";                                 ///< --solver: "ipopt".
  std::string hessian = "gauss-newton";  ///< --hessian: Ipopt's Hessian, or "exact".
  /// --bump-sigma: overrides the scenario's bump yaw-rate std, rad/s, when bump_sigma_set.
  double bump_sigma_radps = 0.0;
  bool bump_sigma_set = false;
  /// --rho-trailer: rho_2 of the cooperative distributed tractor (eq. 28), > 0.
  double rho_trailer = control::NmpcWeights{}.rho_trailer;
  std::string json_path;  ///< --json: summary output file; empty = none.
  std::string csv_path;   ///< --csv: per-sample output file (sim only); empty = none.
};

/// Checks `args` and builds the closed-loop options of one run; `args.controller` is used (and
/// checked) only when `with_controller`. Throws std::invalid_argument whose message names the
/// flag and the value, e.g. "--laps must be finite and in (0, 1000] (got 0)" or "--scenario:
/// unknown scenario 'x' (known: ideal, wet-grass, constant-slip)"; then runs
/// ClosedLoopOptions::validate(). Does not touch the output files.
[[nodiscard]] control::ClosedLoopOptions make_closed_loop_options(const RunArgs& args,
                                                                  bool with_controller);

/// Parses the command line and runs the subcommand; returns the exit code (see the file
/// comment). Tables go to stdout, progress and errors ("hitch: error: <message>") to stderr.
/// Catches every std::exception.
[[nodiscard]] int run_cli(int argc, char** argv);

}  // namespace hitch::app

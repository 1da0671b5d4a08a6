#pragma once
/// \file
/// `hitch vehicle`: the virtual vehicle (hitch::vehicle) as a process of its own that speaks only
/// CAN frames over a transport, for the control runtime in another process
/// (docs/virtual-vehicle.md):
///
///     hitch vehicle --transport 'udp://127.0.0.1:PORT?local=127.0.0.1:LOCAL' --scenario wet-grass
///                   [--seed N] [--laps X] [--start-s M] [--origin LAT,LON] [--json FILE]
///
/// Runs in real time until SIGINT or SIGTERM, --laps of true progress, or the transport going
/// down; SIGUSR1 toggles the operator lockout. One progress line per 10 s on stderr. At exit
/// --json gets the TRUE tracking summary in the `hitch sim --json` shape (summary_json.hpp) with
/// "controller" and "solver" "unknown", plus an object
/// ```
/// "vehicle": {"stop_reason": "stop requested" | "laps reached" | "transport down",
///             "transport": "udp://...", "time_s": 0, "progress_m": 0, "laps": 0,
///             "operator_lockout": false,
///             "frames": {"received": 0, "accepted": 0, "emitted": 0, "encode_errors": 0,
///                        "ignored": {"foreign_source": 0, "unknown_pgn": 0,
///                                    "wrong_destination": 0},
///                        "rejected": {"checksum": 0, "repeated": 0, "stale": 0,
///                                     "e2e_other": 0, "malformed": 0},
///                        "e2e_counter_gaps": 0, "e2e_lost_frames": 0},
///             "commands": {"guidance_applied": 0, "trailer_applied": 0, "heartbeats": 0,
///                          "ignored_lockout": 0, "timeouts": 0},
///             "loop": {"ticks": 0, "late_ticks": 0, "frames_sent": 0, "send_failures": 0,
///                      "receive_errors": 0, "duration_s": 0}}
/// ```
/// Exit codes as cli.hpp: 0 after a signal or --laps, 1 when the transport went down or on a
/// write error, 2 for bad arguments (also `inproc`, which only `hitch serve` can wire, and a
/// transport that cannot be opened).

#include <CLI/CLI.hpp>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "hitch/vehicle/vehicle_loop.hpp"
#include "hitch/vehicle/virtual_vehicle.hpp"
#include "hitch/vehicle/virtual_vehicle_options.hpp"

namespace hitch::app {

/// Options of `hitch vehicle` as typed on the command line.
struct VehicleArgs {
  std::string transport;   ///< --transport URI (transport_uri.hpp); not `inproc`.
  std::string scenario;    ///< --scenario NAME: one of control::scenario_names().
  std::uint64_t seed = 1;  ///< --seed N.
  double laps = 0.0;       ///< --laps X: stop after X laps of true progress, when laps_set.
  bool laps_set = false;   ///< --laps given; otherwise run until a signal.
  double start_s_m = vehicle::VirtualVehicleOptions{}.start_s_m;  ///< --start-s M, m.
  std::string origin;     ///< --origin LAT,LON in degrees; empty = vio::kDefaultFieldOrigin.
  std::string json_path;  ///< --json FILE; empty = none.
};

/// Adds the `vehicle` subcommand and its options, bound to `args`, to `app`.
CLI::App* add_vehicle_subcommand(CLI::App& app, VehicleArgs& args);

/// The vehicle's options from `args`. Throws std::invalid_argument naming the flag, e.g.
/// "--origin must be LAT,LON in degrees (got 'x')" or "--scenario: unknown scenario 'x' (known:
/// ideal, wet-grass, constant-slip)". Does not open anything.
[[nodiscard]] vehicle::VirtualVehicleOptions make_vehicle_options(const VehicleArgs& args);

/// The "vehicle" object of the JSON output (see the file comment).
[[nodiscard]] nlohmann::json vehicle_report_json(const vehicle::VirtualVehicle& vehicle,
                                                 const vehicle::VehicleLoopResult& loop,
                                                 const std::string& transport_name);

/// Runs the subcommand (see the file comment); returns the exit code. Throws
/// std::invalid_argument for bad arguments (before anything runs) and std::runtime_error on a
/// write error; run_cli() maps them to exit codes 2 and 1.
[[nodiscard]] int run_vehicle(const VehicleArgs& args);

}  // namespace hitch::app

#pragma once
/// \file
/// `hitch serve`: the on-vehicle service. Loads the configuration (serve_config.hpp), opens the
/// vehicle transport, starts the control runtime (hitch::runtime) and consumes its telemetry and
/// events (log lines, optional CSV):
///
///     hitch serve [--config FILE] [--http ADDR:PORT] [--data DIR] [--can IFACE | --transport URI]
///                 [--scenario NAME] [--seed N] [--telemetry-csv FILE] [--duration S]
///                 [--print-config]
///
/// The embedded default (transport `inproc`) runs the virtual vehicle (hitch::vehicle) on its
/// own thread over a socketpair, so a new user needs no CAN hardware; it engages by itself once
/// the estimator has warmed up. `--can can0` uses SocketCAN, `--transport udp://...` talks to
/// `hitch vehicle` or a cannelloni bridge. The HTTP API (/api/v1, docs/api.md) and, when its
/// files are found, the field dashboard (/) are served on --http (default: http.listen).
///
/// An operator engages with `POST /api/v1/engage` and disengages with `POST /api/v1/disengage`;
/// as an alternative without HTTP, SIGUSR1 engages and SIGUSR2 disengages (`kill -USR1 <pid>`),
/// and the answer to a signal (accepted, or refused with the reason and faults) is logged. With a
/// real bus, guidance never engages by itself unless the configuration says so.
///
/// Runs until SIGINT/SIGTERM or --duration seconds, then leaves the actuators holding with
/// guidance "not intended to steer" and prints the loop statistics (lateness, GNSS-to-command
/// latency: median and p99). Exit codes as cli.hpp: 0 after a signal or --duration, 1 when the
/// transport cannot be opened (e.g. no CAN in the kernel) or a file cannot be written, 2 for a
/// bad command line or configuration.

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "serve_config.hpp"

namespace hitch::app {

struct ServeArgs {
  std::string config_path;    ///< --config: TOML or JSON; empty = the defaults.
  ServeOverrides overrides;   ///< --http, --data, --can, --transport, --scenario, --seed.
  std::string telemetry_csv;  ///< --telemetry-csv: one row per control sample; empty = none.
  double duration_s = 0.0;    ///< --duration: stop after this long, s; 0 = until a signal.
  bool print_config = false;  ///< --print-config: print the effective configuration and exit.
};

CLI::App* add_serve_subcommand(CLI::App& app, ServeArgs& args);
[[nodiscard]] int run_serve(const ServeArgs& args);

}  // namespace hitch::app

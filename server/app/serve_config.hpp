#pragma once
/// \file
/// The configuration of `hitch serve`: one file (TOML or JSON, the same schema) that maps onto
/// runtime::RuntimeOptions plus the service's own settings (transport, embedded simulation, HTTP
/// address, data folder, log level), and the command-line flags that override it.
///
/// Every key is optional and defaults to the value below; unknown keys, wrong types and
/// out-of-range values are errors naming the dotted key (a typo on a vehicle must not fall back
/// to a default silently). docs/configuration.md documents every key; deploy/hitch.example.toml
/// and deploy/hitch.example.json spell out every key at its default.
///
/// All of this runs once at start-up (it allocates and throws), never in the control loop.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "hitch/runtime/options.hpp"

namespace hitch::app {

/// Everything `hitch serve` is configured with. A default-constructed ServeConfig equals
/// default_serve_config().
struct ServeConfig {
  /// The control runtime. File sections [guidance], [controller], [estimator], [loop],
  /// [supervisor], [vehicle] (except `transport`). runtime.controller.horizon.dt_s and
  /// runtime.estimator.sample_time_s always equal runtime.loop.period_s (the file has no key for
  /// them). runtime.engage_at_start defaults to true here because the default transport is
  /// inproc: see engage_at_start_set.
  runtime::RuntimeOptions runtime = [] {
    runtime::RuntimeOptions options;
    options.engage_at_start = true;
    return options;
  }();
  /// vehicle.transport: a vio transport URI (vio/transport_uri.hpp): "inproc" (the embedded
  /// virtual vehicle over a socketpair, no CAN hardware), "can0" / "socketcan://...",
  /// "udp://HOST:PORT" (to `hitch vehicle` or a cannelloni bridge).
  std::string transport = "inproc";
  /// simulation.scenario and simulation.seed: the embedded virtual vehicle (inproc only; ignored
  /// with another transport). scenario is one of control::scenario_names().
  std::string scenario = "wet-grass";
  std::uint64_t seed = 1;  ///< 0 .. 2^63-1 in the file (TOML integers are signed 64-bit).
  /// http.listen: IPv4 HOST:PORT of the HTTP API (port 0 = ephemeral). Loopback by default:
  /// binding another address is an explicit choice (the API can engage the steering).
  std::string http_listen = "127.0.0.1:8080";
  std::string data_dir = "./data";  ///< data.dir: folder of the SQLite file; non-empty.
  std::string log_level = "info";   ///< log.level: trace, debug, info, warn, error.
  /// controller.agent_threads: 1 (the two agents of a structure one after the other) or 2 (a
  /// worker thread; rti only, Ipopt is not thread-safe). See cli.hpp kDefaultAgentThreads.
  int agent_threads = 1;
  /// True when the file sets guidance.engage_at_start. Otherwise runtime.engage_at_start follows
  /// the transport: true for inproc (the simulation drives off by itself), false for a real bus
  /// (on a vehicle an operator engages explicitly), also after a --can/--transport override.
  bool engage_at_start_set = false;
};

/// The defaults (the same as ServeConfig{}), already valid.
[[nodiscard]] ServeConfig default_serve_config();

/// Reads `file`: TOML for ".toml", JSON for ".json" (case-insensitive), anything else is an
/// error. Starts from the defaults, applies every key present, then the engage_at_start rule,
/// then validate_serve_config(). Throws std::invalid_argument with a message starting with
/// "config: " and naming the file, e.g. "config: unknown key 'loop.perod_s' in hitch.toml (line
/// 12)", "config: loop.period_s must be a number (got string \"0.1\") in hitch.toml (line 3)",
/// "config: cannot read '/etc/hitch/hitch.toml' (No such file or directory)". JSON objects with a
/// repeated key are rejected (TOML rejects them itself).
[[nodiscard]] ServeConfig load_serve_config(const std::filesystem::path& file);

/// Checks everything that is not checked key by key: the transport URI, HTTP address, scenario,
/// log level, data folder, agent threads, distinct bus addresses, then runtime.validate() (its
/// message prefixed with "config: "). Throws std::invalid_argument.
void validate_serve_config(const ServeConfig& config);

/// The command-line flags of `hitch serve` that override the file; empty = not given.
struct ServeOverrides {
  std::optional<std::string> http_listen{};    ///< --http ADDR:PORT
  std::optional<std::string> data_dir{};       ///< --data DIR
  std::optional<std::string> can_interface{};  ///< --can IFACE: transport socketcan://IFACE
  std::optional<std::string> transport{};      ///< --transport URI
  std::optional<std::string> scenario{};       ///< --scenario NAME (inproc only)
  std::optional<std::uint64_t> seed{};         ///< --seed N (inproc only)
};

/// Applies the flags given, then the engage_at_start rule, then validate_serve_config(). Throws
/// std::invalid_argument naming the flag: --can and --transport together, a --can value that is
/// not a bare interface name, a bad URI or address, an unknown scenario, --scenario or --seed
/// with a transport other than inproc (they would have no effect). `config` is unchanged when it
/// throws.
void apply_serve_overrides(ServeConfig& config, const ServeOverrides& overrides);

/// Registers --config and the flags of ServeOverrides on the `serve` subcommand.
void add_serve_flags(CLI::App& serve, std::string& config_path, ServeOverrides& overrides);

/// One paragraph for the start-up log, without prefix or newline ("transport inproc (embedded
/// virtual vehicle, ...); mode centralized, ..."): transport (and simulation), mode and
/// engagement, controller and estimator, loop period, speed, field origin, HTTP address (with a
/// warning when it is not loopback), data folder, log level.
[[nodiscard]] std::string describe(const ServeConfig& config);

/// The configuration in the file's schema as a JSON document (2-space indent, every key, file
/// order; angles in degrees where the file has degrees). Loading it gives `config` back (to
/// about 1e-12 relative for the angles). For `hitch serve --print-config` and tests.
[[nodiscard]] std::string serve_config_json(const ServeConfig& config);

}  // namespace hitch::app

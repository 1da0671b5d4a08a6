#pragma once
/// \file
/// The configuration of `hitch serve`: one file (TOML or JSON, the same schema) that maps onto
/// runtime::RuntimeOptions plus the service's own settings (transport, embedded simulation, HTTP
/// API and its live stream, data folder, log level), and the command-line flags that override it.
///
/// Every key is optional and defaults to the value below; unknown keys, wrong types and
/// out-of-range values are errors naming the dotted key (a typo on a vehicle must not fall back
/// to a default silently). docs/configuration.md documents every key; deploy/hitch.example.toml
/// and deploy/hitch.example.json spell out every key at its default.
///
/// All of this runs once at start-up (it allocates and throws), never in the control loop.

#include <CLI/CLI.hpp>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "hitch/runtime/options.hpp"

namespace hitch::app {

/// The HTTP API's settings besides its address (ServeConfig::http_listen): file sections [http]
/// and [stream]. docs/configuration.md explains the trust model (loopback, the two tokens,
/// open_reads, reverse proxies); docs/api.md how the server applies it.
struct HttpConfig {
  /// http.token: the operator token (Authorization: Bearer) for every route that changes
  /// anything. Empty: read from token_file, which is generated at first start. When set, 16 to
  /// 256 printable ASCII characters without spaces. serve_config_json() prints it as "***".
  std::string token;
  /// http.token_file: where the generated token is kept (mode 0600). Empty: <data.dir>/api-token.
  /// Not used when token is set.
  std::string token_file;
  /// http.read_token: optional read-only token (read routes from the network; 403 on changes).
  /// Same rules as token, and different from it; printed as "***" too.
  std::string read_token;
  /// http.open_reads: true: read routes need no token from any address; false: only loopback
  /// clients read without a token.
  bool open_reads = false;
  /// http.static_dir: folder of the dashboard's static files; "auto": the dashboard this build
  /// produced, if it is there (dashboard_dir.hpp); empty: none served.
  std::string static_dir = "auto";
  /// http.allowed_origins: origins besides the same origin allowed on POST and WebSocket
  /// upgrades, e.g. "http://tablet.local:8080": lower-case scheme://host[:port], scheme http or
  /// https, no path (exactly as a browser sends the Origin header).
  std::vector<std::string> allowed_origins;
  /// http.allowed_hosts: Host header values accepted ("*" = any); empty: the bound address,
  /// localhost, 127.0.0.1, [::1]. Each non-empty, without whitespace or '/'.
  std::vector<std::string> allowed_hosts;
  /// http.threads: I/O threads running the routes and the WebSocket writes, 1..16. Two, so that
  /// a long history query or a request waiting for the loop's answer does not hold up the stream.
  int threads = 2;
  std::size_t max_body_bytes = 4u << 20;   ///< http.max_body_bytes: 1 KiB .. 256 MiB.
  std::size_t max_connections = 64;        ///< http.max_connections: 1 .. 1024.
  double stream_rate_hz = 10.0;            ///< stream.rate_hz: (0, 1 / loop.period_s].
  std::size_t stream_queue_capacity = 32;  ///< stream.queue_capacity: 1 .. 4096.
};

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
  /// simulation.place_on_activated_path: the embedded virtual vehicle is brought to the start of
  /// every trajectory activated through the API (VirtualVehicle::relocate at 5 m), as a driver
  /// would before engaging. false: it stays where it is (engaging then needs it on the path).
  bool place_on_activated_path = true;
  /// http.listen: IPv4 HOST:PORT of the HTTP API (port 0 = ephemeral). Loopback by default:
  /// binding another address is an explicit choice (the API can engage the steering).
  std::string http_listen = "127.0.0.1:8080";
  /// The rest of [http], and [stream]: tokens, origins and hosts, limits, the live stream.
  HttpConfig http;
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

/// Applies the keys present in a configuration document (`text`: TOML, or JSON when `json`, the
/// file's schema) onto `config`; absent keys keep the values `config` has. Then the
/// engage_at_start rule and validate_serve_config(). Errors as load_serve_config(), naming
/// `name`; `config` is unchanged when it throws. Used by load_serve_config() (onto the defaults)
/// and by the simulation commands (onto the simulation's own defaults).
void apply_serve_config_text(ServeConfig& config, const std::string& text, bool json,
                             const std::string& name);
/// True for ".json", false for ".toml" (case-insensitive); std::invalid_argument "config: ...
/// has an unknown extension" otherwise.
[[nodiscard]] bool is_json_config_file(const std::filesystem::path& file);

/// Checks everything that is not checked key by key, and all of HttpConfig again (a ServeConfig
/// may be built in code): the transport URI, HTTP address, scenario, log level, data folder,
/// agent threads, the HTTP settings (tokens, origins, hosts, ranges; stream.rate_hz <= 1 /
/// loop.period_s), distinct bus addresses, then runtime.validate() (its message prefixed with
/// "config: "). Throws std::invalid_argument; no message contains a token's value.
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
/// warning when it is not loopback), where the token comes from (never its value), whether reads
/// are open to the network, the dashboard folder, data folder, log level.
[[nodiscard]] std::string describe(const ServeConfig& config);

/// The configuration in the file's schema as a JSON document (2-space indent, every key, file
/// order; angles in degrees where the file has degrees). Loading it gives `config` back (to
/// about 1e-12 relative for the angles), except that http.token and http.read_token, when set,
/// are written as "***" (a dump in a log must not leak a credential): loading such a dump is an
/// error until they are entered again (or removed). For `hitch serve --print-config` and tests.
[[nodiscard]] std::string serve_config_json(const ServeConfig& config);

/// The operator token's file: http.token_file, or <data.dir>/api-token (used when http.token is
/// empty; generated at first start).
[[nodiscard]] std::filesystem::path api_token_file(const ServeConfig& config);

}  // namespace hitch::app

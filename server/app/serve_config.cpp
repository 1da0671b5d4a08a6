#include "serve_config.hpp"

// One schema, two formats: the TOML (toml++) or JSON (nlohmann) document is first turned into a
// small format-neutral tree (Node, config_document.hpp), then visit_schema() walks the schema
// once with a Loader (reads and checks every key, reports unknown ones) or a Dumper (writes every
// key). Both visitors share the key names, so the file, the dump and the docs cannot drift apart.
// The schema and its two visitors belong together; the schema itself (visit_schema) is the part
// to read.

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "cli.hpp"
#include "config_document.hpp"
#include "hitch/control/sim/scenario.hpp"
#include "hitch/vio/transport_uri.hpp"

namespace hitch::app {
namespace {

using namespace config_detail;
using runtime::Mode;
using runtime::TractorAngleSource;
using std::string_view;

// ---- Value constraints -------------------------------------------------------------------------

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A finite number in an interval; an infinite bound means "no bound".
struct Range {
  double lo = -kInf;
  double hi = kInf;
  bool lo_open = false;
  bool hi_open = false;
  [[nodiscard]] bool contains(double v) const {
    return std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  [[nodiscard]] std::string text() const {
    if (hi == kInf) return "finite and " + std::string(lo_open ? "> " : ">= ") + num(lo);
    return std::string("in ") + (lo_open ? "(" : "[") + num(lo) + ", " + num(hi) +
           (hi_open ? ")" : "]");
  }
};
constexpr Range kPositive{0.0, kInf, true, false};
constexpr Range kNonNegative{0.0, kInf, false, false};

struct IntRange {
  std::int64_t lo = 0;
  std::int64_t hi = INT64_MAX;
  [[nodiscard]] std::string text() const {
    return hi == INT64_MAX
               ? "an integer >= " + std::to_string(lo)
               : "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  }
};

template <class E>
using ParseFn = std::optional<E> (*)(string_view) noexcept;
template <class E>
using NameFn = string_view (*)(E) noexcept;

/// A string key whose value is checked by a function that throws std::invalid_argument.
using TextCheck = void (*)(const std::string&);

/// What serve_config_json() writes for a token that is set.
constexpr string_view kRedacted = "***";

/// Empty when `token` is acceptable (empty = not set), else what is wrong with it, without the
/// value: "must be 16 to 256 printable characters without spaces (got 5 characters)".
std::string token_problem(const std::string& token) {
  if (token.empty()) return {};
  if (token == kRedacted) {
    return "is \"***\", the placeholder of a configuration dump: enter the token again (or "
           "remove the key)";
  }
  const bool printable = std::all_of(token.begin(), token.end(), [](unsigned char ch) {
    return ch > 0x20 && ch < 0x7F;  // printable ASCII, no space
  });
  if (!printable || token.size() < 16 || token.size() > 256) {
    return "must be 16 to 256 printable characters without spaces (got " +
           std::to_string(token.size()) + " characters)";
  }
  return {};
}

// ---- Names of enums without parse functions in their own components ----------------------------

template <class E, std::size_t K>
using NameTable = std::array<std::pair<E, string_view>, K>;

constexpr NameTable<control::MheSolverKind, 2> kMheSolvers{
    {{control::MheSolverKind::kRti, "rti"}, {control::MheSolverKind::kIpopt, "ipopt"}}};
constexpr NameTable<control::MheSteerHold, 2> kSteerHolds{
    {{control::MheSteerHold::kTrapezoidal, "trapezoidal"},
     {control::MheSteerHold::kZeroOrder, "zero-order"}}};
constexpr NameTable<control::PredictionKinematics, 2> kKinematics{
    {{control::PredictionKinematics::kSteeredAxle, "steered-axle"},
     {control::PredictionKinematics::kPaper, "paper"}}};
constexpr NameTable<bool, 2> kReferenceSpacings{
    {{true, "estimated-speed"}, {false, "commanded-speed"}}};
constexpr NameTable<control::HessianMode, 2> kHessians{
    {{control::HessianMode::kGaussNewton, "gauss-newton"},
     {control::HessianMode::kExact, "exact"}}};

template <auto& kTable>
auto table_parse(string_view name) noexcept
    -> std::optional<typename std::decay_t<decltype(kTable)>::value_type::first_type> {
  for (const auto& [value, n] : kTable) {
    if (n == name) return value;
  }
  return std::nullopt;
}
template <auto& kTable>
string_view table_name(typename std::decay_t<decltype(kTable)>::value_type::first_type v) noexcept {
  for (const auto& [value, n] : kTable) {
    if (value == v) return n;
  }
  return "?";
}

// ---- The two visitors --------------------------------------------------------------------------

/// Reads keys from the tree into the config, checking types and ranges; each section reports
/// its keys that no field read (unknown keys and sections).
class Loader {
 public:
  Loader(const Node& root, std::string file) : file_(std::move(file)) {
    open_.push_back({&root, "", {}});
  }

  template <class Body>
  void section(string_view key, Body&& body) {
    const Node* n = take(key);
    if (n != nullptr && n->kind != Node::Kind::kTable) fail(*n, key, "must be a table", true);
    open_.push_back({n, dotted(key), {}});
    body();
    close_section();
  }
  void close_root() { close_section(); }

  void number(string_view key, double& out, const Range& range) {
    if (const Node* n = take(key)) out = read_number(*n, dotted(key), range);
  }
  void degrees(string_view key, double& out_rad, const Range& range_deg) {
    if (const Node* n = take(key))
      out_rad = control::deg_to_rad(read_number(*n, dotted(key), range_deg));
  }
  template <std::size_t N>
  void numbers(string_view key, std::array<double, N>& out, const Range& range) {
    const Node* n = take(key);
    if (n == nullptr) return;
    const std::string name = dotted(key);
    if (n->kind != Node::Kind::kArray || n->items.size() != N) {
      const std::string got = n->kind == Node::Kind::kArray
                                  ? "an array of " + std::to_string(n->items.size())
                                  : show(*n);
      fail(*n, name, "must be an array of " + std::to_string(N) + " numbers (got " + got + ")");
    }
    for (std::size_t i = 0; i < N; ++i) {
      out[i] = read_number(n->items[i], name + "[" + std::to_string(i) + "]", range);
    }
  }
  template <class T>
  void integer(string_view key, T& out, IntRange range) {
    const Node* n = take(key);
    if (n == nullptr) return;
    range.hi = std::min<std::int64_t>(
        range.hi, static_cast<std::int64_t>(std::min<std::uint64_t>(
                      std::numeric_limits<T>::max(), static_cast<std::uint64_t>(INT64_MAX))));
    if (n->kind != Node::Kind::kInt) {
      fail(*n, dotted(key), "must be an integer (got " + show(*n) + ")");
    }
    if (n->integer_too_large || n->integer < range.lo || n->integer > range.hi) {
      fail(*n, dotted(key), "must be " + range.text() + " (got " + show(*n) + ")");
    }
    out = static_cast<T>(n->integer);
  }
  void flag(string_view key, bool& out, bool* was_set = nullptr) {
    const Node* n = take(key);
    if (n == nullptr) return;
    if (n->kind != Node::Kind::kBool) {
      fail(*n, dotted(key), "must be true or false (got " + show(*n) + ")");
    }
    out = n->boolean;
    if (was_set != nullptr) *was_set = true;
  }
  void text(string_view key, std::string& out, TextCheck check) {
    const Node* n = take(key);
    if (n == nullptr) return;
    if (n->kind != Node::Kind::kString) {
      fail(*n, dotted(key), "must be a string (got " + show(*n) + ")");
    }
    try {
      check(n->text);
    } catch (const std::invalid_argument& e) {
      fail(*n, dotted(key) + ":", e.what());
    }
    out = n->text;
  }
  /// An array of strings, each checked; an element's error names it ("http.allowed_hosts[1]").
  void texts(string_view key, std::vector<std::string>& out, TextCheck check) {
    const Node* n = take(key);
    if (n == nullptr) return;
    const std::string name = dotted(key);
    if (n->kind != Node::Kind::kArray) {
      fail(*n, name, "must be an array of strings (got " + show(*n) + ")");
    }
    std::vector<std::string> values;
    for (std::size_t i = 0; i < n->items.size(); ++i) {
      const Node& item = n->items[i];
      const std::string element = name + "[" + std::to_string(i) + "]";
      if (item.kind != Node::Kind::kString) {
        fail(item, element, "must be a string (got " + show(item) + ")");
      }
      try {
        check(item.text);
      } catch (const std::invalid_argument& e) {
        fail(item, element + ":", e.what());
      }
      values.push_back(item.text);
    }
    out = std::move(values);
  }
  /// A credential: like text(), but no message shows the value (only its type or length).
  void secret(string_view key, std::string& out) {
    const Node* n = take(key);
    if (n == nullptr) return;
    if (n->kind != Node::Kind::kString) {
      fail(*n, dotted(key), "must be a string (got " + kind_of(*n) + ")");
    }
    const std::string problem = token_problem(n->text);
    if (!problem.empty()) fail(*n, dotted(key), problem);
    out = n->text;
  }
  template <class E>
  void choice(string_view key, E& out, ParseFn<std::type_identity_t<E>> parse,
              NameFn<std::type_identity_t<E>> name, std::initializer_list<E> all) {
    const Node* n = take(key);
    if (n == nullptr) return;
    std::optional<E> v;
    if (n->kind == Node::Kind::kString) v = parse(n->text);
    if (!v) {
      std::string known;
      for (const E e : all) known += (known.empty() ? "" : ", ") + std::string(name(e));
      fail(*n, dotted(key), "must be one of " + known + " (got " + show(*n) + ")");
    }
    out = *v;
  }

 private:
  struct Open {
    const Node* table;  // null: the section is absent (every key keeps its default)
    std::string prefix;
    std::set<std::string> used;
  };

  [[nodiscard]] std::string dotted(string_view key) const {
    const std::string& p = open_.back().prefix;
    return p.empty() ? std::string(key) : p + "." + std::string(key);
  }
  const Node* take(string_view key) {
    Open& o = open_.back();
    o.used.emplace(key);
    if (o.table == nullptr) return nullptr;
    for (const auto& [k, v] : o.table->members) {
      if (k == key) return &v;
    }
    return nullptr;
  }
  void close_section() {
    const Open& o = open_.back();
    if (o.table != nullptr) {
      for (const auto& [k, v] : o.table->members) {
        if (o.used.count(k) != 0) continue;
        const std::string name = o.prefix.empty() ? k : o.prefix + "." + k;
        throw std::invalid_argument("config: unknown " +
                                    std::string(v.kind == Node::Kind::kTable ? "section" : "key") +
                                    " '" + name + "'" + where(v));
      }
    }
    open_.pop_back();
  }
  double read_number(const Node& n, const std::string& name, const Range& range) const {
    double v = 0.0;
    if (n.kind == Node::Kind::kFloat) {
      v = n.number;
    } else if (n.kind == Node::Kind::kInt && !n.integer_too_large) {
      v = static_cast<double>(n.integer);  // `speed_mps = 1` is a number too
    } else {
      fail(n, name, "must be a number (got " + show(n) + ")");
    }
    if (!range.contains(v)) fail(n, name, "must be " + range.text() + " (got " + show(n) + ")");
    return v;
  }
  [[nodiscard]] std::string where(const Node& n) const {
    return " in " + file_ + (n.line > 0 ? " (line " + std::to_string(n.line) + ")" : "");
  }
  [[noreturn]] void fail(const Node& n, string_view name, const std::string& what,
                         bool is_key = false) const {
    const std::string full = is_key ? dotted(name) : std::string(name);
    throw std::invalid_argument("config: " + full + " " + what + where(n));
  }

  std::string file_;
  std::vector<Open> open_;
};

/// Writes every key of the schema into a JSON object, in schema order.
class Dumper {
 public:
  Dumper() { open_.emplace_back(nlohmann::ordered_json::object()); }
  template <class Body>
  void section(string_view key, Body&& body) {
    open_.emplace_back(nlohmann::ordered_json::object());
    body();
    nlohmann::ordered_json done = std::move(open_.back());
    open_.pop_back();
    open_.back()[std::string(key)] = std::move(done);
  }
  void number(string_view key, double v, const Range&) { set(key, v); }
  void degrees(string_view key, double rad, const Range&) {
    set(key, std::round(control::rad_to_deg(rad) * 1e9) / 1e9);  // 35 deg dumps as 35
  }
  template <std::size_t N>
  void numbers(string_view key, const std::array<double, N>& v, const Range&) {
    set(key, v);
  }
  template <class T>
  void integer(string_view key, T v, IntRange) {
    set(key, v);
  }
  void flag(string_view key, bool v, const bool* = nullptr) { set(key, v); }
  void text(string_view key, const std::string& v, TextCheck) { set(key, v); }
  void texts(string_view key, const std::vector<std::string>& v, TextCheck) { set(key, v); }
  void secret(string_view key, const std::string& v) {
    set(key, v.empty() ? std::string() : std::string(kRedacted));  // never the credential
  }
  template <class E>
  void choice(string_view key, E v, ParseFn<std::type_identity_t<E>>,
              NameFn<std::type_identity_t<E>> name, std::initializer_list<E>) {
    set(key, std::string(name(v)));
  }
  [[nodiscard]] const nlohmann::ordered_json& result() const { return open_.front(); }

 private:
  template <class V>
  void set(string_view key, const V& v) {
    open_.back()[std::string(key)] = v;
  }
  std::vector<nlohmann::ordered_json> open_;
};

// ---- Checks of string values -------------------------------------------------------------------

void check_transport(const std::string& uri) { (void)vio::parse_transport_uri(uri); }

void check_http_listen(const std::string& address) {
  (void)vio::parse_ipv4_endpoint(address, false, true);
}

void check_scenario(const std::string& name) { (void)control::scenario_by_name(name); }

/// A folder or file name given to the HTTP server; empty means "the default" or "none".
void check_path(const std::string& path) {
  if (path.find('\0') != std::string::npos) {
    throw std::invalid_argument("must not contain a NUL character");
  }
}

/// An Origin header value: lower-case http:// or https://, a host (or [IPv6]), an optional port
/// 1..65535, nothing else (a browser sends no path, not even "/").
void check_origin(const std::string& origin) {
  const std::string quoted = "origin '" + origin + "'";
  const std::size_t sep = origin.find("://");
  const std::string scheme = sep == std::string::npos ? "" : origin.substr(0, sep);
  if (scheme != "http" && scheme != "https") {
    throw std::invalid_argument(quoted + " must start with http:// or https:// (the form is " +
                                "scheme://host[:port])");
  }
  const std::string rest = origin.substr(sep + 3);
  if (rest.find_first_of("/?#") != std::string::npos) {
    throw std::invalid_argument(quoted + " must not have a path (the form is scheme://host[:port]" +
                                ", without a trailing '/')");
  }
  const bool bad_char = std::any_of(rest.begin(), rest.end(), [](unsigned char ch) {
    return ch <= 0x20 || ch >= 0x7F || ch == '@' || std::isupper(ch) != 0;
  });
  if (bad_char) {
    throw std::invalid_argument(quoted + " must be lower case, without spaces or '@' (a " +
                                "browser sends scheme://host[:port] in lower case)");
  }
  std::size_t host_end = 0;
  if (!rest.empty() && rest.front() == '[') {
    host_end = rest.find(']');
    host_end = host_end == std::string::npos ? std::string::npos : host_end + 1;
  } else {
    host_end = std::min(rest.find(':'), rest.size());
  }
  if (host_end == std::string::npos || host_end == 0 || rest.substr(0, host_end) == "[]") {
    throw std::invalid_argument(quoted + " has no host (the form is scheme://host[:port])");
  }
  if (host_end == rest.size()) return;
  const std::string port = rest.substr(host_end + 1);
  unsigned value = 0;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (rest[host_end] != ':' || port.empty() || ec != std::errc{} ||
      end != port.data() + port.size() || value < 1 || value > 65535) {
    throw std::invalid_argument(quoted + " has a bad port (the form is scheme://host[:port], " +
                                "port 1..65535)");
  }
}

/// A Host header value to accept: "*", a name or address, optionally with ":port".
void check_host(const std::string& host) {
  if (host.empty()) throw std::invalid_argument("must not be empty");
  const bool bad = std::any_of(host.begin(), host.end(), [](unsigned char ch) {
    return ch <= 0x20 || ch >= 0x7F || ch == '/';
  });
  if (bad) {
    throw std::invalid_argument("host '" + host +
                                "' must not contain spaces or '/' (a Host header is "
                                "host[:port])");
  }
}

void check_data_dir(const std::string& dir) {
  if (dir.empty()) throw std::invalid_argument("must not be empty");
}

constexpr std::array<string_view, 5> kLogLevels{"trace", "debug", "info", "warn", "error"};

void check_log_level(const std::string& level) {
  if (std::find(kLogLevels.begin(), kLogLevels.end(), level) == kLogLevels.end()) {
    throw std::invalid_argument("unknown level '" + level +
                                "' (known: trace, debug, info, warn, error)");
  }
}

bool is_inproc(const std::string& transport) noexcept {
  try {
    return vio::parse_transport_uri(transport).kind == vio::TransportKind::kInProcess;
  } catch (...) {
    return false;
  }
}

// ---- The schema --------------------------------------------------------------------------------

constexpr IntRange kAddress{0, 253};  // 254 is J1939's null address, 255 the global one
constexpr IntRange kAtLeastOne{1};
constexpr IntRange kQueueCapacity{16, 1 << 20};
constexpr Range kUpToTenSeconds{0.0, 10.0, true, false};
constexpr IntRange kHttpThreads{1, 16};
constexpr IntRange kMaxBodyBytes{1024, std::int64_t{256} << 20};
constexpr IntRange kMaxConnections{1, 1024};
constexpr IntRange kStreamQueueCapacity{1, 4096};

/// Every key of the file, in the order of docs/configuration.md. C is ServeConfig (Loader) or
/// const ServeConfig (Dumper).
template <class V, class C>
void visit_schema(V& v, C& c) {
  auto& r = c.runtime;
  v.section("guidance", [&] {
    v.choice("initial_mode", r.initial_mode, &runtime::parse_mode, &runtime::to_string,
             {Mode::kOff, Mode::kCentralized, Mode::kDecentralized, Mode::kDistributed});
    v.flag("engage_at_start", r.engage_at_start, &c.engage_at_start_set);
    v.number("speed_mps", r.speed_mps, Range{0.0, 10.0, true, false});
    v.number("acquisition_max_cross_track_m", r.acquisition_max_cross_track_m,
             Range{0.0, 10.0, true, false});
    v.degrees("acquisition_max_heading_deg", r.acquisition_max_heading_rad,
              Range{0.0, 90.0, true, false});
    v.number("path_end_tolerance_m", r.path_end_tolerance_m, Range{0.0, 10.0});
  });
  v.section("controller", [&] {
    auto& k = r.controller;
    v.integer("horizon_steps", k.horizon.horizon_steps, IntRange{1, 1000});
    v.integer("integrator_substeps", k.horizon.integrator_substeps, IntRange{1, 100});
    v.choice("solver", k.solver, &control::parse_solver_kind, &control::to_string,
             {control::SolverKind::kRti, control::SolverKind::kIpopt});
    v.choice("qp", k.rti.qp, &control::parse_rti_qp_method, &control::to_string,
             {control::RtiQpMethod::kRiccati, control::RtiQpMethod::kCondensed});
    v.integer("max_qp_iterations", k.rti.max_qp_iterations, kAtLeastOne);
    v.integer("agent_threads", c.agent_threads, IntRange{1, 2});
    v.choice("reference_spacing", r.reference_spacing_from_slip, &table_parse<kReferenceSpacings>,
             &table_name<kReferenceSpacings>, {true, false});
    v.section("model", [&] {
      auto& m = k.model;
      v.choice(
          "kinematics", m.kinematics, &table_parse<kKinematics>, &table_name<kKinematics>,
          {control::PredictionKinematics::kSteeredAxle, control::PredictionKinematics::kPaper});
      v.flag("actuator_lag", m.actuator_lag);
      v.number("tractor_time_constant_s", m.lag.tractor_time_constant_s, kUpToTenSeconds);
      v.number("trailer_time_constant_s", m.lag.trailer_time_constant_s, kUpToTenSeconds);
    });
    v.section("weights", [&] {
      auto& w = k.weights;
      v.numbers("centralized_q", w.centralized_q, kNonNegative);
      v.numbers("centralized_r", w.centralized_r, kPositive);
      v.numbers("centralized_s", w.centralized_s, kNonNegative);
      v.numbers("tractor_q", w.tractor_q, kNonNegative);
      v.number("tractor_r", w.tractor_r, kPositive);
      v.numbers("tractor_s", w.tractor_s, kNonNegative);
      v.numbers("trailer_q", w.trailer_q, kNonNegative);
      v.number("trailer_r", w.trailer_r, kPositive);
      v.numbers("trailer_s", w.trailer_s, kNonNegative);
      v.number("rho_tractor", w.rho_tractor, kPositive);
      v.number("rho_trailer", w.rho_trailer, kPositive);
    });
    v.section("limits", [&] {
      const Range kSteerDeg{0.0, 90.0, true, true};
      v.degrees("tractor_max_deg", k.limits.tractor_max_rad, kSteerDeg);
      v.degrees("trailer_max_deg", k.limits.trailer_max_rad, kSteerDeg);
    });
    v.section("ipopt", [&] {
      v.integer("max_iterations", k.ipopt.max_iterations, kAtLeastOne);
      v.number("tolerance", k.ipopt.tolerance, kPositive);
      v.number("acceptable_tolerance", k.ipopt.acceptable_tolerance, kPositive);
      v.choice("hessian", k.ipopt.hessian, &table_parse<kHessians>, &table_name<kHessians>,
               {control::HessianMode::kGaussNewton, control::HessianMode::kExact});
      v.flag("warm_start", k.ipopt.warm_start);
      v.integer("print_level", k.ipopt.print_level, IntRange{0, 12});
    });
  });
  v.section("estimator", [&] {
    auto& e = r.estimator;
    v.integer("horizon_samples", e.horizon_samples, IntRange{2, 200});
    v.choice("solver", e.solver, &table_parse<kMheSolvers>, &table_name<kMheSolvers>,
             {control::MheSolverKind::kRti, control::MheSolverKind::kIpopt});
    v.number("tractor_gnss_sigma_m", e.tractor_gnss_sigma_m, kPositive);
    v.number("trailer_gnss_sigma_m", e.trailer_gnss_sigma_m, kPositive);
    v.number("yaw_noise_sigma_rad", e.yaw_noise_sigma_rad, kPositive);
    v.number("slip_min", e.slip_min, kPositive);
    v.number("slip_max", e.slip_max, kPositive);
    v.number("prior_position_sigma_m", e.prior_position_sigma_m, kPositive);
    v.number("prior_yaw_sigma_rad", e.prior_yaw_sigma_rad, kPositive);
    v.number("prior_slip_sigma", e.prior_slip_sigma, kPositive);
    v.choice("steer_hold", e.steer_hold, &table_parse<kSteerHolds>, &table_name<kSteerHolds>,
             {control::MheSteerHold::kTrapezoidal, control::MheSteerHold::kZeroOrder});
    v.integer("gn_iterations", e.gn_iterations, IntRange{1, 100});
    v.number("gn_step_tolerance", e.gn_step_tolerance, kNonNegative);
    v.integer("ipopt_max_iterations", e.ipopt_max_iterations, kAtLeastOne);
    v.number("ipopt_tolerance", e.ipopt_tolerance, kPositive);
    v.section("slip_walk_sigma", [&] {
      v.number("mu", e.slip_walk_sigma.mu, kPositive);
      v.number("kappa", e.slip_walk_sigma.kappa, kPositive);
      v.number("eta", e.slip_walk_sigma.eta, kPositive);
    });
    v.section("qp", [&] {
      v.integer("max_iterations", e.qp.max_iterations, kAtLeastOne);
      v.number("feasibility_tolerance", e.qp.feasibility_tolerance, kPositive);
      v.number("optimality_tolerance", e.qp.optimality_tolerance, kPositive);
    });
  });
  v.section("loop", [&] {
    auto& l = r.loop;
    v.number("period_s", l.period_s, Range{0.01, 1.0, true, false});
    v.flag("align_to_gnss", l.align_to_gnss);
    v.number("gnss_phase_s", l.gnss_phase_s, kNonNegative);
    v.number("phase_step_s", l.phase_step_s, kNonNegative);
    v.integer("estimator_warmup_samples", l.estimator_warmup_samples, IntRange{1, 1000});
    v.number("estimator_restart_distance_m", l.estimator_restart_distance_m,
             Range{0.5, 1000.0, true, false});
    v.integer("telemetry_capacity", l.telemetry_capacity, kQueueCapacity);
    v.integer("event_capacity", l.event_capacity, kQueueCapacity);
    v.integer("realtime_priority", l.realtime_priority, IntRange{0, 98});
  });
  v.section("supervisor", [&] {
    auto& s = r.supervisor;
    v.number("max_gnss_age_s", s.max_gnss_age_s, kUpToTenSeconds);
    v.number("max_feedback_age_s", s.max_feedback_age_s, kUpToTenSeconds);
    v.integer("max_fallback_samples", s.max_fallback_samples, IntRange{0, 100});
    v.number("watchdog_timeout_s", s.watchdog_timeout_s, kUpToTenSeconds);
    v.integer("max_e2e_errors", s.max_e2e_errors, IntRange{0, 10000});
    v.number("e2e_window_s", s.e2e_window_s, Range{0.0, 60.0, true, false});
    v.number("max_cross_track_m", s.max_cross_track_m, Range{0.0, 100.0, true, false});
    v.degrees("max_heading_error_deg", s.max_heading_error_rad, Range{0.0, 180.0, true, false});
    v.number("off_path_confirm_s", s.off_path_confirm_s, Range{0.0, 10.0});
  });
  v.section("vehicle", [&] {
    v.text("transport", c.transport, &check_transport);
    v.choice("tractor_angle_source", r.tractor_angle_source, &runtime::parse_tractor_angle_source,
             &runtime::to_string,
             {TractorAngleSource::kMachineInfo, TractorAngleSource::kAngleSensor});
    v.section("field_origin", [&] {
      v.number("latitude_deg", r.field_origin.latitude_deg, Range{-89.9, 89.9, true, true});
      v.number("longitude_deg", r.field_origin.longitude_deg, Range{-180.0, 180.0});
      v.number("height_m", r.field_origin.height_m, Range{-1e4, 1e5});
    });
    v.section("addresses", [&] {
      auto& a = r.addresses;
      v.integer("controller", a.controller, kAddress);
      v.integer("tractor_steering", a.tractor_steering, kAddress);
      v.integer("trailer_steering", a.trailer_steering, kAddress);
      v.integer("steering_angle_sensor", a.steering_angle_sensor, kAddress);
      v.integer("tractor_gnss", a.tractor_gnss, kAddress);
      v.integer("trailer_gnss", a.trailer_gnss, kAddress);
    });
  });
  v.section("simulation", [&] {
    v.text("scenario", c.scenario, &check_scenario);
    v.integer("seed", c.seed, IntRange{0});
    v.flag("place_on_activated_path", c.place_on_activated_path);
  });
  v.section("http", [&] {
    auto& h = c.http;
    v.text("listen", c.http_listen, &check_http_listen);
    v.secret("token", h.token);
    v.text("token_file", h.token_file, &check_path);
    v.secret("read_token", h.read_token);
    v.flag("open_reads", h.open_reads);
    v.text("static_dir", h.static_dir, &check_path);
    v.texts("allowed_origins", h.allowed_origins, &check_origin);
    v.texts("allowed_hosts", h.allowed_hosts, &check_host);
    v.integer("threads", h.threads, kHttpThreads);
    v.integer("max_body_bytes", h.max_body_bytes, kMaxBodyBytes);
    v.integer("max_connections", h.max_connections, kMaxConnections);
  });
  v.section("stream", [&] {
    v.number("rate_hz", c.http.stream_rate_hz, kPositive);  // <= 1 / loop.period_s: validate
    v.integer("queue_capacity", c.http.stream_queue_capacity, kStreamQueueCapacity);
  });
  v.section("data", [&] { v.text("dir", c.data_dir, &check_data_dir); });
  v.section("log", [&] { v.text("level", c.log_level, &check_log_level); });
}

/// The values that follow from others: the sample times, and engage_at_start when not set.
void apply_derived(ServeConfig& c) {
  c.runtime.controller.horizon.dt_s = c.runtime.loop.period_s;
  c.runtime.estimator.sample_time_s = c.runtime.loop.period_s;
  if (!c.engage_at_start_set) c.runtime.engage_at_start = is_inproc(c.transport);
}

/// Runs check(value); rethrows its message prefixed with `what` ("--http: ...").
void check_as(string_view what, TextCheck check, const std::string& value) {
  try {
    check(value);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(what) + ": " + e.what());
  }
}

/// The checks of HttpConfig (the file checks the same key by key, with the line).
void validate_http(const ServeConfig& c) {
  const HttpConfig& h = c.http;
  for (const auto& [key, token] :
       {std::pair{"http.token", &h.token}, std::pair{"http.read_token", &h.read_token}}) {
    const std::string problem = token_problem(*token);
    if (!problem.empty()) {
      throw std::invalid_argument("config: " + std::string(key) + " " + problem);
    }
  }
  if (!h.token.empty() && h.read_token == h.token) {
    throw std::invalid_argument(
        "config: http.read_token must differ from http.token (the read-only token would allow "
        "every change)");
  }
  check_as("config: http.token_file", &check_path, h.token_file);
  check_as("config: http.static_dir", &check_path, h.static_dir);
  for (std::size_t i = 0; i < h.allowed_origins.size(); ++i) {
    check_as("config: http.allowed_origins[" + std::to_string(i) + "]", &check_origin,
             h.allowed_origins[i]);
  }
  for (std::size_t i = 0; i < h.allowed_hosts.size(); ++i) {
    check_as("config: http.allowed_hosts[" + std::to_string(i) + "]", &check_host,
             h.allowed_hosts[i]);
  }
  const auto require_in = [](string_view key, std::int64_t v, IntRange range) {
    if (v < range.lo || v > range.hi) {
      throw std::invalid_argument("config: " + std::string(key) + " must be " + range.text() +
                                  " (got " + std::to_string(v) + ")");
    }
  };
  const auto signed_size = [](std::size_t v) {
    return static_cast<std::int64_t>(std::min<std::size_t>(v, INT64_MAX));
  };
  require_in("http.threads", h.threads, kHttpThreads);
  require_in("http.max_body_bytes", signed_size(h.max_body_bytes), kMaxBodyBytes);
  require_in("http.max_connections", signed_size(h.max_connections), kMaxConnections);
  require_in("stream.queue_capacity", signed_size(h.stream_queue_capacity), kStreamQueueCapacity);
  if (!kPositive.contains(h.stream_rate_hz)) {
    throw std::invalid_argument("config: stream.rate_hz must be " + kPositive.text() + " (got " +
                                num(h.stream_rate_hz) + ")");
  }
  const double loop_rate_hz = 1.0 / c.runtime.loop.period_s;
  if (h.stream_rate_hz > loop_rate_hz + 1e-9) {
    throw std::invalid_argument("config: stream.rate_hz (" + num(h.stream_rate_hz) +
                                ") must be <= 1 / loop.period_s (" + num(loop_rate_hz) + ")");
  }
}

/// Where the operator token comes from, for the start-up log (never the token itself).
std::string token_source(const ServeConfig& c) {
  if (!c.http.token.empty()) return "config (http.token)";
  return api_token_file(c).string();
}

std::string hex_byte(unsigned v) {
  static constexpr char kDigits[] = "0123456789ABCDEF";
  return std::string("0x") + kDigits[(v >> 4) & 0xF] + kDigits[v & 0xF];
}

}  // namespace

ServeConfig default_serve_config() {
  ServeConfig c;
  apply_derived(c);
  return c;
}

void apply_serve_config_text(ServeConfig& config, const std::string& text, bool json,
                             const std::string& name) {
  const Node root = json ? parse_json(text, name) : parse_toml(text, name);
  if (root.kind != Node::Kind::kTable) {
    throw std::invalid_argument("config: " + name + ": the document must be an object");
  }
  ServeConfig c = config;
  Loader loader(root, name);
  visit_schema(loader, c);
  loader.close_root();
  apply_derived(c);
  try {
    validate_serve_config(c);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(e.what()) + " in " + name);
  }
  config = std::move(c);
}

bool is_json_config_file(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  if (ext != ".toml" && ext != ".json") {
    throw std::invalid_argument("config: '" + file.string() +
                                "' has an unknown extension (use .toml or .json)");
  }
  return ext == ".json";
}

ServeConfig load_serve_config(const std::filesystem::path& file) {
  const bool json = is_json_config_file(file);
  ServeConfig c = default_serve_config();
  apply_serve_config_text(c, read_file(file), json, file.string());
  return c;
}

void validate_serve_config(const ServeConfig& c) {
  check_as("config: vehicle.transport", &check_transport, c.transport);
  check_as("config: simulation.scenario", &check_scenario, c.scenario);
  check_as("config: http.listen", &check_http_listen, c.http_listen);
  check_as("config: data.dir", &check_data_dir, c.data_dir);
  check_as("config: log.level", &check_log_level, c.log_level);
  if (c.agent_threads != 1 && c.agent_threads != 2) {
    throw std::invalid_argument("config: controller.agent_threads must be 1 or 2 (got " +
                                std::to_string(c.agent_threads) + ")");
  }
  validate_http(c);
  // The combinations, with the values (runtime.validate() checks them too, without values).
  const auto& r = c.runtime;
  const auto require = [](bool ok, string_view key, double v, string_view rule, double other) {
    if (!ok) {
      throw std::invalid_argument("config: " + std::string(key) + " (" + num(v) + ") must be " +
                                  std::string(rule) + " (" + num(other) + ")");
    }
  };
  require(r.estimator.slip_max > r.estimator.slip_min, "estimator.slip_max", r.estimator.slip_max,
          "> estimator.slip_min", r.estimator.slip_min);
  require(r.loop.gnss_phase_s < r.loop.period_s, "loop.gnss_phase_s", r.loop.gnss_phase_s,
          "< loop.period_s", r.loop.period_s);
  require(r.loop.phase_step_s <= r.loop.period_s / 10.0, "loop.phase_step_s", r.loop.phase_step_s,
          "<= loop.period_s / 10", r.loop.period_s / 10.0);
  require(r.supervisor.watchdog_timeout_s > r.loop.period_s, "supervisor.watchdog_timeout_s",
          r.supervisor.watchdog_timeout_s, "> loop.period_s", r.loop.period_s);
  require(r.acquisition_max_cross_track_m < r.supervisor.max_cross_track_m,
          "guidance.acquisition_max_cross_track_m", r.acquisition_max_cross_track_m,
          "< supervisor.max_cross_track_m", r.supervisor.max_cross_track_m);
  require(r.acquisition_max_heading_rad < r.supervisor.max_heading_error_rad,
          "guidance.acquisition_max_heading_deg",
          control::rad_to_deg(r.acquisition_max_heading_rad), "< supervisor.max_heading_error_deg",
          control::rad_to_deg(r.supervisor.max_heading_error_rad));
  require(r.controller.ipopt.acceptable_tolerance >= r.controller.ipopt.tolerance,
          "controller.ipopt.acceptable_tolerance", r.controller.ipopt.acceptable_tolerance,
          ">= controller.ipopt.tolerance", r.controller.ipopt.tolerance);
  const auto& a = r.addresses;
  const std::array<std::pair<string_view, unsigned>, 6> addresses{{
      {"controller", a.controller},
      {"tractor_steering", a.tractor_steering},
      {"trailer_steering", a.trailer_steering},
      {"steering_angle_sensor", a.steering_angle_sensor},
      {"tractor_gnss", a.tractor_gnss},
      {"trailer_gnss", a.trailer_gnss},
  }};
  for (std::size_t i = 0; i < addresses.size(); ++i) {
    if (addresses[i].second > 253) {
      throw std::invalid_argument("config: vehicle.addresses." + std::string(addresses[i].first) +
                                  " must be an integer in [0, 253] (got " +
                                  std::to_string(addresses[i].second) + ")");
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (addresses[i].second != addresses[j].second) continue;
      throw std::invalid_argument("config: vehicle.addresses." + std::string(addresses[j].first) +
                                  " and vehicle.addresses." + std::string(addresses[i].first) +
                                  " are both " + std::to_string(addresses[i].second) + " (" +
                                  hex_byte(addresses[i].second) +
                                  "): every device on the bus needs its own source address");
    }
  }
  try {
    r.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("config: ") + e.what());
  }
}

void apply_serve_overrides(ServeConfig& config, const ServeOverrides& o) {
  if (o.can_interface && o.transport) {
    throw std::invalid_argument(
        "--can and --transport are mutually exclusive (--can IFACE is short for --transport "
        "socketcan://IFACE)");
  }
  ServeConfig c = config;
  if (o.can_interface) {
    const std::string& iface = *o.can_interface;
    if (iface.find("://") != std::string::npos || iface.find('?') != std::string::npos) {
      throw std::invalid_argument("--can takes a SocketCAN interface name such as can0 (got '" +
                                  iface + "'); use --transport for a URI");
    }
    c.transport = "socketcan://" + iface;
    check_as("--can", &check_transport, c.transport);
  }
  if (o.transport) {
    check_as("--transport", &check_transport, *o.transport);
    c.transport = *o.transport;
  }
  if (o.http_listen) {
    check_as("--http", &check_http_listen, *o.http_listen);
    c.http_listen = *o.http_listen;
  }
  if (o.data_dir) {
    check_as("--data", &check_data_dir, *o.data_dir);
    c.data_dir = *o.data_dir;
  }
  if ((o.scenario || o.seed) && !is_inproc(c.transport)) {
    throw std::invalid_argument(
        std::string(o.scenario ? "--scenario" : "--seed") +
        " applies only to the embedded simulation (transport inproc); the transport is '" +
        c.transport + "'");
  }
  if (o.scenario) {
    check_as("--scenario", &check_scenario, *o.scenario);
    c.scenario = *o.scenario;
  }
  if (o.seed) c.seed = *o.seed;
  apply_derived(c);
  validate_serve_config(c);
  config = std::move(c);
}

void add_serve_flags(CLI::App& serve, std::string& config_path, ServeOverrides& o) {
  std::string scenarios;
  for (const auto& n : control::scenario_names()) scenarios += (scenarios.empty() ? "" : ", ") + n;
  serve.add_option("--config", config_path, "Configuration file, .toml or .json; none = defaults")
      ->type_name("FILE");
  serve.add_option("--http", o.http_listen, "HTTP API address, IPv4; overrides http.listen")
      ->type_name("ADDR:PORT");
  serve.add_option("--data", o.data_dir, "Folder of the SQLite file; overrides data.dir")
      ->type_name("DIR");
  CLI::Option* can =
      serve.add_option("--can", o.can_interface, "SocketCAN interface, e.g. can0 (transport)")
          ->type_name("IFACE");
  serve.add_option("--transport", o.transport, "Transport URI: inproc, can0, udp://HOST:PORT...")
      ->type_name("URI")
      ->excludes(can);
  serve.add_option("--scenario", o.scenario, "Embedded simulation (inproc): " + scenarios)
      ->type_name("NAME");
  serve.add_option("--seed", o.seed, "Embedded simulation seed (inproc)")
      ->check(digits_only())
      ->type_name("N");
}

std::string describe(const ServeConfig& c) {
  const auto& r = c.runtime;
  std::string s = "transport " + c.transport;
  if (is_inproc(c.transport)) {
    s += " (embedded virtual vehicle, scenario " + c.scenario + ", seed " + std::to_string(c.seed) +
         ")";
  }
  s += "; mode " + std::string(runtime::to_string(r.initial_mode)) +
       (r.engage_at_start ? ", engages at start" : ", waits for an explicit engage");
  s += "; controller " + std::string(control::to_string(r.controller.solver));
  if (r.controller.solver == control::SolverKind::kRti) {
    s += "/" + std::string(control::to_string(r.controller.rti.qp));
  }
  s += ", N = " + std::to_string(r.controller.horizon.horizon_steps) + ", agent threads " +
       std::to_string(c.agent_threads) + "; estimator " +
       std::string(table_name<kMheSolvers>(r.estimator.solver)) + ", window " +
       std::to_string(r.estimator.horizon_samples) + "; period " + num(r.loop.period_s) +
       " s; speed " + num(r.speed_mps) + " m/s; tractor angle from " +
       std::string(runtime::to_string(r.tractor_angle_source)) + "; field origin lat " +
       num(r.field_origin.latitude_deg) + " deg, lon " + num(r.field_origin.longitude_deg) +
       " deg, height " + num(r.field_origin.height_m) + " m; HTTP " + c.http_listen;
  try {
    if (vio::parse_ipv4_endpoint(c.http_listen, false, true).address[0] != 127) {
      s += " (NOT loopback: reachable from the network)";
    }
  } catch (const std::invalid_argument&) {
  }
  const HttpConfig& h = c.http;
  s += ", token from " + token_source(c);
  if (!h.read_token.empty()) s += ", read-only token set";
  if (h.open_reads) s += ", reads open to the network";
  if (h.static_dir.empty()) {
    s += ", no dashboard";
  } else if (h.static_dir == "auto") {
    s += ", the built dashboard";
  } else {
    s += ", dashboard from " + h.static_dir;
  }
  s += ", stream " + num(h.stream_rate_hz) + " Hz";
  s += "; data " + c.data_dir + "; log " + c.log_level + ".";
  return s;
}

std::string serve_config_json(const ServeConfig& config) {
  Dumper dumper;
  visit_schema(dumper, config);
  return dumper.result().dump(2) + "\n";
}

std::filesystem::path api_token_file(const ServeConfig& config) {
  return config.http.token_file.empty() ? std::filesystem::path(config.data_dir) / "api-token"
                                        : std::filesystem::path(config.http.token_file);
}

}  // namespace hitch::app

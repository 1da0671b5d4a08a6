#include "cli.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "bench.hpp"
#include "config_document.hpp"
#include "hitch/control/path/figure_eight.hpp"
#include "hitch/trajectory/import_options.hpp"
#include "serve_command.hpp"
#include "serve_config.hpp"
#include "sim_command.hpp"
#include "trajectory_file.hpp"
#include "vehicle_command.hpp"

#ifndef HITCH_VERSION
#define HITCH_VERSION "unknown"
#endif

namespace hitch::app {
namespace {

std::vector<std::string> controller_names() {
  std::vector<std::string> names;
  for (const auto s : control::kControllerStructures) {
    names.emplace_back(control::to_string(s));
  }
  return names;
}

std::vector<std::string> solver_names() {
  return {std::string(control::to_string(control::SolverKind::kRti)),
          std::string(control::to_string(control::SolverKind::kIpopt))};
}

std::vector<std::string> qp_names() {
  return {std::string(control::to_string(control::RtiQpMethod::kRiccati)),
          std::string(control::to_string(control::RtiQpMethod::kCondensed))};
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

/// "%g" of a double, for messages.
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

[[noreturn]] void unknown(std::string_view flag, std::string_view what, const std::string& value,
                          const std::vector<std::string>& known) {
  throw std::invalid_argument(std::string(flag) + ": unknown " + std::string(what) + " '" + value +
                              "' (known: " + join(known) + ")");
}

/// Options shared by `sim` and `compare`.
void add_run_options(CLI::App& cmd, RunArgs& a) {
  cmd.add_option("--scenario", a.scenario, "Plant scenario: " + join(control::scenario_names()))
      ->required()
      ->type_name("NAME");
  cmd.add_option("--seed", a.seed, "Seed of the plant's random processes")
      ->check(digits_only())
      ->capture_default_str()
      ->type_name("N");
  cmd.add_option("--laps", a.laps,
                 "Laps of a closed path (the figure-8) to drive, in (0, 1000]; fractions allowed. "
                 "An open path is driven to its end")
      ->capture_default_str()
      ->type_name("X");
  cmd.add_option("--trajectory", a.trajectory_path,
                 "Follow this trajectory file instead of the figure-8: JSON segments or points, "
                 "CSV or GeoJSON, as uploaded to `hitch serve` (docs/trajectories.md)")
      ->type_name("FILE");
  cmd.add_option("--start-s", a.start_s_m,
                 "The tractor starts on the path at this arc length, m, aligned with it (the "
                 "trailer 2.4 m behind: on an open path at least that)")
      ->capture_default_str()
      ->type_name("M");
  cmd.add_option("--horizon", a.horizon_steps, "Prediction horizon N, samples, >= 1")
      ->capture_default_str()
      ->type_name("N");
  cmd.add_option("--dt", a.dt_s,
                 "Sample time Ts (the loop's period and shooting interval), s, in (0.01, 1]")
      ->capture_default_str()
      ->type_name("S");
  cmd.add_option("--solver", a.solver, "OCP solver backend: " + join(solver_names()))
      ->capture_default_str()
      ->type_name("NAME");
  cmd.add_option("--qp", a.qp, "QP method of the rti solver: " + join(qp_names()))
      ->capture_default_str()
      ->type_name("NAME");
  cmd.add_option("--estimator", a.estimator,
                 "Moving horizon estimator's solver: rti (real time), ipopt (reference)")
      ->capture_default_str()
      ->type_name("NAME");
  cmd.add_option("--config", a.config_path, kConfigHelp)->type_name("FILE");
  cmd.add_option("--set", a.settings, kSetHelp)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->type_name("KEY=VALUE");
  cmd.add_option("--model", a.model,
                 "Prediction model of the controllers and the estimator: steered-axle, paper "
                 "(eq. 1). Default: the scenario's plant (paper for ideal, else steered-axle)")
      ->type_name("NAME");
  cmd.add_option("--hessian", a.hessian, "Ipopt Hessian: gauss-newton, exact")
      ->capture_default_str()
      ->type_name("NAME");
  cmd.add_option("--agent-threads", a.agent_threads, kAgentThreadsHelp)
      ->capture_default_str()
      ->type_name("1|2");
  cmd.add_option_function<double>(
         "--bump-sigma",
         [&a](double v) {
           a.bump_sigma_radps = v;
           a.bump_sigma_set = true;
         },
         "Override the scenario's bump yaw-rate std, rad/s (>= 0)")
      ->type_name("RADPS");
  cmd.add_option("--rho-trailer", a.rho_trailer,
                 "rho_2: weight of the trailer's cost in the cooperative tractor agent, > 0")
      ->capture_default_str()
      ->type_name("X");
}

}  // namespace

CLI::Validator digits_only() {
  return CLI::Validator(
      [](std::string& value) {
        const bool ok = !value.empty() && std::all_of(value.begin(), value.end(),
                                                      [](char c) { return c >= '0' && c <= '9'; });
        return ok ? std::string() : "must be a non-negative integer (got '" + value + "')";
      },
      "");
}

void check_agent_threads(int agent_threads) {
  if (agent_threads != 1 && agent_threads != 2) {
    throw std::invalid_argument("--agent-threads must be 1 or 2 (got " +
                                std::to_string(agent_threads) + ")");
  }
}

void set_sample_time(simulation::SimulationOptions& options, double dt_s) {
  options.runtime.controller.horizon.dt_s = dt_s;
  options.runtime.loop.period_s = dt_s;
  // The period's companions that the runtime and the vehicle bound by it: the phase step of
  // the GNSS alignment (<= period / 10), the watchdog (> period; it has no thread here) and the
  // vehicle's command timeout (commands come once a period, which must not count as silence).
  options.runtime.loop.phase_step_s = std::min(runtime::LoopOptions{}.phase_step_s, dt_s / 10.0);
  options.runtime.supervisor.watchdog_timeout_s =
      std::max(runtime::SupervisorOptions{}.watchdog_timeout_s, 2.0 * dt_s);
  options.vehicle.command_timeout_s =
      std::max(vehicle::VirtualVehicleOptions{}.command_timeout_s, 2.0 * dt_s);
}

namespace {

/// The sections of the configuration file that configure the control loop (--set may only
/// name keys in them).
constexpr std::array<std::string_view, 6> kLoopSections{"guidance", "controller", "estimator",
                                                        "loop",     "supervisor", "vehicle"};

/// One --set KEY=VALUE as a TOML line (dotted key), checked: a key in kLoopSections, a value.
std::string setting_line(const std::string& setting) {
  const std::size_t eq = setting.find('=');
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument("--set '" + setting + "': " + why);
  };
  if (eq == std::string::npos || eq == 0 || eq + 1 == setting.size()) {
    throw bad("expected KEY=VALUE, e.g. controller.model.actuator_lag=true");
  }
  const std::string key = setting.substr(0, eq);
  std::string value = setting.substr(eq + 1);
  const bool key_ok = std::all_of(key.begin(), key.end(), [](char ch) {
    return (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '_' || ch == '.';
  });
  const std::string_view section(key.data(), std::min(key.find('.'), key.size()));
  if (!key_ok || key.find('.') == std::string::npos ||
      std::find(kLoopSections.begin(), kLoopSections.end(), section) == kLoopSections.end()) {
    throw bad(
        "KEY must be a dotted key of the configuration file in [guidance], [controller], "
        "[estimator], [loop], [supervisor] or [vehicle] (docs/configuration.md)");
  }
  // A bare word is a string (kinematics=paper); numbers, booleans, arrays, quoted strings stay.
  char* end = nullptr;
  std::strtod(value.c_str(), &end);
  const bool number = end != nullptr && *end == '\0';
  if (!number && value != "true" && value != "false" && value.front() != '[' &&
      value.front() != '"') {
    std::string quoted = "\"";
    for (char ch : value) {
      if (ch == '"' || ch == '\\') quoted += '\\';
      quoted += ch;
    }
    value = quoted + "\"";
  }
  return key + " = " + value;
}

/// --config, then --set, onto the simulation's runtime options (see RunArgs::config_path).
void apply_settings(const RunArgs& args, simulation::SimulationOptions& o) {
  if (args.config_path.empty() && args.settings.empty()) return;
  ServeConfig c = default_serve_config();
  c.runtime = o.runtime;
  if (!args.config_path.empty()) {
    std::string text;
    try {
      text = config_detail::read_file(args.config_path);
    } catch (const std::exception& e) {
      throw std::invalid_argument(std::string("--config: ") + e.what());
    }
    apply_serve_config_text(c, text, is_json_config_file(args.config_path),
                            "--config " + args.config_path);
  }
  if (!args.settings.empty()) {
    std::string toml;
    for (const std::string& s : args.settings) toml += setting_line(s) + "\n";
    apply_serve_config_text(c, toml, false, "--set");
  }
  // What the command line decides stays: the structure, engaging at start, the path.
  runtime::RuntimeOptions r = c.runtime;
  r.initial_mode = o.runtime.initial_mode;
  r.controller.structure = o.runtime.controller.structure;
  r.engage_at_start = true;
  r.path = o.runtime.path;
  const double period_s = r.loop.period_s;
  const bool new_period = period_s != o.runtime.loop.period_s;
  o.runtime = std::move(r);
  // The vehicle is driven at the configured speed and speaks to the configured addresses.
  o.vehicle.scenario.speed_mps = o.runtime.speed_mps;
  o.vehicle.addresses = o.runtime.addresses;
  o.vehicle.field_origin = o.runtime.field_origin;
  if (new_period) set_sample_time(o, period_s);
}

}  // namespace

RunPlan make_run_plan(const RunArgs& args, bool with_controller) {
  std::optional<control::ControllerStructure> structure =
      control::ControllerStructure::kCentralized;
  if (with_controller) {
    structure = control::parse_controller_structure(args.controller);
    if (!structure) unknown("--controller", "controller", args.controller, controller_names());
  }
  const std::vector<std::string> scenarios = control::scenario_names();
  if (std::find(scenarios.begin(), scenarios.end(), args.scenario) == scenarios.end()) {
    unknown("--scenario", "scenario", args.scenario, scenarios);
  }
  const auto solver = control::parse_solver_kind(args.solver);
  if (!solver) unknown("--solver", "solver", args.solver, solver_names());
  const auto qp = control::parse_rti_qp_method(args.qp);
  if (!qp) unknown("--qp", "QP method", args.qp, qp_names());
  if (args.estimator != "rti" && args.estimator != "ipopt") {
    unknown("--estimator", "estimator solver", args.estimator, {"rti", "ipopt"});
  }
  check_agent_threads(args.agent_threads);
  if (!std::isfinite(args.laps) || args.laps <= 0.0 || args.laps > 1000.0) {
    throw std::invalid_argument("--laps must be finite and in (0, 1000] (got " + num(args.laps) +
                                ")");
  }
  if (args.horizon_steps < 1) {
    throw std::invalid_argument("--horizon must be >= 1 (got " +
                                std::to_string(args.horizon_steps) + ")");
  }
  if (!std::isfinite(args.dt_s) || args.dt_s <= 0.01 || args.dt_s > 1.0) {
    throw std::invalid_argument("--dt must be finite and in (0.01, 1] s, the loop's period (got " +
                                num(args.dt_s) + ")");
  }
  if (args.hessian != "gauss-newton" && args.hessian != "exact") {
    unknown("--hessian", "Hessian mode", args.hessian, {"gauss-newton", "exact"});
  }
  if (!std::isfinite(args.start_s_m)) {
    throw std::invalid_argument("--start-s must be finite (got " + num(args.start_s_m) + ")");
  }
  control::ScenarioOptions scenario = control::scenario_by_name(args.scenario);
  if (args.bump_sigma_set) {
    scenario.bump_yaw_rate_sigma_radps = args.bump_sigma_radps;  // validate() checks it
  }

  RunPlan plan;
  simulation::SimulationOptions& o = plan.options;
  o = simulation::options_for(scenario);  // the estimator's kinematics and speed matched
  runtime::RuntimeOptions& r = o.runtime;
  control::ControllerOptions& c = r.controller;
  // --model only changes the kinematics, e.g. to drive the steered trailer with eq. (1).
  if (args.model == "steered-axle") {
    c.model.kinematics = control::PredictionKinematics::kSteeredAxle;
  } else if (args.model == "paper") {
    c.model.kinematics = control::PredictionKinematics::kPaper;
  } else if (!args.model.empty()) {
    unknown("--model", "prediction model", args.model, {"steered-axle", "paper"});
  }
  c.structure = *structure;
  r.initial_mode = runtime::mode_of(*structure);
  c.solver = *solver;
  c.rti.qp = *qp;
  c.ipopt.hessian =
      args.hessian == "exact" ? control::HessianMode::kExact : control::HessianMode::kGaussNewton;
  c.weights.rho_trailer = args.rho_trailer;
  c.horizon.horizon_steps = args.horizon_steps;
  r.estimator.solver =
      args.estimator == "ipopt" ? control::MheSolverKind::kIpopt : control::MheSolverKind::kRti;
  o.vehicle.seed = args.seed;
  o.vehicle.start_s_m = args.start_s_m;
  set_sample_time(o, args.dt_s);
  o.laps = args.laps;
  o.engage_at_start = true;
  apply_settings(args, o);
  if (args.trajectory_path.empty()) {
    o.path = std::make_shared<const control::Path>(control::make_figure_eight());
    plan.path_name = "figure-8";
  } else {
    trajectory::ImportOptions import =
        trajectory::ImportOptions::for_vehicle(scenario.geometry, c.limits);
    import.field_origin = r.field_origin;
    TrajectoryFile file = load_trajectory_file(args.trajectory_path, import);
    o.path = std::move(file.path);
    plan.path_name = std::move(file.name);
  }
  // On an open path the trailer, straight behind the tractor, must start on the path too.
  const double behind_m = scenario.geometry.hitch_offset_m + scenario.geometry.trailer_drawbar_m;
  if (!o.path->closed() &&
      (args.start_s_m < behind_m - 1e-9 || args.start_s_m >= o.path->length_m())) {
    throw std::invalid_argument("--start-s must be in [" + num(behind_m) + ", " +
                                num(o.path->length_m()) + ") m on the open path '" +
                                plan.path_name +
                                "': the trailer starts L_d + L_i = " + num(behind_m) +
                                " m behind the tractor (got " + num(args.start_s_m) + ")");
  }
  o.validate();
  return plan;
}

int run_cli(int argc, char** argv) {
  try {
    CLI::App app{"hitch: NMPC guidance of a tractor with a steered trailer", "hitch"};
    app.set_version_flag("--version", std::string(HITCH_VERSION), "Print the version and exit");
    app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    app.require_subcommand(0, 1);

    RunArgs sim_args;
    CLI::App* sim = app.add_subcommand(
        "sim",
        "One run of the control loop against the virtual vehicle (simulated time), on the "
        "figure-8 or a trajectory file");
    sim->add_option("--controller", sim_args.controller,
                    "NMPC structure: " + join(controller_names()))
        ->required()
        ->type_name("NAME");
    add_run_options(*sim, sim_args);
    sim->add_option("--json", sim_args.json_path, "Write the run summary as JSON")
        ->type_name("FILE");
    sim->add_option("--csv", sim_args.csv_path, "Write one CSV row per sample")->type_name("FILE");

    RunArgs compare_args;
    CLI::App* compare = app.add_subcommand(
        "compare",
        "The three structures on one scenario and seed (or seeds), next to the paper's figures");
    add_run_options(*compare, compare_args);
    compare
        ->add_option("--seeds", compare_args.seeds,
                     "Run every seed from A to B (e.g. 1-10) instead of --seed: per-seed rows, "
                     "the mean of Table I and how often the paper's ordering holds")
        ->type_name("A-B")
        ->excludes(compare->get_option("--seed"));
    compare
        ->add_option("--json", compare_args.json_path,
                     "Write {\"runs\": [summary, ...]} as JSON (with --seeds also the seeds, the "
                     "means and the paper's ordering)")
        ->type_name("FILE");

    BenchArgs bench_args;
    CLI::App* bench = add_bench_subcommand(app, bench_args);

    ServeArgs serve_args;
    CLI::App* serve = add_serve_subcommand(app, serve_args);

    VehicleArgs vehicle_args;
    CLI::App* vehicle = add_vehicle_subcommand(app, vehicle_args);

    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      return app.exit(e) == 0 ? kExitOk : kExitUsage;
    }
    if (sim->parsed()) return run_sim(sim_args);
    if (compare->parsed()) return run_compare(compare_args);
    if (bench->parsed()) return run_bench(bench_args);
    if (vehicle->parsed()) return run_vehicle(vehicle_args);
    if (serve->parsed()) return run_serve(serve_args);
    std::cerr << app.help()
              << "hitch: error: a subcommand is required (sim, compare, bench, vehicle, serve)\n";
    return kExitUsage;
  } catch (const std::invalid_argument& e) {
    std::cerr << "hitch: error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "hitch: error: " << e.what() << "\n";
    return kExitFailure;
  }
}

}  // namespace hitch::app

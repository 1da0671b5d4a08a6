#include "cli.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "bench.hpp"
#include "csv_writer.hpp"
#include "serve_command.hpp"
#include "steady_clock.hpp"
#include "summary_json.hpp"
#include "thread_pair_runner.hpp"
#include "vehicle_command.hpp"

#ifndef HITCH_VERSION
#define HITCH_VERSION "unknown"
#endif

namespace hitch::app {
namespace {

using control::ControllerStructure;

/// The structures in the paper's table order (centralized, distributed, decentralized).
constexpr std::array<ControllerStructure, 3> kCompareOrder{ControllerStructure::kCentralized,
                                                           ControllerStructure::kDistributed,
                                                           ControllerStructure::kDecentralized};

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

/// An output file opened (and so checked) before the run, with a large write buffer.
struct OutputFile {
  std::string path;
  std::string flag;
  std::unique_ptr<char[]> buffer;
  std::ofstream stream;
};

constexpr std::size_t kOutputBufferBytes = 1 << 16;

/// Opens `path` for writing (truncating); nullptr when `path` is empty. Throws
/// std::invalid_argument naming the flag and the path when it cannot be opened.
std::unique_ptr<OutputFile> open_output(const std::string& path, std::string_view flag) {
  if (path.empty()) return nullptr;
  auto file = std::make_unique<OutputFile>();
  file->path = path;
  file->flag = std::string(flag);
  file->buffer = std::make_unique<char[]>(kOutputBufferBytes);
  file->stream.rdbuf()->pubsetbuf(file->buffer.get(), kOutputBufferBytes);
  errno = 0;
  file->stream.open(path, std::ios::out | std::ios::trunc);
  if (!file->stream.is_open()) {
    const int err = errno;
    throw std::invalid_argument(file->flag + ": cannot open '" + path + "' for writing" +
                                (err != 0 ? std::string(" (") + std::strerror(err) + ")" : ""));
  }
  return file;
}

/// Flushes and closes; throws std::runtime_error naming the file on a write error.
void finish_output(OutputFile& file) {
  file.stream.flush();
  file.stream.close();
  if (file.stream.fail()) {
    throw std::runtime_error(file.flag + ": writing '" + file.path + "' failed");
  }
}

void write_json(OutputFile* file, const nlohmann::json& json) {
  if (file == nullptr) return;
  file->stream << json.dump(2) << '\n';
  finish_output(*file);
}

std::string describe(const RunArgs& args, const control::ClosedLoopOptions& o) {
  return "scenario " + o.scenario.name + ", seed " + std::to_string(o.seed) + ", " + num(o.laps) +
         " lap(s), N = " + std::to_string(o.controller.horizon.horizon_steps) +
         ", Ts = " + num(o.controller.horizon.dt_s) + " s, solver " + args.solver;
}

/// The runner of the two agents of a structure: a worker thread with --agent-threads 2 and the
/// rti solver (make_controller() would ignore it for Ipopt, whose solves must not overlap), or
/// nullptr (one after the other).
std::unique_ptr<ThreadPairRunner> make_agent_runner(const RunArgs& args) {
  if (args.agent_threads != 2 || args.solver != "rti") return nullptr;
  return std::make_unique<ThreadPairRunner>();
}

/// One closed loop with the steady clock; progress and warnings on stderr. `runner` may be null.
control::ClosedLoopResult run_one(const control::ClosedLoopOptions& options,
                                  control::SampleObserver* observer, control::TaskRunner* runner) {
  const SteadyClock clock;
  const std::string name(control::to_string(options.controller.structure));
  std::cerr << "hitch: running " << name << " on " << options.scenario.name << "...\n";
  const double start_s = clock.now_s();
  control::ClosedLoopResult result = control::run_closed_loop(options, &clock, observer, runner);
  std::cerr << "hitch: " << name << ": " << result.summary.metrics.samples << " samples in "
            << num(clock.now_s() - start_s) << " s\n";
  if (!result.completed) {
    std::cerr << "hitch: warning: " << name << " stopped at the sample limit before completing "
              << num(options.laps) << " lap(s)\n";
  }
  return result;
}

int run_sim(const RunArgs& args) {
  const control::ClosedLoopOptions options = make_closed_loop_options(args, true);
  const std::unique_ptr<OutputFile> json = open_output(args.json_path, "--json");
  const std::unique_ptr<OutputFile> csv = open_output(args.csv_path, "--csv");
  std::unique_ptr<CsvSampleWriter> writer;
  if (csv) writer = std::make_unique<CsvSampleWriter>(csv->stream);

  const std::unique_ptr<ThreadPairRunner> runner =
      options.controller.structure == ControllerStructure::kCentralized ? nullptr
                                                                        : make_agent_runner(args);
  const control::ClosedLoopResult result = run_one(options, writer.get(), runner.get());
  if (csv) finish_output(*csv);
  write_json(json.get(), to_json(result.summary));

  const std::vector<control::RunSummary> runs{result.summary};
  std::cout << "hitch sim: controller " << args.controller << ", " << describe(args, options)
            << "\n\n"
            << format_table_i(runs, true) << "\n"
            << format_table_ii(runs, true) << "\n"
            << format_estimator(runs);
  return kExitOk;
}

int run_compare(const RunArgs& args) {
  control::ClosedLoopOptions options = make_closed_loop_options(args, false);
  const std::unique_ptr<OutputFile> json = open_output(args.json_path, "--json");

  const std::unique_ptr<ThreadPairRunner> runner = make_agent_runner(args);
  std::vector<control::RunSummary> runs;
  for (const ControllerStructure s : kCompareOrder) {
    options.controller.structure = s;
    runs.push_back(run_one(options, nullptr, runner.get()).summary);
  }
  write_json(json.get(), compare_to_json(runs));

  std::cout << "hitch compare: " << describe(args, options) << "\n"
            << "simulated: this program's plant simulator on this machine; paper (field): the "
               "paper's field test on the real vehicle\n";
  std::cout << "\n"
            << format_table_i(runs, true) << "\n"
            << format_table_ii(runs, true) << "\n"
            << format_estimator(runs);
  return kExitOk;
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
  cmd.add_option("--laps", a.laps, "Figure-8 laps to drive, in (0, 1000]; fractions allowed")
      ->capture_default_str()
      ->type_name("X");
  cmd.add_option("--horizon", a.horizon_steps, "Prediction horizon N, samples, >= 1")
      ->capture_default_str()
      ->type_name("N");
  cmd.add_option("--dt", a.dt_s, "Sample time Ts (control period and shooting interval), s, > 0")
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

control::ClosedLoopOptions make_closed_loop_options(const RunArgs& args, bool with_controller) {
  control::ClosedLoopOptions o;
  if (with_controller) {
    const auto s = control::parse_controller_structure(args.controller);
    if (!s) unknown("--controller", "controller", args.controller, controller_names());
    o.controller.structure = *s;
  }
  const std::vector<std::string> scenarios = control::scenario_names();
  if (std::find(scenarios.begin(), scenarios.end(), args.scenario) == scenarios.end()) {
    unknown("--scenario", "scenario", args.scenario, scenarios);
  }
  const auto solver = control::parse_solver_kind(args.solver);
  if (!solver) unknown("--solver", "solver", args.solver, solver_names());
  const auto qp = control::parse_rti_qp_method(args.qp);
  if (!qp) unknown("--qp", "QP method", args.qp, qp_names());
  o.controller.rti.qp = *qp;
  if (args.estimator == "rti") {
    o.estimator.solver = control::MheSolverKind::kRti;
  } else if (args.estimator == "ipopt") {
    o.estimator.solver = control::MheSolverKind::kIpopt;
  } else {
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
  if (!std::isfinite(args.dt_s) || args.dt_s <= 0.0) {
    throw std::invalid_argument("--dt must be finite and > 0 (got " + num(args.dt_s) + ")");
  }
  if (args.hessian == "gauss-newton") {
    o.controller.ipopt.hessian = control::HessianMode::kGaussNewton;
  } else if (args.hessian == "exact") {
    o.controller.ipopt.hessian = control::HessianMode::kExact;
  } else {
    unknown("--hessian", "Hessian mode", args.hessian, {"gauss-newton", "exact"});
  }
  o.scenario = control::scenario_by_name(args.scenario);
  // The controllers know the simulated vehicle (kinematics, geometry, actuators); --model only
  // changes the kinematics, e.g. to drive the steered trailer with eq. (1).
  o.controller.model = control::prediction_model_for(o.scenario);
  if (args.model == "steered-axle") {
    o.controller.model.kinematics = control::PredictionKinematics::kSteeredAxle;
  } else if (args.model == "paper") {
    o.controller.model.kinematics = control::PredictionKinematics::kPaper;
  } else if (!args.model.empty()) {
    unknown("--model", "prediction model", args.model, {"steered-axle", "paper"});
  }
  if (args.bump_sigma_set) {
    o.scenario.bump_yaw_rate_sigma_radps = args.bump_sigma_radps;  // validate() checks it
  }
  o.controller.weights.rho_trailer = args.rho_trailer;
  o.seed = args.seed;
  o.laps = args.laps;
  o.controller.solver = *solver;
  o.controller.horizon.horizon_steps = args.horizon_steps;
  o.controller.horizon.dt_s = args.dt_s;
  o.validate();
  return o;
}

int run_cli(int argc, char** argv) {
  try {
    CLI::App app{"hitch: NMPC guidance of a tractor with a steered trailer", "hitch"};
    app.set_version_flag("--version", std::string(HITCH_VERSION), "Print the version and exit");
    app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    app.require_subcommand(0, 1);

    RunArgs sim_args;
    CLI::App* sim = app.add_subcommand("sim", "One closed-loop run on the figure-8");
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
        "compare", "The three structures on one scenario and seed, next to the paper's figures");
    add_run_options(*compare, compare_args);
    compare
        ->add_option("--json", compare_args.json_path, "Write {\"runs\": [summary, ...]} as JSON")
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

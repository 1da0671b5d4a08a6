#include "sim_command.hpp"

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "csv_writer.hpp"
#include "hitch/simulation/run.hpp"
#include "sim_report.hpp"
#include "steady_clock.hpp"
#include "summary_json.hpp"
#include "thread_pair_runner.hpp"

namespace hitch::app {
namespace {

using control::ControllerStructure;
using nlohmann::json;

/// The structures in the paper's table order (centralized, distributed, decentralized).
constexpr std::array<ControllerStructure, 3> kCompareOrder{ControllerStructure::kCentralized,
                                                           ControllerStructure::kDistributed,
                                                           ControllerStructure::kDecentralized};

/// "%g" of a double, for messages.
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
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

void write_json(OutputFile* file, const json& j) {
  if (file == nullptr) return;
  file->stream << j.dump(2) << '\n';
  finish_output(*file);
}

/// "scenario wet-grass, seed 1, path figure-8 (closed, 160.1 m) from s = 5 m, 1 lap(s), N = 30,
/// Ts = 0.1 s, solver rti".
std::string describe(const RunPlan& plan, const std::string& seeds) {
  const simulation::SimulationOptions& o = plan.options;
  const control::Path& path = *o.path;
  const control::HorizonOptions& h = o.runtime.controller.horizon;
  return "scenario " + o.vehicle.scenario.name + ", " + seeds + ", path " + plan.path_name + " (" +
         (path.closed() ? "closed, " : "open, ") + num(path.length_m()) +
         " m) from s = " + num(o.vehicle.start_s_m) + " m, " +
         (path.closed() ? num(o.laps) + " lap(s)" : std::string("to its end")) +
         ", N = " + std::to_string(h.horizon_steps) + ", Ts = " + num(o.runtime.loop.period_s) +
         " s, solver " + std::string(control::to_string(o.runtime.controller.solver));
}

constexpr const char* kWhatIsSimulated =
    "simulated: the control loop of `hitch serve` against the virtual vehicle (CAN frames on "
    "simulated time; the estimator starts from the first GNSS fixes, guidance engages after its "
    "warm-up), timed on the computer that ran it; paper (field): the paper's field test on the "
    "real vehicle\n";

/// The runner of the two agents of a structure: a worker thread with --agent-threads 2 and the
/// rti solver (make_controller() would ignore it for Ipopt, whose solves must not overlap), or
/// nullptr (one after the other).
std::unique_ptr<ThreadPairRunner> make_agent_runner(const RunArgs& args, const RunPlan& plan) {
  if (args.agent_threads != 2 ||
      plan.options.runtime.controller.solver != control::SolverKind::kRti) {
    return nullptr;
  }
  return std::make_unique<ThreadPairRunner>();
}

/// A closed path ends with its laps, an open one where guidance hands the steering back at its
/// end. Anything else is worth a warning.
bool ended_as_planned(const simulation::SimulationResult& r, const control::Path& path) {
  return r.end ==
         (path.closed() ? simulation::RunEnd::kLapsCompleted : simulation::RunEnd::kPathComplete);
}

/// One simulation with the steady clock; progress and warnings on stderr. `runner` may be null.
simulation::SimulationResult run_one(const RunPlan& plan, simulation::SampleObserver* observer,
                                     control::TaskRunner* runner) {
  const SteadyClock clock;
  const simulation::SimulationOptions& o = plan.options;
  const std::string name(runtime::to_string(o.runtime.initial_mode));
  std::cerr << "hitch: running " << name << " on " << o.vehicle.scenario.name << ", seed "
            << o.vehicle.seed << "...\n";
  const double start_s = clock.now_s();
  simulation::SimulationResult r = simulation::run_simulation(o, &clock, observer, runner);
  std::cerr << "hitch: " << name << ": " << r.summary.metrics.samples << " engaged samples ("
            << r.samples << " in all) in " << num(clock.now_s() - start_s) << " s\n";
  if (!ended_as_planned(r, *o.path)) {
    std::cerr << "hitch: warning: " << name << ": " << simulation::describe_end(r) << "\n";
  }
  return r;
}

json run_json(const simulation::SimulationResult& r, const RunPlan& plan) {
  json j = to_json(r.summary);
  j["simulation"] =
      simulation_json(r, plan.path_name, *plan.options.path, plan.options.vehicle.start_s_m);
  return j;
}

}  // namespace

int run_sim(const RunArgs& args) {
  const RunPlan plan = make_run_plan(args, true);
  const std::unique_ptr<OutputFile> json_file = open_output(args.json_path, "--json");
  const std::unique_ptr<OutputFile> csv = open_output(args.csv_path, "--csv");
  std::unique_ptr<CsvSampleWriter> writer;
  if (csv) writer = std::make_unique<CsvSampleWriter>(csv->stream);

  const std::unique_ptr<ThreadPairRunner> runner =
      plan.options.runtime.initial_mode == runtime::Mode::kCentralized
          ? nullptr
          : make_agent_runner(args, plan);
  const simulation::SimulationResult result = run_one(plan, writer.get(), runner.get());
  if (csv) finish_output(*csv);
  write_json(json_file.get(), run_json(result, plan));

  const std::vector<control::RunSummary> runs{result.summary};
  std::cout << "hitch sim: controller " << args.controller << ", "
            << describe(plan, "seed " + std::to_string(args.seed)) << "\n"
            << "run: " << simulation::describe_end(result) << "\n\n"
            << format_table_i(runs, true) << "\n"
            << format_table_ii(runs, true) << "\n"
            << format_estimator(runs);
  return kExitOk;
}

int run_compare(const RunArgs& args) {
  RunPlan plan = make_run_plan(args, false);
  const bool many = !args.seeds.empty();
  const SeedRange seeds = many ? parse_seed_range(args.seeds) : SeedRange{args.seed, args.seed};
  const std::unique_ptr<OutputFile> json_file = open_output(args.json_path, "--json");

  const std::unique_ptr<ThreadPairRunner> runner = make_agent_runner(args, plan);
  std::vector<control::RunSummary> runs;
  json run_objects = json::array();
  for (std::uint64_t seed = seeds.first;; ++seed) {
    plan.options.vehicle.seed = seed;
    for (const ControllerStructure s : kCompareOrder) {
      plan.options.runtime.initial_mode = runtime::mode_of(s);
      plan.options.runtime.controller.structure = s;
      const simulation::SimulationResult r = run_one(plan, nullptr, runner.get());
      runs.push_back(r.summary);
      run_objects.push_back(run_json(r, plan));
    }
    if (seed == seeds.last) break;
  }
  const std::string seed_text =
      many ? "seeds " + std::to_string(seeds.first) + "-" + std::to_string(seeds.last)
           : "seed " + std::to_string(seeds.first);
  std::cout << "hitch compare: " << describe(plan, seed_text) << "\n" << kWhatIsSimulated;
  if (!many) {
    write_json(json_file.get(), json{{"runs", std::move(run_objects)}});
    std::cout << "\n"
              << format_table_i(runs, true) << "\n"
              << format_table_ii(runs, true) << "\n"
              << format_estimator(runs);
    return kExitOk;
  }
  const std::vector<control::RunSummary> means = mean_over_seeds(runs);
  const PaperOrder order = paper_order(runs);
  write_json(json_file.get(),
             seeds_json(json{{"runs", std::move(run_objects)}}, seeds, means, order));
  const std::vector<control::RunSummary> first(runs.begin(), runs.begin() + kCompareOrder.size());
  const int count = static_cast<int>(seeds.last - seeds.first + 1);
  std::cout << "\n"
            << format_table_i_seeds(runs) << "\n"
            << format_table_i_mean(means, count) << "\n"
            << format_paper_order(order) << "\n"
            << "Seed " << seeds.first << " (the times hardly depend on the seed):\n"
            << format_table_ii(first, true) << "\n"
            << format_estimator(first);
  return kExitOk;
}

}  // namespace hitch::app

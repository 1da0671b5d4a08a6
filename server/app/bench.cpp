#include "bench.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "steady_clock.hpp"
#include "thread_pair_runner.hpp"

namespace hitch::app {
namespace {

using control::AgentId;
using control::AgentTimingSummary;
using control::ControllerStructure;
using control::RtiQpMethod;
using control::TimingStats;
using nlohmann::json;

constexpr double kUsPerS = 1e6;
constexpr double kSPerMs = 1e-3;

/// The structures in the paper's table order.
constexpr std::array<ControllerStructure, 3> kStructures{ControllerStructure::kCentralized,
                                                         ControllerStructure::kDistributed,
                                                         ControllerStructure::kDecentralized};

/// Horizon scaling: N values, the horizon length of the first series and the Ts of the second.
constexpr std::array<int, 4> kScalingHorizons{15, 30, 60, 120};
constexpr double kScalingHorizonLength_s = 3.0;
constexpr double kScalingFixedDt_s = 0.1;
/// Laps per scaling row (at most): 16 runs, some at Ts = 25 ms, would otherwise take minutes.
constexpr double kScalingMaxLaps = 0.25;
constexpr std::array<RtiQpMethod, 2> kQpMethods{RtiQpMethod::kRiccati, RtiQpMethod::kCondensed};

/// The goals of issue #3.
constexpr double kGoalCentralizedStep_us = 60.0;
constexpr double kGoalCentralizedFeedback_us = 15.0;
constexpr double kGoalDecentralizedAgent_us = 15.0;
constexpr double kGoalIpoptOverRti = 40.0;
constexpr double kGoalPaperOverRti = 100.0;
constexpr double kGoalLongHorizon_us = 1000.0;
constexpr int kGoalLongHorizonSteps = 120;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------------------------------------
// Measuring

/// Times every run_both() of the runner it wraps: the wall time of one phase of both agents.
/// Sum per sample = preparation_wall_s + feedback_wall_s of ControllerOutput, which the
/// SampleRecord does not carry.
class TimedRunner final : public control::TaskRunner {
 public:
  TimedRunner(control::TaskRunner& inner, const control::Clock& clock)
      : inner_(inner), clock_(clock) {}
  void run_both(control::TaskRef first, control::TaskRef second) noexcept override {
    const double t0_s = clock_.now_s();
    inner_.run_both(first, second);
    elapsed_s_ += clock_.now_s() - t0_s;
    ++calls_;
  }
  /// Wall time since the last take (0 and false when run_both() was not called).
  bool take(double& elapsed_s) noexcept {
    const bool called = calls_ > 0;
    elapsed_s = elapsed_s_;
    elapsed_s_ = 0.0;
    calls_ = 0;
    return called;
  }

 private:
  control::TaskRunner& inner_;
  const control::Clock& clock_;
  double elapsed_s_ = 0.0;
  int calls_ = 0;
};

/// Collects the wall time of every sample: the runner's time when the agents went through it,
/// else (one agent, or Ipopt whose agents always run in turn) the sum of the agents' times.
class WallObserver final : public control::SampleObserver {
 public:
  explicit WallObserver(TimedRunner& runner) : runner_(runner) { wall_s_.reserve(8192); }
  void on_sample(const control::SampleRecord& record) override {
    double wall_s = 0.0;
    if (!runner_.take(wall_s)) {
      for (int i = 0; i < record.agents.count; ++i) wall_s += record.agents.items[i].overall_s;
    }
    wall_s_.push_back(wall_s);
  }
  const std::vector<double>& wall_s() const noexcept { return wall_s_; }

 private:
  TimedRunner& runner_;
  std::vector<double> wall_s_;
};

/// What one closed-loop run of the bench gives.
struct LapTimes {
  int samples = 0;
  int solver_failures = 0;
  std::vector<AgentTimingSummary> agents;  ///< In order of first appearance.
  TimingStats sample_wall;                 ///< s
};

std::string describe_run(const control::ClosedLoopOptions& o, int agent_threads) {
  return std::string(control::to_string(o.controller.structure)) + " (" +
         std::string(control::to_string(o.controller.solver)) +
         ", N = " + std::to_string(o.controller.horizon.horizon_steps) + ", " +
         std::string(control::to_string(o.controller.rti.qp)) + ", " +
         std::to_string(agent_threads) + " agent thread(s))";
}

/// One closed loop timed with the SteadyClock; the agents go through a sequential or a
/// two-thread runner wrapped in a TimedRunner.
LapTimes run_lap(const control::ClosedLoopOptions& options, int agent_threads) {
  const SteadyClock clock;
  control::SequentialRunner sequential;
  std::unique_ptr<ThreadPairRunner> pair;
  if (agent_threads == 2) pair = std::make_unique<ThreadPairRunner>();
  TimedRunner timed(pair ? static_cast<control::TaskRunner&>(*pair) : sequential, clock);
  WallObserver observer(timed);

  const std::string what = describe_run(options, agent_threads);
  std::cerr << "hitch: running " << what << " on " << options.scenario.name << "...\n";
  const control::ClosedLoopResult r = control::run_closed_loop(options, &clock, &observer, &timed);
  LapTimes lap;
  lap.samples = r.summary.metrics.samples;
  lap.solver_failures = r.summary.metrics.solver_failures;
  lap.agents = r.summary.metrics.timing;
  lap.sample_wall = control::timing_stats(observer.wall_s());
  if (lap.solver_failures > 0) {
    std::cerr << "hitch: warning: " << what << ": " << lap.solver_failures
              << " agent-samples without a successful solve\n";
  }
  return lap;
}

const AgentTimingSummary* find_agent(const LapTimes& lap, AgentId id) {
  for (const auto& a : lap.agents) {
    if (a.agent == id) return &a;
  }
  return nullptr;
}

/// The runs of one structure: rti with --agent-threads, rti with the other thread count (two
/// agents only), ipopt (unless --skip-ipopt).
struct StructureTimes {
  ControllerStructure structure = ControllerStructure::kCentralized;
  LapTimes rti;
  int rti_threads = 1;
  std::optional<LapTimes> rti_other;
  std::optional<LapTimes> ipopt;
};

StructureTimes measure_structure(control::ClosedLoopOptions options, ControllerStructure s,
                                 const BenchArgs& args) {
  StructureTimes t;
  t.structure = s;
  options.controller.structure = s;
  options.controller.solver = control::SolverKind::kRti;
  const bool two_agents = s != ControllerStructure::kCentralized;
  t.rti_threads = two_agents ? args.agent_threads : 1;
  t.rti = run_lap(options, t.rti_threads);
  if (two_agents) t.rti_other = run_lap(options, 3 - t.rti_threads);
  if (!args.skip_ipopt) {
    options.controller.solver = control::SolverKind::kIpopt;
    t.ipopt = run_lap(options, 1);
  }
  return t;
}

/// One row of the horizon scaling table (centralized, rti).
struct ScalingRow {
  std::string series;
  RtiQpMethod qp = RtiQpMethod::kRiccati;
  int horizon_steps = 0;
  double dt_s = 0.0;
  int samples = 0;
  int solver_failures = 0;
  AgentTimingSummary times;
};

double scaling_laps(const BenchArgs& args) { return std::min(kScalingMaxLaps, args.laps); }

std::vector<ScalingRow> measure_scaling(control::ClosedLoopOptions options, const BenchArgs& args) {
  options.controller.structure = ControllerStructure::kCentralized;
  options.controller.solver = control::SolverKind::kRti;
  options.laps = scaling_laps(args);
  std::vector<ScalingRow> rows;
  for (const bool fixed_length : {true, false}) {
    for (const RtiQpMethod qp : kQpMethods) {
      for (const int n : kScalingHorizons) {
        ScalingRow row;
        row.series = fixed_length ? "N*Ts=3s" : "Ts=0.1s";
        row.qp = qp;
        row.horizon_steps = n;
        row.dt_s = fixed_length ? kScalingHorizonLength_s / n : kScalingFixedDt_s;
        options.controller.rti.qp = qp;
        options.controller.horizon.horizon_steps = n;
        options.controller.horizon.dt_s = row.dt_s;
        const LapTimes lap = run_lap(options, 1);
        row.samples = lap.samples;
        row.solver_failures = lap.solver_failures;
        if (!lap.agents.empty()) row.times = lap.agents.front();
        rows.push_back(row);
      }
    }
  }
  return rows;
}

// ---------------------------------------------------------------------------------------------
// Goals

/// One goal of issue #3; `value` is empty when it was not measured.
struct Goal {
  std::string text;
  std::optional<double> value;
  double limit = 0.0;
  enum class Kind { kAtMost, kAtLeast, kGreater } kind = Kind::kAtMost;
  std::optional<bool> met() const {
    if (!value) return std::nullopt;
    switch (kind) {
      case Kind::kAtMost: return *value <= limit;
      case Kind::kAtLeast: return *value >= limit;
      case Kind::kGreater: return *value > limit;
    }
    return std::nullopt;
  }
};

double ratio(double numerator, double denominator) {
  return denominator > 0.0 ? numerator / denominator : kNaN;
}

/// Smallest ratio of overall medians over every agent (other / rti), or empty.
std::optional<double> min_ratio(const std::vector<StructureTimes>& all, bool paper) {
  std::optional<double> lowest;
  for (const StructureTimes& t : all) {
    for (const AgentTimingSummary& a : t.rti.agents) {
      double other_s = kNaN;
      if (paper) {
        const auto* row = control::find_paper_table_ii(a.agent);
        if (row != nullptr) other_s = row->overall_ms * kSPerMs;
      } else if (t.ipopt) {
        const AgentTimingSummary* ip = find_agent(*t.ipopt, a.agent);
        if (ip != nullptr) other_s = ip->overall.median_s;
      }
      const double r = ratio(other_s, a.overall.median_s);
      if (std::isfinite(r) && (!lowest || r < *lowest)) lowest = r;
    }
  }
  return lowest;
}

const AgentTimingSummary* find_in(const std::vector<StructureTimes>& all, AgentId id) {
  for (const StructureTimes& t : all) {
    if (const AgentTimingSummary* a = find_agent(t.rti, id)) return a;
  }
  return nullptr;
}

/// Largest overall median at N = 120 over both scaling series (riccati), us.
std::optional<double> long_horizon_us(const std::vector<ScalingRow>& rows) {
  std::optional<double> worst;
  for (const ScalingRow& r : rows) {
    if (r.qp != RtiQpMethod::kRiccati || r.horizon_steps != kGoalLongHorizonSteps) continue;
    const double v = r.times.overall.median_s * kUsPerS;
    if (!worst || v > *worst) worst = v;
  }
  return worst;
}

std::vector<Goal> evaluate_goals(const std::vector<StructureTimes>& all,
                                 const std::vector<ScalingRow>& scaling) {
  std::vector<Goal> goals;
  const AgentTimingSummary* ce = find_in(all, AgentId::kCentralized);
  auto us = [](const AgentTimingSummary* a, TimingStats AgentTimingSummary::*phase) {
    return a != nullptr ? std::optional<double>((a->*phase).median_s * kUsPerS) : std::nullopt;
  };
  goals.push_back({"CeNMPC prepare+feedback median, us", us(ce, &AgentTimingSummary::overall),
                   kGoalCentralizedStep_us, Goal::Kind::kAtMost});
  goals.push_back({"CeNMPC feedback median, us", us(ce, &AgentTimingSummary::feedback),
                   kGoalCentralizedFeedback_us, Goal::Kind::kAtMost});
  for (const AgentId id : {AgentId::kDecentralizedTractor, AgentId::kDecentralizedTrailer}) {
    goals.push_back({std::string(control::to_string(id)) + " prepare+feedback median, us",
                     us(find_in(all, id), &AgentTimingSummary::overall), kGoalDecentralizedAgent_us,
                     Goal::Kind::kAtMost});
  }
  goals.push_back({"ipopt/rti of the overall medians, lowest over the agents",
                   min_ratio(all, false), kGoalIpoptOverRti, Goal::Kind::kAtLeast});
  goals.push_back({"paper/rti of the overall medians, lowest over the agents", min_ratio(all, true),
                   kGoalPaperOverRti, Goal::Kind::kGreater});
  goals.push_back({"CeNMPC N = 120 prepare+feedback median (riccati, worse series), us",
                   long_horizon_us(scaling), kGoalLongHorizon_us, Goal::Kind::kAtMost});
  return goals;
}

// ---------------------------------------------------------------------------------------------
// Text output

/// Right-aligned number with `decimals`, "-" for NaN.
std::string cell(double v, int width, int decimals) {
  char buf[48];
  if (std::isnan(v)) {
    std::snprintf(buf, sizeof buf, "%*s", width, "-");
  } else {
    std::snprintf(buf, sizeof buf, "%*.*f", width, decimals, v);
  }
  return buf;
}

std::string left(std::string_view text, int width) {
  std::string s(text);
  if (static_cast<int>(s.size()) < width) s.append(static_cast<std::size_t>(width) - s.size(), ' ');
  return s + "  ";
}

std::string stats_cells(const TimingStats& t, int width) {
  return cell(t.median_s * kUsPerS, width, 1) + cell(t.p95_s * kUsPerS, width, 1) +
         cell(t.max_s * kUsPerS, width, 1);
}

std::string format_agent_rows(const StructureTimes& t, const AgentTimingSummary& rti) {
  using Phase = TimingStats AgentTimingSummary::*;
  struct PhaseRow {
    const char* name;
    Phase phase;
    double paper_ms;
  };
  const control::PaperTableIIRow* paper = control::find_paper_table_ii(rti.agent);
  const std::array<PhaseRow, 3> phases{
      {{"preparation", &AgentTimingSummary::preparation, paper ? paper->preparation_ms : kNaN},
       {"feedback", &AgentTimingSummary::feedback, paper ? paper->feedback_ms : kNaN},
       {"overall", &AgentTimingSummary::overall, paper ? paper->overall_ms : kNaN}}};
  const AgentTimingSummary* ipopt = t.ipopt ? find_agent(*t.ipopt, rti.agent) : nullptr;
  std::string out;
  for (const PhaseRow& p : phases) {
    const TimingStats& r = rti.*p.phase;
    const bool has_ratio = ipopt != nullptr && p.phase != &AgentTimingSummary::preparation;
    out += left(control::to_string(rti.agent), 21) + left(p.name, 11) + stats_cells(r, 9);
    out += ipopt != nullptr ? stats_cells(ipopt->*p.phase, 10) : cell(kNaN, 30, 1);
    out += cell(has_ratio ? ratio((ipopt->*p.phase).median_s, r.median_s) : kNaN, 11, 1);
    out += cell(p.paper_ms, 10, 4) + cell(ratio(p.paper_ms * kSPerMs, r.median_s), 11, 1);
    out += "\n";
  }
  return out;
}

std::string format_agents(const std::vector<StructureTimes>& all, const BenchArgs& args) {
  std::string out =
      "Per-agent time per sample over the lap, us, measured in this run\n"
      "  rti: one real-time iteration, --qp " +
      args.qp + ", " + std::to_string(args.agent_threads) +
      " agent thread(s); ipopt: solved to convergence (all of it counts as "
      "feedback)\n  ratios of the medians; paper: Table II (field test), ms\n";
  out += left("agent", 21) + left("phase", 11) +
         "  rti med      p95      max  ipopt med       p95       max  ipopt/rti  paper ms  "
         "paper/rti\n";
  for (const StructureTimes& t : all) {
    for (const AgentTimingSummary& a : t.rti.agents) out += format_agent_rows(t, a);
  }
  return out;
}

std::string format_walls(const std::vector<StructureTimes>& all) {
  std::string out =
      "Wall time of a whole sample (preparation_wall + feedback_wall), rti, us; agents one "
      "after the other (1 thread) or on two threads (ThreadPairRunner)\n";
  out += left("structure", 13) + left("agent threads", 13) +
         "samples     median        p95        max  median vs 1 thread\n";
  for (const StructureTimes& t : all) {
    std::vector<std::pair<int, const LapTimes*>> laps{{t.rti_threads, &t.rti}};
    if (t.rti_other) laps.emplace_back(3 - t.rti_threads, &*t.rti_other);
    std::sort(laps.begin(), laps.end());
    const double one_thread_s = laps.front().second->sample_wall.median_s;
    for (const auto& [threads, lap] : laps) {
      out += left(control::to_string(t.structure), 13) +
             left(std::to_string(threads) + (t.rti_other ? "" : " (one agent)"), 13) +
             cell(lap->samples, 7, 0) + stats_cells(lap->sample_wall, 11) +
             (threads == 2 ? cell(ratio(lap->sample_wall.median_s, one_thread_s), 19, 2) : "") +
             "\n";
    }
  }
  return out;
}

std::string format_scaling(const std::vector<ScalingRow>& rows, const BenchArgs& args) {
  char head[200];
  std::snprintf(head, sizeof head,
                "Horizon scaling: centralized rti, %g lap per row (shorter than the runs above), "
                "medians, us\n",
                scaling_laps(args));
  std::string out = head;
  out += left("series", 8) + left("qp", 9) +
         "   N    Ts s  samples  failures  preparation  feedback   overall\n";
  for (const ScalingRow& r : rows) {
    out += left(r.series, 8) + left(control::to_string(r.qp), 9) + cell(r.horizon_steps, 4, 0) +
           cell(r.dt_s, 8, 3) + cell(r.samples, 9, 0) + cell(r.solver_failures, 10, 0) +
           cell(r.times.preparation.median_s * kUsPerS, 13, 1) +
           cell(r.times.feedback.median_s * kUsPerS, 10, 1) +
           cell(r.times.overall.median_s * kUsPerS, 10, 1) + "\n";
  }
  return out;
}

std::string format_goals(const std::vector<Goal>& goals) {
  std::string out = "Goals of issue #3:\n";
  int met = 0, measured = 0;
  for (const Goal& g : goals) {
    const char* op =
        g.kind == Goal::Kind::kAtMost ? "<=" : (g.kind == Goal::Kind::kAtLeast ? ">=" : ">");
    char buf[256];
    if (g.value) {
      std::snprintf(buf, sizeof buf, "  %s: %.1f %s %g: %s\n", g.text.c_str(), *g.value, op,
                    g.limit, *g.met() ? "met" : "NOT met");
      ++measured;
      met += *g.met() ? 1 : 0;
    } else {
      std::snprintf(buf, sizeof buf, "  %s %s %g: not measured in this run\n", g.text.c_str(), op,
                    g.limit);
    }
    out += buf;
  }
  out += "  met " + std::to_string(met) + " of " + std::to_string(measured) + " measured (" +
         std::to_string(goals.size()) + " goals)\n";
  return out;
}

// ---------------------------------------------------------------------------------------------
// JSON

json stats_us(const TimingStats& t) {
  return {{"median", t.median_s * kUsPerS}, {"p95", t.p95_s * kUsPerS}, {"max", t.max_s * kUsPerS}};
}

json phases_us(const AgentTimingSummary& a) {
  return {{"preparation", stats_us(a.preparation)},
          {"feedback", stats_us(a.feedback)},
          {"overall", stats_us(a.overall)}};
}

json agent_json(const StructureTimes& t, const AgentTimingSummary& rti) {
  json j{{"structure", control::to_string(t.structure)},
         {"agent", control::to_string(rti.agent)},
         {"samples", rti.samples},
         {"solver_failures", t.rti.solver_failures},
         {"rti_us", phases_us(rti)},
         {"ipopt_us", nullptr},
         {"ipopt_over_rti", nullptr}};
  if (const AgentTimingSummary* ip = t.ipopt ? find_agent(*t.ipopt, rti.agent) : nullptr) {
    j["ipopt_us"] = phases_us(*ip);
    j["ipopt_over_rti"] = {{"feedback", ratio(ip->feedback.median_s, rti.feedback.median_s)},
                           {"overall", ratio(ip->overall.median_s, rti.overall.median_s)}};
  }
  if (const auto* p = control::find_paper_table_ii(rti.agent)) {
    j["paper_ms"] = {{"preparation", p->preparation_ms},
                     {"feedback", p->feedback_ms},
                     {"overall", p->overall_ms}};
    auto over = [](double paper_ms, double rti_s) { return ratio(paper_ms * kSPerMs, rti_s); };
    j["paper_over_rti"] = {{"preparation", over(p->preparation_ms, rti.preparation.median_s)},
                           {"feedback", over(p->feedback_ms, rti.feedback.median_s)},
                           {"overall", over(p->overall_ms, rti.overall.median_s)}};
  }
  return j;
}

json walls_json(const StructureTimes& t) {
  json rows = json::array();
  auto add = [&](int threads, const LapTimes& lap) {
    json r = stats_us(lap.sample_wall);
    r["structure"] = control::to_string(t.structure);
    r["agent_threads"] = threads;
    r["samples"] = lap.samples;
    rows.push_back(r);
  };
  add(t.rti_threads, t.rti);
  if (t.rti_other) add(3 - t.rti_threads, *t.rti_other);
  return rows;
}

json scaling_json(const std::vector<ScalingRow>& rows, const BenchArgs& args) {
  json out = {{"laps", scaling_laps(args)}, {"rows", json::array()}};
  for (const ScalingRow& r : rows) {
    out["rows"].push_back({{"series", r.series},
                           {"qp", control::to_string(r.qp)},
                           {"horizon_steps", r.horizon_steps},
                           {"dt_s", r.dt_s},
                           {"samples", r.samples},
                           {"solver_failures", r.solver_failures},
                           {"preparation_us", r.times.preparation.median_s * kUsPerS},
                           {"feedback_us", r.times.feedback.median_s * kUsPerS},
                           {"overall_us", r.times.overall.median_s * kUsPerS}});
  }
  return out;
}

json goals_json(const std::vector<Goal>& goals) {
  json out = json::array();
  for (const Goal& g : goals) {
    const std::optional<bool> met = g.met();
    out.push_back({{"goal", g.text},
                   {"value", g.value ? json(*g.value) : json(nullptr)},
                   {"limit", g.limit},
                   {"met", met ? json(*met) : json(nullptr)}});
  }
  return out;
}

json bench_json(const BenchArgs& args, const std::vector<StructureTimes>& all,
                const std::optional<std::vector<ScalingRow>>& scaling,
                const std::vector<Goal>& goals, double load_before, double load_after) {
  json j{{"scenario", args.scenario},
         {"seed", args.seed},
         {"laps", args.laps},
         {"horizon_steps", args.horizon_steps},
         {"dt_s", args.dt_s},
         {"qp", args.qp},
         {"agent_threads", args.agent_threads},
         {"ipopt", !args.skip_ipopt},
         {"agents", json::array()},
         {"sample_wall_us", json::array()},
         {"scaling", scaling ? scaling_json(*scaling, args) : json(nullptr)},
         {"goals", goals_json(goals)},
         {"load_average", {{"before", load_before}, {"after", load_after}}}};
  for (const StructureTimes& t : all) {
    for (const AgentTimingSummary& a : t.rti.agents) j["agents"].push_back(agent_json(t, a));
    for (const json& w : walls_json(t)) j["sample_wall_us"].push_back(w);
  }
  return j;
}

// ---------------------------------------------------------------------------------------------
// Arguments and files

/// The options of the runs, validated by the same code as `sim` (messages name the flags).
control::ClosedLoopOptions make_options(const BenchArgs& args) {
  RunArgs run;
  run.scenario = args.scenario;
  run.seed = args.seed;
  run.laps = args.laps;
  run.horizon_steps = args.horizon_steps;
  run.dt_s = args.dt_s;
  run.qp = args.qp;
  run.agent_threads = args.agent_threads;
  return make_closed_loop_options(run, false);
}

/// The 1-minute load average (/proc/loadavg), NaN where unavailable: printed with the figures,
/// because on a shared 2-core machine it says how much the timings can be trusted.
double load_average() {
  std::ifstream in("/proc/loadavg");
  double one_minute = kNaN;
  if (!(in >> one_minute)) return kNaN;
  return one_minute;
}

/// Opens --json before anything runs (std::invalid_argument naming the flag and the path).
std::unique_ptr<std::ofstream> open_json(const std::string& path) {
  if (path.empty()) return nullptr;
  errno = 0;
  auto out = std::make_unique<std::ofstream>(path, std::ios::out | std::ios::trunc);
  if (!out->is_open()) {
    const int err = errno;
    throw std::invalid_argument("--json: cannot open '" + path + "' for writing" +
                                (err != 0 ? std::string(" (") + std::strerror(err) + ")" : ""));
  }
  return out;
}

void write_json(std::ofstream& out, const std::string& path, const json& j) {
  out << j.dump(2) << '\n';
  out.close();
  if (out.fail()) throw std::runtime_error("--json: writing '" + path + "' failed");
}

/// CLI11 would wrap "-3" into a huge unsigned seed: accept decimal digits only.
CLI::Validator digits_only() {
  return CLI::Validator(
      [](std::string& value) {
        const bool ok = !value.empty() && std::all_of(value.begin(), value.end(),
                                                      [](char c) { return c >= '0' && c <= '9'; });
        return ok ? std::string() : "must be a non-negative integer (got '" + value + "')";
      },
      "");
}

}  // namespace

CLI::App* add_bench_subcommand(CLI::App& app, BenchArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "bench", "Time the real-time iteration against Ipopt and the paper (issue #3)");
  cmd->add_option(
         "--scenario", a.scenario,
         "Plant scenario: " +
             [] {
               std::string s;
               for (const auto& n : control::scenario_names()) s += (s.empty() ? "" : ", ") + n;
               return s;
             }())
      ->capture_default_str()
      ->type_name("NAME");
  cmd->add_option("--seed", a.seed, "Seed of the plant's random processes")
      ->check(digits_only())
      ->capture_default_str()
      ->type_name("N");
  cmd->add_option("--laps", a.laps,
                  "Laps of each per-agent run, in (0, 1000]; scaling rows use min(0.25, X)")
      ->capture_default_str()
      ->type_name("X");
  cmd->add_option("--horizon", a.horizon_steps, "Prediction horizon N of the per-agent runs")
      ->capture_default_str()
      ->type_name("N");
  cmd->add_option("--dt", a.dt_s, "Sample time Ts of the per-agent runs, s, > 0")
      ->capture_default_str()
      ->type_name("S");
  cmd->add_option("--qp", a.qp, "QP method of the rti solver: riccati, condensed")
      ->capture_default_str()
      ->type_name("NAME");
  cmd->add_option("--agent-threads", a.agent_threads,
                  std::string(kAgentThreadsHelp) +
                      ". Here: the threads of the per-agent table; the wall-time table has both")
      ->capture_default_str()
      ->type_name("1|2");
  cmd->add_option("--json", a.json_path, "Write the figures as JSON (times in us)")
      ->type_name("FILE");
  cmd->add_flag("--skip-ipopt", a.skip_ipopt, "Do not run Ipopt (quick runs; no ipopt/rti)");
  cmd->add_flag("--scaling,!--no-scaling", a.scaling,
                "Measure the horizon scaling (default) or not");
  return cmd;
}

int run_bench(const BenchArgs& args) {
  const control::ClosedLoopOptions options = make_options(args);
  const std::unique_ptr<std::ofstream> json_file = open_json(args.json_path);
  const double load_before = load_average();

  std::vector<StructureTimes> all;
  for (const ControllerStructure s : kStructures)
    all.push_back(measure_structure(options, s, args));
  std::optional<std::vector<ScalingRow>> scaling;
  if (args.scaling) scaling = measure_scaling(options, args);
  const std::vector<Goal> goals =
      evaluate_goals(all, scaling ? *scaling : std::vector<ScalingRow>{});

  const double load_after = load_average();
  if (json_file) {
    write_json(*json_file, args.json_path,
               bench_json(args, all, scaling, goals, load_before, load_after));
  }
  char head[256];
  std::snprintf(head, sizeof head,
                "hitch bench: scenario %s, seed %llu, %g lap(s), N = %d, Ts = %g s, qp %s, "
                "agent threads %d%s\n",
                args.scenario.c_str(), static_cast<unsigned long long>(args.seed), args.laps,
                args.horizon_steps, args.dt_s, args.qp.c_str(), args.agent_threads,
                args.skip_ipopt ? ", without ipopt" : "");
  char load[160];
  std::snprintf(load, sizeof load,
                "Load average (1 min) %.2f before, %.2f after; quote medians, the machine is "
                "shared and noisy.\n\n",
                load_before, load_after);
  std::cout << head << load << format_agents(all, args) << "\n" << format_walls(all) << "\n";
  if (scaling) std::cout << format_scaling(*scaling, args) << "\n";
  std::cout << format_goals(goals);
  return kExitOk;
}

}  // namespace hitch::app

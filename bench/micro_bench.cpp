/// \file
/// hitch_micro_bench (Google Benchmark): the two RTI phases of the centralized and the two
/// decentralized agents at N = 30 on a fixed, realistic OcpData (a straight reference with the
/// vehicle 0.5 m beside it, slip as on wet grass), riccati against condensed; and the hand-off
/// cost of ThreadPairRunner against running both tasks on the calling thread.
///
/// The plan is first converged by repeated iterations on the same data, so every measured
/// iteration does the same work: the steady state of a closed loop on a straight. Feedback is
/// timed by hand (UseManualTime) because each feedback needs a fresh prepare, which must not be
/// counted. Not part of ctest; run `build/bench/hitch_micro_bench --benchmark_repetitions=5
/// --benchmark_report_aggregates_only=true` and quote medians.

#include <benchmark/benchmark.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "hitch/control/controllers/task_runner.hpp"
#include "hitch/control/ocp/agent_ocps.hpp"
#include "hitch/control/solvers/rti_solver.hpp"
#include "thread_pair_runner.hpp"

namespace {

using namespace hitch::control;

constexpr double kOffsetM = 0.5;
constexpr int kConvergeIterations = 50;

struct AgentCase {
  std::string name;
  OcpDefinition (*make)(const HorizonOptions&, const PredictionModelOptions&, const NmpcWeights&,
                        const SteeringLimits&);
};

const std::vector<AgentCase>& agent_cases() {
  static const std::vector<AgentCase> cases{
      {"centralized", &make_centralized_ocp},
      {"decentralized-tractor", &make_decentralized_tractor_ocp},
      {"decentralized-trailer", &make_decentralized_trailer_ocp}};
  return cases;
}

/// Straight reference along +x at 1 m/s with Ts = 0.1 s; the vehicle starts kOffsetM to its
/// left, the trailer 2.4 m behind the tractor (the shape of tests/control/test_rti_solver.cpp).
/// The agent's kinematic states of the six-state `x` (its actuator lag states, if any, at 0).
void fill_kinematic(const OcpDefinition& def, const Eigen::Matrix<double, 6, 1>& x,
                    Eigen::Ref<Eigen::VectorXd> out) {
  out.setZero();
  if (def.nx() >= 6) {
    out.head<6>() = x;
  } else if (def.np() == 0) {
    out.head<3>() = x.head<3>();  // the decentralized tractor
  } else {
    out.head<3>() = x.segment<3>(3);  // the decentralized trailer
  }
}

OcpData straight_data(const OcpDefinition& def) {
  OcpData d = OcpData::allocate(def);
  Eigen::Matrix<double, 6, 1> full;
  full << 0.0, kOffsetM, 0.05, -2.4, kOffsetM, 0.0;
  for (int k = 0; k <= def.horizon_steps; ++k) {
    Eigen::Matrix<double, 6, 1> r;
    r << 0.1 * k, 0.0, 0.0, 0.1 * k - 2.4, 0.0, 0.0;
    fill_kinematic(def, r, d.state_ref.col(k));
  }
  fill_kinematic(def, full, d.x0);
  d.stage_params.setConstant(full(2));  // the decentralized trailer holds psi_t
  d.model.slip = {0.9, 0.85, 0.85};
  return d;
}

/// A solver with its data and a plan converged on that data.
struct Fixture {
  Fixture(const AgentCase& c, RtiQpMethod qp)
      : def(c.make(HorizonOptions{}, PredictionModelOptions{}, NmpcWeights{}, SteeringLimits{})),
        data(straight_data(def)),
        plan(OcpSolution::allocate(def)) {
    RtiOptions options;
    options.qp = qp;
    solver = make_rti_solver(def, options);
    for (int i = 0; i < kConvergeIterations; ++i) solver->solve(data, plan);
  }
  OcpDefinition def;
  OcpData data;
  OcpSolution plan;
  std::unique_ptr<OcpSolver> solver;
};

void prepare_phase(benchmark::State& state, const AgentCase& c, RtiQpMethod qp) {
  Fixture f(c, qp);
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.solver->prepare(f.data, f.plan));
  }
}

void feedback_phase(benchmark::State& state, const AgentCase& c, RtiQpMethod qp) {
  Fixture f(c, qp);
  for (auto _ : state) {
    f.solver->prepare(f.data, f.plan);
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(f.solver->feedback(f.data, f.plan));
    const auto t1 = std::chrono::steady_clock::now();
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
  }
}

/// Busy work of `ns` on the current thread (no sleep: an agent phase computes).
void busy_for(std::chrono::nanoseconds ns) noexcept {
  const auto end = std::chrono::steady_clock::now() + ns;
  while (std::chrono::steady_clock::now() < end) {
  }
}

/// Both tasks busy for `work`: sequential takes 2x, two threads ideally 1x.
void run_handoffs(benchmark::State& state, TaskRunner& runner, std::chrono::nanoseconds work) {
  auto task = [work]() noexcept { busy_for(work); };
  auto other = [work]() noexcept { busy_for(work); };
  for (auto _ : state) runner.run_both(TaskRef(task), TaskRef(other));
}

/// range(0): work of each task, ns.
void handoff_sequential(benchmark::State& state) {
  SequentialRunner runner;
  run_handoffs(state, runner, std::chrono::nanoseconds(state.range(0)));
}

/// range(0): work of each task, ns; range(1): the runner's spin before sleeping, us.
void handoff_thread_pair(benchmark::State& state) {
  hitch::app::ThreadPairRunner runner{std::chrono::microseconds(state.range(1))};
  run_handoffs(state, runner, std::chrono::nanoseconds(state.range(0)));
}

/// As in the closed loop: between hand-offs the calling thread works for range(1) us on
/// something else (estimator, plant), so the worker's spin runs out and it sleeps; only
/// run_both() is timed. range(0): work of each task, ns. Default spin.
void handoff_after_gap(benchmark::State& state) {
  hitch::app::ThreadPairRunner runner;
  const std::chrono::nanoseconds work(state.range(0));
  const std::chrono::microseconds gap(state.range(1));
  auto task = [work]() noexcept { busy_for(work); };
  auto other = [work]() noexcept { busy_for(work); };
  for (auto _ : state) {
    busy_for(gap);
    const auto t0 = std::chrono::steady_clock::now();
    runner.run_both(TaskRef(task), TaskRef(other));
    const auto t1 = std::chrono::steady_clock::now();
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
  }
}

void register_all() {
  for (const AgentCase& c : agent_cases()) {
    for (const RtiQpMethod qp : {RtiQpMethod::kRiccati, RtiQpMethod::kCondensed}) {
      const std::string suffix = "/" + c.name + "/" + std::string(to_string(qp));
      benchmark::RegisterBenchmark(("RtiPrepare" + suffix).c_str(), prepare_phase, c, qp)
          ->Unit(benchmark::kMicrosecond);
      benchmark::RegisterBenchmark(("RtiFeedback" + suffix).c_str(), feedback_phase, c, qp)
          ->UseManualTime()
          ->Unit(benchmark::kMicrosecond);
    }
  }
  // Work of each task: 0 (the pure hand-off cost) or 10 us (an agent phase); the runner's spin:
  // none (futex at once), the default, or long.
  benchmark::RegisterBenchmark("HandOff/sequential", handoff_sequential)
      ->ArgName("work_ns")
      ->Arg(0)
      ->Arg(10'000)
      ->Unit(benchmark::kMicrosecond);
  const auto default_spin_us =
      static_cast<int64_t>(hitch::app::ThreadPairRunner::kDefaultSpin.count());
  benchmark::RegisterBenchmark("HandOff/thread-pair", handoff_thread_pair)
      ->ArgNames({"work_ns", "spin_us"})
      ->ArgsProduct({{0, 10'000}, {0, default_spin_us, 1000}})
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("HandOff/thread-pair-after-gap", handoff_after_gap)
      ->ArgNames({"work_ns", "gap_us"})
      ->ArgsProduct({{0, 10'000}, {20, 400}})
      ->UseManualTime()
      ->Unit(benchmark::kMicrosecond);
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

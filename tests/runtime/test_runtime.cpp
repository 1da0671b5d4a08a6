// The runtime's threads against the virtual vehicle on its own thread over a socketpair (the
// embedded default of `hitch serve`): requests from another thread, the bounded telemetry
// queue, the watchdog, a vanished peer and bus-off. Real time, so the checks are on states and
// counts, never on durations.

#include <gtest/gtest.h>
#include <unistd.h>

#include <thread>

#include "hitch/runtime/runtime.hpp"
#include "hitch/vehicle/vehicle_loop.hpp"
#include "hitch/vio/fault_injector.hpp"
#include "hitch/vio/linux_can_frame.hpp"
#include "hitch/vio/socketpair_transport.hpp"

namespace hitch::runtime {
namespace {

using namespace std::chrono_literals;

/// The vehicle on a thread; its transport end is reachable for fault injection.
struct VehicleThread {
  explicit VehicleThread(std::unique_ptr<vio::SocketpairTransport> t)
      : transport(std::move(t)), vehicle(vehicle::VirtualVehicleOptions{}) {
    thread = std::thread([this] { (void)vehicle::run_virtual_vehicle(vehicle, *transport, stop); });
  }
  ~VehicleThread() { halt(); }
  void halt() {
    stop.store(true);
    if (thread.joinable()) thread.join();
  }
  std::unique_ptr<vio::SocketpairTransport> transport;
  vehicle::VirtualVehicle vehicle;
  std::atomic<bool> stop{false};
  std::thread thread;
};

struct Bench {
  /// With `faults`, the controller's end goes through a vio::FaultInjector.
  explicit Bench(RuntimeOptions options, const LoopHooks& hooks = {},
                 const vio::FaultConfig* faults = nullptr) {
    auto [a, b] = vio::make_socketpair_transports();
    if (faults != nullptr) {
      auto injector = std::make_unique<vio::FaultInjector>(std::move(a), *faults);
      injector_ = injector.get();
      controller_end = std::move(injector);
    } else {
      controller_end = std::move(a);
    }
    vehicle = std::make_unique<VehicleThread>(std::move(b));
    runtime = std::make_unique<Runtime>(options, *controller_end, nullptr, hooks);
  }
  ~Bench() {
    runtime->stop();
    vehicle->halt();
  }
  /// Polls `state()` until `want` or `timeout`.
  bool wait_for(SupervisorState want, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (runtime->state() == want) return true;
      std::this_thread::sleep_for(10ms);
    }
    return runtime->state() == want;
  }
  std::unique_ptr<vio::CanTransport> controller_end;
  vio::FaultInjector* injector_ = nullptr;
  std::unique_ptr<VehicleThread> vehicle;
  std::unique_ptr<Runtime> runtime;
};

RuntimeOptions manual_options() {
  RuntimeOptions o;
  o.engage_at_start = false;
  return o;
}

TEST(Runtime, RequestsFromAnotherThreadAreAnsweredAtASampleBoundary) {
  Bench bench(manual_options());
  EXPECT_EQ(bench.runtime->engage().refusal, Refusal::kStopped);
  bench.runtime->start();
  ASSERT_TRUE(bench.wait_for(SupervisorState::kStandby, 5s));
  const RequestResult engaged = bench.runtime->engage();
  EXPECT_TRUE(engaged.accepted);
  EXPECT_EQ(engaged.state, SupervisorState::kEngaged);
  EXPECT_EQ(bench.runtime->engage().refusal, Refusal::kAlreadyEngaged);
  const RequestResult mode = bench.runtime->request_mode(Mode::kDistributed);
  EXPECT_TRUE(mode.accepted);
  EXPECT_EQ(mode.mode, Mode::kDistributed);
  EXPECT_EQ(bench.runtime->mode(), Mode::kDistributed);
  const RequestResult off = bench.runtime->disengage();
  EXPECT_TRUE(off.accepted);
  EXPECT_EQ(off.state, SupervisorState::kStandby);
  EXPECT_EQ(bench.runtime->disengage().refusal, Refusal::kNotEngaged);

  // The events tell the story in order.
  std::vector<RuntimeEvent> events;
  RuntimeEvent e;
  while (bench.runtime->pop_event(e)) events.push_back(e);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.front().kind, EventKind::kStarted);
  bool mode_event = false, refused = false;
  for (const RuntimeEvent& ev : events) {
    mode_event |= ev.kind == EventKind::kModeChanged && ev.to_mode == Mode::kDistributed;
    refused |= ev.kind == EventKind::kRequestRefused && ev.refusal == Refusal::kAlreadyEngaged;
  }
  EXPECT_TRUE(mode_event);
  EXPECT_TRUE(refused);
  bench.runtime->stop();
  EXPECT_EQ(bench.runtime->engage().refusal, Refusal::kStopped);
}

TEST(Runtime, PathRequestsAreRefusedWhileEngagedAndApplyOtherwise) {
  RuntimeOptions o;
  o.engage_at_start = true;
  Bench bench(o);
  bench.runtime->start();
  ASSERT_TRUE(bench.wait_for(SupervisorState::kEngaged, 5s));
  const std::shared_ptr<const control::Path> initial = bench.runtime->active_path();
  ASSERT_TRUE(initial);
  auto line = std::make_shared<const control::Path>(
      control::PathBuilder(control::Pose2{0.0, 0.0, 0.0}).line(200.0).build(false));
  const RequestResult refused = bench.runtime->request_path(line);
  EXPECT_EQ(refused.refusal, Refusal::kEngaged);
  EXPECT_EQ(bench.runtime->active_path(), initial);
  ASSERT_TRUE(bench.runtime->disengage().accepted);
  const RequestResult accepted = bench.runtime->request_path(line);
  EXPECT_TRUE(accepted.accepted) << to_string(accepted.refusal);
  EXPECT_EQ(bench.runtime->active_path(), line);
  EXPECT_THROW((void)bench.runtime->request_path(nullptr), std::invalid_argument);
}

TEST(Runtime, ALaggingTelemetryConsumerLosesRecordsNotSamples) {
  RuntimeOptions o = manual_options();
  o.loop.telemetry_capacity = 16;
  Bench bench(o);
  bench.runtime->start();
  std::this_thread::sleep_for(3500ms);  // nobody consumes: ~35 samples into 16 slots
  bench.runtime->stop();
  const RuntimeCounters c = bench.runtime->counters();
  std::uint64_t queued = 0;
  SampleTelemetry t;
  while (bench.runtime->pop_telemetry(t)) ++queued;
  EXPECT_GE(c.samples, 25u);
  EXPECT_GT(c.telemetry_dropped, 0u);
  EXPECT_GE(queued, 16u);
  EXPECT_EQ(c.samples, c.telemetry_dropped + queued)
      << "every sample is either queued or counted as dropped";
  EXPECT_EQ(c.overruns, 0u) << "the full queue never delayed the loop by a period";
}

/// Solvers that block for `stall` once `armed` is set: a stalled loop for the watchdog.
class StallingSolver final : public control::OcpSolver {
 public:
  StallingSolver(std::unique_ptr<control::OcpSolver> inner, std::atomic<bool>* armed)
      : inner_(std::move(inner)), armed_(armed) {}
  control::SolveResult solve(const control::OcpData& d, control::OcpSolution& s) noexcept override {
    return inner_->solve(d, s);
  }
  control::SolveResult prepare(const control::OcpData& d,
                               const control::OcpSolution& s) noexcept override {
    if (armed_->exchange(false)) std::this_thread::sleep_for(600ms);
    return inner_->prepare(d, s);
  }
  control::SolveResult feedback(const control::OcpData& d,
                                control::OcpSolution& s) noexcept override {
    return inner_->feedback(d, s);
  }
  std::string_view name() const noexcept override { return "stalling"; }
  bool splits_phases() const noexcept override { return inner_->splits_phases(); }
  bool concurrent() const noexcept override { return inner_->concurrent(); }

 private:
  std::unique_ptr<control::OcpSolver> inner_;
  std::atomic<bool>* armed_;
};

TEST(Runtime, WatchdogSendsTheSafeStateWhenTheLoopStallsAndTheSupervisorLatchesIt) {
  std::atomic<bool> armed{false};
  LoopHooks hooks;
  hooks.wrap_solvers = [&armed](control::SolverFactory real) -> control::SolverFactory {
    return
        [real, &armed](const control::OcpDefinition& def) -> std::unique_ptr<control::OcpSolver> {
          return std::make_unique<StallingSolver>(real(def), &armed);
        };
  };
  RuntimeOptions o;
  o.engage_at_start = true;
  Bench bench(o, hooks);
  bench.runtime->start();
  ASSERT_TRUE(bench.wait_for(SupervisorState::kEngaged, 5s));
  std::this_thread::sleep_for(500ms);
  ASSERT_EQ(bench.vehicle->vehicle.steering().tractor_mode, vehicle::TractorSteerMode::kGuided);
  armed.store(true);  // the next sample blocks for 600 ms
  const auto deadline = std::chrono::steady_clock::now() + 3s;
  while (bench.runtime->counters().watchdog_trips == 0 &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(bench.runtime->counters().watchdog_trips, 1u);
  ASSERT_TRUE(bench.wait_for(SupervisorState::kSafeState, 3s));
  SampleTelemetry t, last;
  while (bench.runtime->pop_telemetry(t)) last = t;
  EXPECT_NE(last.trip_faults & fault::kWatchdog, 0u) << last.trip_faults;
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(bench.vehicle->vehicle.steering().tractor_mode, vehicle::TractorSteerMode::kHold);
  EXPECT_TRUE(bench.runtime->engage().accepted) << "explicit re-engage once healthy";
}

TEST(Runtime, BusOffErrorFrameTripsTheSafeState) {
  RuntimeOptions o;
  o.engage_at_start = true;
  Bench bench(o);
  bench.runtime->start();
  ASSERT_TRUE(bench.wait_for(SupervisorState::kEngaged, 5s));
  // The CAN controller reports bus-off (as SocketCAN does with an error frame).
  ASSERT_TRUE(bench.vehicle->transport->inject_error_frame(vio::can_err::kBusOff, {}).ok());
  ASSERT_TRUE(bench.wait_for(SupervisorState::kSafeState, 2s));
  SampleTelemetry t, last;
  while (bench.runtime->pop_telemetry(t)) last = t;
  EXPECT_NE(last.trip_faults & fault::kBusOff, 0u);
}

TEST(Runtime, VanishedVehicleLeadsToTheSafeState) {
  RuntimeOptions o;
  o.engage_at_start = true;
  Bench bench(o);
  bench.runtime->start();
  ASSERT_TRUE(bench.wait_for(SupervisorState::kEngaged, 5s));
  bench.vehicle->halt();
  bench.vehicle->transport->close();
  ASSERT_TRUE(bench.wait_for(SupervisorState::kSafeState, 2s));
  EXPECT_EQ(bench.runtime->engage().refusal, Refusal::kFaultActive);
}

TEST(Runtime, RealtimePriorityIsAppliedOrRefusedWithTheReason) {
  RuntimeOptions o = manual_options();
  o.loop.realtime_priority = 30;
  Bench bench(o);
  EXPECT_EQ(bench.runtime->scheduling(), "normal");
  bench.runtime->start();
  // Root (as on CI and on a vehicle with CAP_SYS_NICE) gets SCHED_FIFO; others get the reason.
  if (::geteuid() == 0) {
    EXPECT_EQ(bench.runtime->scheduling(), "SCHED_FIFO 30 (watchdog 31)");
  } else {
    EXPECT_EQ(bench.runtime->scheduling().rfind("normal: SCHED_FIFO 30 refused", 0), 0u)
        << bench.runtime->scheduling();
  }
  EXPECT_TRUE(bench.wait_for(SupervisorState::kStandby, 5s)) << "the loop runs either way";
  o.loop.realtime_priority = 99;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

TEST(Runtime, LossyDuplicatingReorderingLinkKeepsTrackingAndCountsTheRejections) {
  vio::FaultConfig faults;
  faults.seed = 3;
  faults.receive.drop_probability = 0.10;
  faults.receive.duplicate_probability = 0.05;
  faults.receive.reorder_probability = 0.05;
  faults.send.drop_probability = 0.10;
  RuntimeOptions o;
  o.engage_at_start = true;
  Bench bench(o, {}, &faults);
  bench.runtime->start();
  ASSERT_TRUE(bench.wait_for(SupervisorState::kEngaged, 8s));
  // 15 s of driving through the faulty link, re-engaging (as an operator would) after a genuine
  // 300 ms gap (three lost fixes in a row, which random 10 % loss produces now and then).
  std::uint64_t samples = 0, engaged = 0, re_engaged = 0;
  bool seen_engaged = false;
  SampleTelemetry t, last;
  const auto end = std::chrono::steady_clock::now() + 15s;
  while (std::chrono::steady_clock::now() < end) {
    while (bench.runtime->pop_telemetry(t)) {
      // Count from the first engaged sample on: the queue also holds the warm-up samples.
      if (t.state == SupervisorState::kEngaged) seen_engaged = true;
      if (!seen_engaged) continue;
      ++samples;
      if (t.state == SupervisorState::kEngaged) ++engaged;
      if (t.state == SupervisorState::kSafeState) {
        EXPECT_EQ(t.trip_faults & ~fault::kAgeFaults, 0u) << "only genuine gaps may trip";
        if (bench.runtime->engage().accepted) ++re_engaged;
      }
      last = t;
    }
    std::this_thread::sleep_for(20ms);
  }
  const vio::FaultStats f = bench.injector_->fault_stats();
  std::printf(
      "faulty link: %llu samples, %llu engaged, %llu re-engagements; injected %llu drops, "
      "%llu duplicates, %llu reorders; rejected %llu repeated, %llu stale\n",
      static_cast<unsigned long long>(samples), static_cast<unsigned long long>(engaged),
      static_cast<unsigned long long>(re_engaged),
      static_cast<unsigned long long>(f.receive.dropped),
      static_cast<unsigned long long>(f.receive.duplicated),
      static_cast<unsigned long long>(f.receive.reordered),
      static_cast<unsigned long long>(last.link.e2e_repeated),
      static_cast<unsigned long long>(last.link.e2e_stale));
  EXPECT_GE(samples, 120u);
  EXPECT_GE(engaged, samples * 9 / 10);
  EXPECT_GT(f.receive.duplicated, 0u);
  EXPECT_GT(f.receive.reordered, 0u);
  // Duplicated protected frames are rejected as repeated (GNSS and machine info have no
  // counter: a duplicate there repeats the same value). The injector swaps a frame with the
  // next one, which on this bus belongs to another stream, so nothing arrives stale here; a
  // stale frame of the same stream is ControlLoop.DuplicatedReorderedAndCorruptedFrames...
  EXPECT_GT(last.link.e2e_repeated, 0u);
  EXPECT_EQ(last.link.e2e_checksum, 0u);
  EXPECT_GT(last.link.e2e_lost, 0u);
  EXPECT_LT(last.tractor_error_m, 0.3) << "still on the path";
}

}  // namespace
}  // namespace hitch::runtime

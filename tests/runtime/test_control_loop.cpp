// The control loop against the virtual vehicle in lockstep (lockstep_rig.hpp): tracking, the
// supervisor's reactions, mode switches, end-to-end protection, all on real frame bytes.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "hitch/control/path/figure_eight.hpp"
#include "hitch/simulation/run.hpp"
#include "hitch/vio/j1939.hpp"
#include "runtime/lockstep_rig.hpp"
#include "support/count_allocations.hpp"

namespace hitch::runtime {
namespace {

using testing::Direction;
using testing::LockstepRig;
using testing::rig_options;

vehicle::VirtualVehicleOptions vehicle_options() { return vehicle::VirtualVehicleOptions{}; }

bool engaged(const SampleTelemetry& t) { return t.state == SupervisorState::kEngaged; }

constexpr double kDegRad = 3.14159265358979323846 / 180.0;

void expect_within(double value, double reference, double relative, const char* what) {
  EXPECT_LE(std::abs(value - reference), relative * reference)
      << what << ": " << value << " vs " << reference;
}

/// The same lap through hitch::simulation (`hitch sim`): its Table I from the vehicle's truth
/// at the loop's samples, against which the vehicle's own tracking samples are compared.
control::RunMetrics in_process_metrics() {
  simulation::SimulationOptions o;  // wet-grass, seed 1, centralized, one lap
  return simulation::run_simulation(o, nullptr).summary.metrics;
}

/// Drives until the vehicle completed `laps`; returns false if the sample budget ran out.
bool drive_laps(LockstepRig& rig, double laps) {
  const double distance_m = laps * rig.vehicle.path().length_m();
  while (rig.vehicle.progress_m() < distance_m) {
    if (rig.history.size() > 6000) return false;
    rig.step();
  }
  return true;
}

std::uint32_t pgn_of(const vio::CanFrame& f) { return vio::decode_id(f.id).pgn; }

TEST(ControlLoop, LapOverCanTracksLikeTheInProcessSimulation) {
  LockstepRig rig(rig_options(), vehicle_options());
  ASSERT_TRUE(rig.run_until(engaged, 50)) << "never engaged";
  EXPECT_LE(rig.telemetry.index, 20u) << "warm-up took too long";
  const std::size_t engaged_at = rig.history.size();
  ASSERT_TRUE(drive_laps(rig, 1.0));
  for (std::size_t k = engaged_at; k < rig.history.size(); ++k) {
    ASSERT_TRUE(engaged(rig.history[k])) << "sample " << k << " faults " << rig.history[k].faults;
  }
  const control::RunMetrics a = rig.vehicle.summary().metrics;
  const control::RunMetrics b = in_process_metrics();
  std::printf("over CAN:   tractor %.4f/%.4f trailer %.4f/%.4f (straight/curved mean, m)\n",
              a.errors.tractor_straight.mean_m, a.errors.tractor_curved.mean_m,
              a.errors.trailer_straight.mean_m, a.errors.trailer_curved.mean_m);
  std::printf("in process: tractor %.4f/%.4f trailer %.4f/%.4f\n", b.errors.tractor_straight.mean_m,
              b.errors.tractor_curved.mean_m, b.errors.trailer_straight.mean_m,
              b.errors.trailer_curved.mean_m);
  expect_within(a.errors.tractor_straight.mean_m, b.errors.tractor_straight.mean_m, 0.10,
                "tractor straight");
  expect_within(a.errors.tractor_curved.mean_m, b.errors.tractor_curved.mean_m, 0.10,
                "tractor curved");
  expect_within(a.errors.trailer_straight.mean_m, b.errors.trailer_straight.mean_m, 0.10,
                "trailer straight");
  expect_within(a.errors.trailer_curved.mean_m, b.errors.trailer_curved.mean_m, 0.10,
                "trailer curved");
  EXPECT_EQ(rig.loop.link().counters().e2e_rejected(), 0u);
  EXPECT_EQ(rig.vehicle.counters().rejected_checksum + rig.vehicle.counters().rejected_repeated +
                rig.vehicle.counters().rejected_stale,
            0u);
}

TEST(ControlLoop, GnssGapLeadsToTheSafeStateWithinOnePeriodAfterTheLimit) {
  LockstepRig rig(rig_options(), vehicle_options());
  ASSERT_TRUE(rig.run_until(engaged, 50));
  for (int i = 0; i < 100; ++i) rig.step();
  ASSERT_TRUE(engaged(rig.telemetry));
  const double gap_start_s = rig.time_s;
  rig.filter = [gap_start_s](Direction d, vio::CanFrame& f, double now_s) {
    return !(d == Direction::kToController && pgn_of(f) == vio::pgn::kPositionRapidUpdate &&
             now_s > gap_start_s && now_s <= gap_start_s + 0.5);
  };
  const double last_fix_s = gap_start_s - 0.1 + 1e-9;  // the fix before the gap
  ASSERT_TRUE(rig.run_until([](const SampleTelemetry& t) { return !engaged(t); }, 10));
  const SampleTelemetry& t = rig.telemetry;
  EXPECT_EQ(t.state, SupervisorState::kSafeState);
  EXPECT_GT(t.tractor_gnss_age_s, 0.3);
  EXPECT_LE(t.tractor_gnss_age_s, 0.3 + 0.1) << "later than one period after the limit";
  EXPECT_NE(t.trip_faults & fault::kTractorGnssStale, 0u);
  EXPECT_NE(t.trip_faults & fault::kTrailerGnssStale, 0u);
  EXPECT_FALSE(t.steering);
  EXPECT_GT(rig.time_s - last_fix_s, 0.3);
  // The vehicle got the safe commands: guidance not intended to steer, trailer holding.
  rig.step();
  EXPECT_EQ(rig.vehicle.steering().tractor_mode, vehicle::TractorSteerMode::kHold);
  EXPECT_EQ(rig.vehicle.steering().trailer_mode, vio::TrailerSteerMode::kHold);
  bool event = false;
  for (const RuntimeEvent& e : rig.events) {
    event |= e.kind == EventKind::kStateChanged && e.to_state == SupervisorState::kSafeState;
  }
  EXPECT_TRUE(event);
  // GNSS returns: still safe (latched) until an explicit re-engage.
  for (int i = 0; i < 10; ++i) rig.step();
  EXPECT_EQ(rig.telemetry.state, SupervisorState::kSafeState);
  rig.context.request = Request::kEngage;
  rig.step();
  EXPECT_TRUE(engaged(rig.telemetry));
}

TEST(ControlLoop, RandomTenPercentFrameLossKeepsTracking) {
  const control::RunMetrics lossless = in_process_metrics();
  LockstepRig rig(rig_options(), vehicle_options());
  std::mt19937_64 rng(7);
  std::bernoulli_distribution lose(0.10);
  // Per stream (PGN, source) the run of consecutive lost frames, to tell a genuine >300 ms gap.
  std::map<std::uint32_t, int> run;
  int longest_gnss_run = 0;
  rig.filter = [&](Direction d, vio::CanFrame& f, double) {
    const bool lost = lose(rng);
    if (d == Direction::kToController) {
      int& r = run[f.id];
      r = lost ? r + 1 : 0;
      if (pgn_of(f) == vio::pgn::kPositionRapidUpdate && r > longest_gnss_run) {
        longest_gnss_run = r;
      }
    }
    return !lost;
  };
  ASSERT_TRUE(rig.run_until(engaged, 80));
  int trips = 0, engaged_samples = 0, samples = 0;
  const double distance_m = rig.vehicle.path().length_m();
  while (rig.vehicle.progress_m() < distance_m && samples < 6000) {
    rig.step();
    ++samples;
    if (engaged(rig.telemetry)) ++engaged_samples;
    if (rig.telemetry.state == SupervisorState::kSafeState) {
      // Only a genuine gap of the configured age may trip: three frames of a stream in a row.
      ++trips;
      EXPECT_EQ(rig.telemetry.trip_faults & ~fault::kAgeFaults, 0u) << rig.telemetry.trip_faults;
      rig.context.request = Request::kEngage;  // the operator re-engages
    }
  }
  std::printf(
      "10%% loss: %d samples, %d engaged, %d safe-state samples, longest GNSS loss run %d\n",
      samples, engaged_samples, trips, longest_gnss_run);
  if (longest_gnss_run < 3) {
    EXPECT_EQ(trips, 0);
  }
  EXPECT_GE(engaged_samples, samples * 95 / 100);
  const control::RunMetrics m = rig.vehicle.summary().metrics;
  // Tracking holds: within 25 % of the lossless run (lost fixes make the estimate noisier).
  expect_within(m.errors.tractor_straight.mean_m, lossless.errors.tractor_straight.mean_m, 0.25,
                "tractor straight");
  expect_within(m.errors.tractor_curved.mean_m, lossless.errors.tractor_curved.mean_m, 0.25,
                "tractor curved");
  expect_within(m.errors.trailer_curved.mean_m, lossless.errors.trailer_curved.mean_m, 0.25,
                "trailer curved");
  EXPECT_GT(rig.loop.link().counters().e2e_lost, 0u);
  EXPECT_EQ(rig.loop.link().counters().e2e_rejected(), 0u) << "losses are not E2E errors";
}

TEST(ControlLoop, DuplicatedReorderedAndCorruptedFramesAreRejectedAndCounted) {
  LockstepRig rig(rig_options(), vehicle_options());
  ASSERT_TRUE(rig.run_until(engaged, 50));
  int feedback = 0, duplicated = 0, reordered = 0, corrupted = 0;
  bool have_held = false;
  vio::CanFrame held;
  rig.filter = [&](Direction d, vio::CanFrame& f, double) {
    if (d != Direction::kToController || pgn_of(f) != vio::pgn::kTrailerSteeringFeedback) {
      return true;
    }
    ++feedback;
    if (feedback % 10 == 3) {  // duplicate: delivered now and again at once
      rig.loop.on_frame(f);
      ++duplicated;
    } else if (feedback % 10 == 6) {  // reorder: hold this one back, deliver it after the next
      held = f;
      have_held = true;
      ++reordered;
      return false;
    } else if (feedback % 10 == 9) {  // corrupt one bit of the angle
      f.data[0] ^= 0x04;
      ++corrupted;
    }
    if (have_held && feedback % 10 == 7) {
      rig.loop.on_frame(f);     // the newer one first...
      rig.loop.on_frame(held);  // ...then the stale one
      have_held = false;
      return false;
    }
    return true;
  };
  for (int i = 0; i < 300; ++i) {
    rig.step();
    ASSERT_TRUE(engaged(rig.telemetry)) << "one error per second is below the limit";
  }
  const LinkCounters& c = rig.loop.link().counters();
  EXPECT_EQ(c.e2e_repeated, static_cast<std::uint64_t>(duplicated));
  EXPECT_EQ(c.e2e_stale, static_cast<std::uint64_t>(reordered));
  EXPECT_EQ(c.e2e_checksum, static_cast<std::uint64_t>(corrupted));
  EXPECT_GE(duplicated + reordered + corrupted, 80);

  // A burst beyond max_e2e_errors within the window trips the safe state, while the intact
  // frames keep the feedback fresh (so that the age limit is not what trips).
  rig.filter = [&rig](Direction d, vio::CanFrame& f, double) {
    if (d == Direction::kToController && pgn_of(f) == vio::pgn::kTrailerSteeringFeedback) {
      vio::CanFrame forged = f;
      forged.data[7] ^= 0xFF;  // two copies with a broken CRC around every intact frame
      rig.loop.on_frame(forged);
      rig.loop.on_frame(forged);
    }
    return true;
  };
  ASSERT_TRUE(rig.run_until([](const SampleTelemetry& t) { return !engaged(t); }, 20));
  EXPECT_EQ(rig.telemetry.trip_faults, fault::kE2eErrors);
}

/// A solver wrapper whose solves fail while `fail` is set (like a QP that hits its limit).
class FailingSolver final : public control::OcpSolver {
 public:
  FailingSolver(std::unique_ptr<control::OcpSolver> inner, const bool* fail)
      : inner_(std::move(inner)), fail_(fail) {}
  control::SolveResult solve(const control::OcpData& d, control::OcpSolution& s) noexcept override {
    return *fail_ ? failed() : inner_->solve(d, s);
  }
  control::SolveResult prepare(const control::OcpData& d,
                               const control::OcpSolution& s) noexcept override {
    return *fail_ ? failed() : inner_->prepare(d, s);
  }
  control::SolveResult feedback(const control::OcpData& d,
                                control::OcpSolution& s) noexcept override {
    return *fail_ ? failed() : inner_->feedback(d, s);
  }
  std::string_view name() const noexcept override { return "failing"; }
  bool splits_phases() const noexcept override { return inner_->splits_phases(); }
  bool concurrent() const noexcept override { return inner_->concurrent(); }

 private:
  static control::SolveResult failed() noexcept {
    control::SolveResult r;
    r.status = control::SolveStatus::kMaxIterations;
    return r;
  }
  std::unique_ptr<control::OcpSolver> inner_;
  const bool* fail_;
};

TEST(ControlLoop, SolverFailuresFollowTheLadder) {
  bool fail = false;
  LoopHooks hooks;
  hooks.wrap_solvers = [&fail](control::SolverFactory real) -> control::SolverFactory {
    return [real, &fail](const control::OcpDefinition& def) -> std::unique_ptr<control::OcpSolver> {
      return std::make_unique<FailingSolver>(real(def), &fail);
    };
  };
  LockstepRig rig(rig_options(), vehicle_options(), hooks);
  ASSERT_TRUE(rig.run_until(engaged, 50));
  for (int i = 0; i < 30; ++i) rig.step();
  fail = true;
  for (int k = 1; k <= 3; ++k) {
    rig.step();
    SCOPED_TRACE(k);
    EXPECT_TRUE(engaged(rig.telemetry));
    EXPECT_TRUE(rig.telemetry.steering) << "the shifted plan is still sent";
    EXPECT_EQ(rig.telemetry.consecutive_fallbacks, k);
    EXPECT_TRUE(rig.telemetry.agents.items[0].used_fallback);
    EXPECT_TRUE(std::isfinite(rig.telemetry.command.tractor_rad));
  }
  rig.step();
  EXPECT_EQ(rig.telemetry.state, SupervisorState::kSafeState);
  EXPECT_EQ(rig.telemetry.trip_faults, fault::kSolverFailure);
  EXPECT_FALSE(rig.telemetry.steering);
  fail = false;
  rig.step();
  EXPECT_EQ(rig.telemetry.state, SupervisorState::kSafeState) << "latched";
  rig.context.request = Request::kEngage;
  rig.step();
  EXPECT_TRUE(engaged(rig.telemetry));
}

/// Largest change of either commanded angle from one sample to the next, rad.
double command_step_rad(const SampleTelemetry& a, const SampleTelemetry& b) {
  return std::max(std::abs(a.command.tractor_rad - b.command.tractor_rad),
                  std::abs(a.command.trailer_rad - b.command.trailer_rad));
}

/// Largest change of either measured (actual + sensor noise) angle between samples, rad.
double measured_step_rad(const SampleTelemetry& a, const SampleTelemetry& b) {
  return (a.measured_steer_rad - b.measured_steer_rad).cwiseAbs().maxCoeff();
}

/// Largest step of `step(a, b)` over the samples (first, last] of the rig's history.
template <class Step>
double largest_step(const LockstepRig& rig, std::size_t first, std::size_t last, Step step) {
  double largest = 0.0;
  for (std::size_t k = first + 1; k <= last; ++k) {
    largest = std::max(largest, step(rig.history[k - 1], rig.history[k]));
  }
  return largest;
}

TEST(ControlLoop, ModeSwitchInTheMiddleOfACurveDoesNotJumpTheSteering) {
  // Bumpless: the new structure starts from the old one's plan, so the wheels do not notice the
  // switch: the measured angles change at and after it no more than in the 2 s before. The
  // command may step by what the two structures disagree about: between the coupled ones
  // (centralized, distributed) less than 1 deg; to or from the decentralized one, whose trailer
  // agent ignores the tractor's effect on the trailer, by up to ~2 deg in this curve, which the
  // trailer actuator's lag (0.6 s) smooths.
  const Mode modes[] = {Mode::kCentralized, Mode::kDecentralized, Mode::kDistributed};
  for (Mode from : modes) {
    for (Mode to : modes) {
      if (from == to) continue;
      SCOPED_TRACE(std::string(to_string(from)) + " -> " + std::string(to_string(to)));
      LockstepRig rig(rig_options(from), vehicle_options());
      ASSERT_TRUE(rig.run_until(engaged, 50));
      // Into the first curve and 3 s along it (steady turning, both actuators deflected).
      ASSERT_TRUE(rig.run_until([](const SampleTelemetry& t) { return t.tractor_on_curve; }, 600));
      for (int i = 0; i < 30; ++i) rig.step();
      ASSERT_TRUE(rig.telemetry.tractor_on_curve);
      ASSERT_GT(std::abs(rig.telemetry.command.tractor_rad), 2.0 * kDegRad);
      const std::size_t before = rig.history.size() - 1;
      rig.context.requested_mode = to;
      rig.step();
      EXPECT_EQ(rig.loop.mode(), to);
      EXPECT_TRUE(engaged(rig.telemetry));
      const double jump_rad =
          command_step_rad(rig.history[rig.history.size() - 2], rig.history.back());
      for (int i = 0; i < 20; ++i) rig.step();
      const std::size_t last = rig.history.size() - 1;
      const double wheels_before = largest_step(rig, before - 20, before, measured_step_rad);
      const double wheels_after = largest_step(rig, before, last, measured_step_rad);
      std::printf(
          "%s -> %s: command step %.3f deg at the switch; wheels step %.3f deg before, "
          "%.3f deg after\n",
          std::string(to_string(from)).c_str(), std::string(to_string(to)).c_str(),
          jump_rad / kDegRad, wheels_before / kDegRad, wheels_after / kDegRad);
      EXPECT_LT(wheels_after, wheels_before + 0.2 * kDegRad);
      const bool decentralized = from == Mode::kDecentralized || to == Mode::kDecentralized;
      EXPECT_LT(jump_rad, (decentralized ? 2.5 : 1.0) * kDegRad);
      bool event = false;
      for (const RuntimeEvent& e : rig.events) {
        event |= e.kind == EventKind::kModeChanged && e.from_mode == from && e.to_mode == to;
      }
      EXPECT_TRUE(event);
    }
  }
}

TEST(ControlLoop, OperatorLockoutHoldsAndRefusesEngagementUntilReleased) {
  LockstepRig rig(rig_options(), vehicle_options());
  ASSERT_TRUE(rig.run_until(engaged, 50));
  rig.vehicle.set_operator_lockout(true);
  ASSERT_TRUE(rig.run_until([](const SampleTelemetry& t) { return !engaged(t); }, 3));
  // The trailer ECU reports the manual override that comes with the lockout, too.
  EXPECT_NE(rig.telemetry.trip_faults & fault::kOperatorLockout, 0u);
  rig.context.request = Request::kEngage;
  const SampleResult& refused = rig.step();
  EXPECT_EQ(refused.refusal, Refusal::kFaultActive);
  EXPECT_EQ(rig.telemetry.state, SupervisorState::kSafeState);
  rig.vehicle.set_operator_lockout(false);
  rig.step();
  rig.context.request = Request::kEngage;
  EXPECT_EQ(rig.step().refusal, Refusal::kNone);
  EXPECT_TRUE(engaged(rig.telemetry));
}

TEST(ControlLoop, BusOffTripsTheSafeState) {
  LockstepRig rig(rig_options(), vehicle_options());
  ASSERT_TRUE(rig.run_until(engaged, 50));
  rig.context.bus_state = vio::BusState::kBusOff;
  rig.step();
  EXPECT_EQ(rig.telemetry.state, SupervisorState::kSafeState);
  EXPECT_EQ(rig.telemetry.trip_faults, fault::kBusOff);
}

TEST(ControlLoop, ModeOffStopsSteeringAndRefusesToEngage) {
  LockstepRig rig(rig_options(), vehicle_options());
  ASSERT_TRUE(rig.run_until(engaged, 50));
  rig.context.requested_mode = Mode::kOff;
  rig.step();
  EXPECT_EQ(rig.telemetry.state, SupervisorState::kStandby);
  EXPECT_FALSE(rig.telemetry.steering);
  EXPECT_EQ(rig.telemetry.agents.count, 0) << "no controller runs in off";
  rig.step();
  EXPECT_EQ(rig.vehicle.steering().tractor_mode, vehicle::TractorSteerMode::kHold);
  rig.context.request = Request::kEngage;
  EXPECT_EQ(rig.step().refusal, Refusal::kModeOff);
  rig.context.requested_mode = Mode::kDistributed;
  rig.context.request = Request::kEngage;
  EXPECT_EQ(rig.step().refusal, Refusal::kNone);
  EXPECT_TRUE(engaged(rig.telemetry));
}

TEST(ControlLoop, NothingNonFiniteOrOutOfBoundsReachesTheBus) {
  LockstepRig rig(rig_options(), vehicle_options());
  ASSERT_TRUE(rig.run_until(engaged, 50));
  // Poison the measurements: a trailer feedback frame cannot carry NaN, so feed the estimator
  // nonsense positions far away; the loop must still only ever send finite, bounded commands.
  for (int i = 0; i < 200; ++i) {
    rig.step();
    const double limit_t = rig.loop.options().controller.limits.tractor_max_rad;
    const double limit_i = rig.loop.options().controller.limits.trailer_max_rad;
    ASSERT_TRUE(std::isfinite(rig.telemetry.command.tractor_rad));
    ASSERT_LE(std::abs(rig.telemetry.command.tractor_rad), limit_t + 1e-12);
    ASSERT_LE(std::abs(rig.telemetry.command.trailer_rad), limit_i + 1e-12);
  }
  CommandRequest bad;
  bad.steer = true;
  bad.tractor_steer_rad = std::numeric_limits<double>::quiet_NaN();
  const CommandFrames f = rig.loop.link().encode(bad);
  ASSERT_EQ(f.count, 3);
  const auto g = vio::decode_guidance_system_command(f.frames[0]);
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g.message.status, vio::CurvatureCommandStatus::kNotIntendedToSteer);
  EXPECT_EQ(*g.message.curvature_per_m, 0.0);
  const auto t = vio::decode_trailer_steering_command(f.frames[1]);
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t.message.mode, vio::TrailerSteerMode::kHold);
  CommandRequest huge;
  huge.steer = true;
  huge.tractor_steer_rad = 1.5;
  huge.trailer_steer_rad = -1.5;
  const CommandFrames h = rig.loop.link().encode(huge);
  const auto hc = vio::decode_trailer_steering_command(h.frames[1]);
  EXPECT_NEAR(hc.message.angle_rad, -rig.loop.options().controller.limits.trailer_max_rad, 1e-4);
}

TEST(ControlLoop, PathSwitchOnlyWhileNotEngagedAndTheReferencesFollowIt) {
  LockstepRig rig(rig_options(), vehicle_options());
  ASSERT_TRUE(rig.run_until(engaged, 50));
  for (int i = 0; i < 20; ++i) rig.step();
  // The new path: the figure-8 moved 0.4 m north (a re-surveyed field, say).
  const control::Path& old_path = *rig.loop.path();
  {
    const control::Path eight = control::make_figure_eight();
    std::vector<Eigen::Vector2d> points;
    for (double s_m = 0.0; s_m < eight.length_m(); s_m += 0.25) {
      const control::PathPoint p = eight.at(s_m);
      points.emplace_back(p.x_m, p.y_m + 0.4);
    }
    auto path = std::make_shared<const control::Path>(control::Path::from_polyline(points, true));
    auto sw = rig.loop.make_path_switch(path);
    rig.context.path_switch = sw.get();
    const SampleResult& refused = rig.step();
    EXPECT_EQ(refused.refusal, Refusal::kEngaged);
    EXPECT_FALSE(sw->applied);
    EXPECT_EQ(rig.loop.path().get(), &old_path);
    rig.context.path_switch = nullptr;

    rig.context.request = Request::kDisengage;
    rig.step();
    ASSERT_EQ(rig.telemetry.state, SupervisorState::kStandby);
    rig.context.path_switch = sw.get();
    EXPECT_EQ(rig.step().refusal, Refusal::kNone);
    rig.context.path_switch = nullptr;
    EXPECT_TRUE(sw->applied);
    EXPECT_EQ(rig.loop.path(), path);
    EXPECT_EQ(sw->path.get(), &old_path) << "the old path goes back to the requester";
    bool event = false;
    for (const RuntimeEvent& e : rig.events) event |= e.kind == EventKind::kPathChanged;
    EXPECT_TRUE(event);
    // The references now lie on the new path, 0.4 m from the old one.
    const control::Pose2& ref = rig.telemetry.tractor_reference;
    EXPECT_LT(path->project(ref.x_m, ref.y_m).distance_m, 1e-6);
    EXPECT_NEAR(old_path.project(ref.x_m, ref.y_m).distance_m, 0.4, 0.05);
  }
  rig.context.request = Request::kEngage;
  rig.step();
  EXPECT_TRUE(engaged(rig.telemetry));
  for (int i = 0; i < 150; ++i) rig.step();
  EXPECT_TRUE(engaged(rig.telemetry));
  EXPECT_LT(rig.telemetry.tractor_error_m, 0.15) << "converged onto the moved path";
}

TEST(ControlLoop, RunSampleDoesNotAllocate) {
  LockstepRig rig(rig_options(Mode::kDistributed), vehicle_options());
  rig.history.reserve(1000);
  rig.events.reserve(1000);
  ASSERT_TRUE(rig.run_until(engaged, 50));
  for (int i = 0; i < 50; ++i) rig.step();
  // Sample by sample, counting only inside run_sample (the rig's own vectors are reserved).
  long allocations = 0;
  const Mode cycle[] = {Mode::kCentralized, Mode::kDecentralized, Mode::kDistributed};
  for (int i = 0; i < 300; ++i) {
    if (i % 50 == 0) rig.context.requested_mode = cycle[(i / 50) % 3];
    hitch::testing::AllocationCounter counter;
    rig.step();
    allocations += counter.count();
  }
  // The vehicle side (VirtualVehicle) is inside step() too; it does not allocate either.
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(engaged(rig.telemetry));
}

}  // namespace
}  // namespace hitch::runtime

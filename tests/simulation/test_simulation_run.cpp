// Whole simulated runs (run_simulation): what the observer sees, Table I from the vehicle's
// truth over the engaged samples, determinism, solver failures, and how and why a run ends.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hitch/simulation/run.hpp"
#include "hitch/vio/j1939.hpp"
#include "support/invalid_argument.hpp"

namespace hitch::simulation {
namespace {

using runtime::SupervisorState;

/// What a test needs of every sample.
struct Row {
  runtime::SupervisorState state = SupervisorState::kInitialising;
  control::SteeringCommand command;
  control::SolveStatus agent0 = control::SolveStatus::kNotRun;
  VehicleTruth truth;
};

class Recorder final : public SampleObserver {
 public:
  void on_sample(const runtime::SampleTelemetry& t, const VehicleTruth& truth) override {
    rows.push_back(
        Row{t.state, t.command,
            t.agents.count > 0 ? t.agents.items[0].status : control::SolveStatus::kNotRun, truth});
  }
  std::vector<Row> rows;
};

SimulationOptions short_wet_grass(std::uint64_t seed) {
  SimulationOptions o;
  o.vehicle.seed = seed;
  o.runtime.initial_mode = runtime::Mode::kDistributed;
  o.laps = 0.15;
  return o;
}

std::uint32_t pgn_of(const vio::CanFrame& f) { return vio::decode_id(f.id).pgn; }

TEST(SimulationRun, TheObserverSeesEverySampleAndTableIIsTheTruthOfTheEngagedOnes) {
  Recorder rec;
  const SimulationResult r = run_simulation(short_wet_grass(2), nullptr, &rec);
  EXPECT_EQ(r.end, RunEnd::kLapsCompleted);
  EXPECT_GE(r.laps, 0.15);
  ASSERT_EQ(static_cast<std::int64_t>(rec.rows.size()), r.samples);
  ASSERT_TRUE(r.engaged());
  EXPECT_GT(r.engaged_at_sample, 5) << "the estimator warms up first";
  EXPECT_LT(r.engaged_at_sample, 20);
  // Before the engagement nothing steers; from it on every sample is engaged.
  double sum_m = 0.0;
  int straight = 0;
  for (std::int64_t k = 0; k < r.samples; ++k) {
    const Row& row = rec.rows[static_cast<std::size_t>(k)];
    ASSERT_EQ(row.state == SupervisorState::kEngaged, k >= r.engaged_at_sample) << k;
    if (k >= r.engaged_at_sample && !row.truth.tractor_on_curve) {
      sum_m += row.truth.tractor_error_m;
      ++straight;
    }
  }
  const control::RunMetrics& m = r.summary.metrics;
  EXPECT_EQ(m.samples, r.samples - r.engaged_at_sample);
  EXPECT_EQ(m.errors.tractor_straight.samples, straight);
  EXPECT_DOUBLE_EQ(m.errors.tractor_straight.mean_m, sum_m / straight);
  EXPECT_EQ(r.summary.estimator.samples, m.samples);
  EXPECT_EQ(r.summary.estimator.failures, 0);
  EXPECT_EQ(r.summary.controller, "distributed");
  EXPECT_EQ(r.summary.solver, "rti");
  EXPECT_EQ(r.summary.scenario, "wet-grass");
  EXPECT_EQ(r.summary.seed, 2u);
  EXPECT_EQ(r.final_state, SupervisorState::kEngaged);
  EXPECT_GT(r.frames_to_controller, 0u);
  EXPECT_NE(describe_end(r).find("laps completed"), std::string::npos) << describe_end(r);
}

TEST(SimulationRun, SameSeedGivesTheSameRunToTheLastDigit) {
  Recorder a, b, c;
  (void)run_simulation(short_wet_grass(7), nullptr, &a);
  (void)run_simulation(short_wet_grass(7), nullptr, &b);
  (void)run_simulation(short_wet_grass(8), nullptr, &c);
  ASSERT_GT(a.rows.size(), 200u);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  bool differs = a.rows.size() != c.rows.size();
  for (std::size_t k = 0; k < a.rows.size(); ++k) {
    ASSERT_EQ(a.rows[k].command.tractor_rad, b.rows[k].command.tractor_rad) << k;  // bit-identical
    ASSERT_EQ(a.rows[k].command.trailer_rad, b.rows[k].command.trailer_rad) << k;
    ASSERT_EQ(a.rows[k].truth.tractor_error_m, b.rows[k].truth.tractor_error_m) << k;
    if (k < c.rows.size())
      differs |= a.rows[k].truth.tractor_error_m != c.rows[k].truth.tractor_error_m;
  }
  EXPECT_TRUE(differs);
}

/// The real solver, except that prepare() fails on the samples `fails(k)` picks (k counts the
/// prepare() calls of this agent), as a solver whose iterations ran out.
class FailingSolver final : public control::OcpSolver {
 public:
  FailingSolver(std::unique_ptr<control::OcpSolver> inner, std::function<bool(int)> fails)
      : inner_(std::move(inner)), fails_(std::move(fails)) {}
  control::SolveResult solve(const control::OcpData& d, control::OcpSolution& s) noexcept override {
    return inner_->solve(d, s);
  }
  control::SolveResult prepare(const control::OcpData& d,
                               const control::OcpSolution& s) noexcept override {
    if (fails_(calls_++)) {
      control::SolveResult r;
      r.status = control::SolveStatus::kMaxIterations;
      return r;
    }
    return inner_->prepare(d, s);
  }
  control::SolveResult feedback(const control::OcpData& d,
                                control::OcpSolution& s) noexcept override {
    return inner_->feedback(d, s);
  }
  std::string_view name() const noexcept override { return "failing"; }
  bool splits_phases() const noexcept override { return inner_->splits_phases(); }
  bool concurrent() const noexcept override { return inner_->concurrent(); }

 private:
  std::unique_ptr<control::OcpSolver> inner_;
  std::function<bool(int)> fails_;
  int calls_ = 0;
};

runtime::LoopHooks failing_solvers(std::function<bool(int)> fails) {
  runtime::LoopHooks hooks;
  hooks.wrap_solvers = [fails](control::SolverFactory real) -> control::SolverFactory {
    return [real, fails](const control::OcpDefinition& def) -> std::unique_ptr<control::OcpSolver> {
      return std::make_unique<FailingSolver>(real(def), fails);
    };
  };
  return hooks;
}

TEST(SimulationRun, ForcedSolverFailuresAreCountedAndBeyondTheLimitTheSupervisorStops) {
  SimulationOptions o = short_wet_grass(3);
  o.runtime.initial_mode = runtime::Mode::kCentralized;
  // One sample in seven fails: the shifted plan carries the loop on (fewer than the limit of
  // three in a row).
  Recorder rec;
  const SimulationResult r =
      run_simulation(o, nullptr, &rec, nullptr, failing_solvers([](int k) { return k % 7 == 3; }));
  const control::RunMetrics& m = r.summary.metrics;
  EXPECT_EQ(r.end, RunEnd::kLapsCompleted) << describe_end(r);
  EXPECT_GT(m.solver_failures, 20);
  EXPECT_EQ(m.fallback_commands, m.solver_failures);
  EXPECT_EQ(m.bound_violations, 0);
  int max_iteration_reports = 0;
  for (const Row& row : rec.rows) {
    if (row.state != SupervisorState::kEngaged) continue;
    max_iteration_reports += row.agent0 == control::SolveStatus::kMaxIterations ? 1 : 0;
    EXPECT_TRUE(std::isfinite(row.command.tractor_rad) && std::isfinite(row.command.trailer_rad));
  }
  EXPECT_EQ(max_iteration_reports, m.solver_failures);

  // Four failing samples in a row, beyond the limit of three: the supervisor stops steering
  // and the run ends.
  const SimulationResult stopped = run_simulation(
      o, nullptr, nullptr, nullptr, failing_solvers([](int k) { return k >= 60 && k < 64; }));
  EXPECT_EQ(stopped.end, RunEnd::kDisengaged);
  EXPECT_EQ(stopped.final_state, SupervisorState::kSafeState);
  EXPECT_EQ(stopped.trip_faults, runtime::fault::kSolverFailure);
  EXPECT_NE(describe_end(stopped).find("solver_failure"), std::string::npos)
      << describe_end(stopped);
}

TEST(SimulationRun, ARunEndsWhenTheSupervisorStopsSteeringAndSaysWhy) {
  SimulationOptions o = short_wet_grass(1);
  o.laps = 1.0;
  // GNSS fails after 5 s: beyond max_gnss_age_s the supervisor goes to the safe state.
  o.filter = [](Direction d, vio::CanFrame& f, double now_s) {
    return !(d == Direction::kToController && pgn_of(f) == vio::pgn::kPositionRapidUpdate &&
             now_s > 5.0);
  };
  const SimulationResult r = run_simulation(o, nullptr);
  EXPECT_EQ(r.end, RunEnd::kDisengaged);
  EXPECT_EQ(r.final_state, SupervisorState::kSafeState);
  EXPECT_NE(r.trip_faults & runtime::fault::kTractorGnssStale, 0u) << r.trip_faults;
  EXPECT_LT(r.samples, 60);
  EXPECT_EQ(r.summary.metrics.samples, r.samples - 1 - r.engaged_at_sample);
  bool to_safe_state = false;
  for (const runtime::RuntimeEvent& e : r.events) {
    to_safe_state |= e.kind == runtime::EventKind::kStateChanged &&
                     e.from_state == SupervisorState::kEngaged &&
                     e.to_state == SupervisorState::kSafeState &&
                     static_cast<std::int64_t>(e.sample_index) == r.samples - 1;
  }
  EXPECT_TRUE(to_safe_state);
  const std::string why = describe_end(r);
  for (const char* word : {"engaged -> safe_state", "tractor_gnss_stale", "state_changed"}) {
    EXPECT_NE(why.find(word), std::string::npos) << word << ": " << why;
  }
}

TEST(SimulationRun, AtTheCapARunEndsWhetherOrNotItEngaged) {
  SimulationOptions o = short_wet_grass(1);
  o.max_samples = 100;
  const SimulationResult engaged = run_simulation(o, nullptr);
  EXPECT_EQ(engaged.end, RunEnd::kSampleCap);
  EXPECT_EQ(engaged.samples, 100);
  EXPECT_EQ(engaged.summary.metrics.samples, 100 - engaged.engaged_at_sample);

  o.filter = [](Direction d, vio::CanFrame& f, double) {
    return !(d == Direction::kToController && pgn_of(f) == vio::pgn::kPositionRapidUpdate);
  };
  const SimulationResult never = run_simulation(o, nullptr);
  EXPECT_EQ(never.end, RunEnd::kSampleCap);
  EXPECT_FALSE(never.engaged());
  EXPECT_EQ(never.summary.metrics.samples, 0);
  EXPECT_EQ(never.final_state, SupervisorState::kInitialising);
  EXPECT_NE(describe_end(never).find("before guidance engaged"), std::string::npos)
      << describe_end(never);
}

TEST(SimulationRun, TheAutomaticCapCoversTheDistanceAtHalfSpeed) {
  SimulationOptions o;
  const double lap_m = 160.1;  // the figure-8
  EXPECT_NEAR(static_cast<double>(sample_cap(o)), 2.5 * lap_m / 0.1 + 100, 2.0);
  o.laps = 2.0;
  EXPECT_NEAR(static_cast<double>(sample_cap(o)), 2.0 * 2.5 * lap_m / 0.1 + 100, 2.0);
  // An open path: from the start to its end.
  o.path = std::make_shared<const control::Path>(
      control::PathBuilder(control::Pose2{0.0, 0.0, 0.0}).line(40.0).build(false));
  o.vehicle.start_s_m = 5.0;
  EXPECT_EQ(sample_cap(o), 2.5 * 35.0 / 0.1 + 100);
  o.max_samples = 7;
  EXPECT_EQ(sample_cap(o), 7);
}

TEST(SimulationRun, AnOpenPathIsFollowedFromItsStartToItsEnd) {
  SimulationOptions o;
  o.path = std::make_shared<const control::Path>(control::PathBuilder(control::Pose2{0.0, 0.0, 0.3})
                                                     .line(15.0)
                                                     .arc(8.0, control::kPi / 2.0)
                                                     .line(20.0)
                                                     .build(false));
  o.vehicle.start_s_m = 3.0;
  const SimulationResult r = run_simulation(o, nullptr);
  // At the end guidance hands the steering back: standby, no fault, the path_complete event.
  EXPECT_EQ(r.end, RunEnd::kPathComplete) << describe_end(r);
  EXPECT_EQ(r.final_state, SupervisorState::kStandby);
  EXPECT_EQ(r.trip_faults, 0u);
  ASSERT_TRUE(r.engaged());
  EXPECT_NEAR(r.progress_m, o.path->length_m() - 3.0, 0.5);
  const control::TrackingErrors& e = r.summary.metrics.errors;
  EXPECT_GT(e.tractor_curved.samples, 80);
  EXPECT_LT(e.tractor_straight.mean_m, 0.1);
  EXPECT_LT(e.tractor_curved.mean_m, 0.15);
  EXPECT_LT(e.trailer_straight.mean_m, 0.15);
  for (const control::ErrorStats* s : {&e.tractor_straight, &e.tractor_curved}) {
    EXPECT_LT(s->max_m, 0.4);
  }
}

TEST(SimulationRun, BadOptionsAreRejectedNamingTheField) {
  const auto message = [](const SimulationOptions& o) {
    return testing::invalid_argument_message([&] { (void)run_simulation(o, nullptr); });
  };
  SimulationOptions o;
  o.runtime.initial_mode = runtime::Mode::kOff;
  EXPECT_NE(message(o).find("initial_mode"), std::string::npos) << message(o);
  o = SimulationOptions{};
  o.laps = std::nan("");
  EXPECT_NE(message(o).find("simulation.laps"), std::string::npos);
  o = SimulationOptions{};
  o.vehicle.scenario.gnss_sigma_m = -1.0;
  EXPECT_NE(message(o).find("gnss_sigma_m"), std::string::npos);
  o = SimulationOptions{};
  o.runtime.controller.horizon.horizon_steps = 0;
  EXPECT_NE(message(o).find("horizon_steps"), std::string::npos) << message(o);
}

}  // namespace
}  // namespace hitch::simulation

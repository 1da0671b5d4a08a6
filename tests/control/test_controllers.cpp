// The three NMPC structures on a straight reference: commands, reports, plan exchange,
// fallback on failure, timing through an injected clock, configuration errors.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <tuple>

#include "hitch/control/controllers/nmpc_controllers.hpp"
#include "hitch/control/path/path.hpp"
#include "support/invalid_argument.hpp"

namespace hitch::control {
namespace {

/// Each call advances 2 ms: a solve timed by two calls lasts exactly 2 ms.
class FakeClock final : public Clock {
 public:
  double now_s() const noexcept override { return t_ += 0.002; }

 private:
  mutable double t_ = 0.0;
};

/// A straight path along +x and both bodies' references on it, the vehicle `offset_m` to the
/// left (tractor at x = 0, trailer 2.4 m behind).
struct StraightScene {
  explicit StraightScene(double offset_m, int horizon = 30)
      : path(std::make_shared<const Path>(
            PathBuilder(Pose2{-10.0, 0.0, 0.0}).line(200.0).build(false))),
        tractor_tracker(path, HorizonReferenceOptions{}),
        trailer_tracker(path, HorizonReferenceOptions{}),
        tractor_ref(horizon),
        trailer_ref(horizon) {
    input.estimate << 0.0, offset_m, 0.0, -2.4, offset_m, 0.0;
    update();
  }
  void update() {
    tractor_tracker.update(input.estimate(kXt), input.estimate(kYt), input.estimate(kPsiT),
                           tractor_ref);
    trailer_tracker.update(input.estimate(kXi), input.estimate(kYi), input.estimate(kPsiI),
                           trailer_ref);
    input.tractor_reference = &tractor_ref;
    input.trailer_reference = &trailer_ref;
  }
  std::shared_ptr<const Path> path;
  BodyReferenceTracker tractor_tracker, trailer_tracker;
  HorizonReference tractor_ref, trailer_ref;
  ControllerInput input;
};

SolverFactory ipopt_solvers() {
  return [](const OcpDefinition& d) { return std::make_unique<IpoptSolver>(d, IpoptOptions{}); };
}

/// Counts the pairs it runs (sequentially).
class CountingRunner final : public TaskRunner {
 public:
  void run_both(TaskRef first, TaskRef second) noexcept override {
    ++pairs;
    first();
    second();
  }
  int pairs = 0;
};

using Param = std::tuple<ControllerStructure, SolverKind>;

class EveryStructure : public ::testing::TestWithParam<Param> {
 protected:
  ControllerStructure structure() const { return std::get<0>(GetParam()); }
  SolverKind solver() const { return std::get<1>(GetParam()); }
  bool rti() const { return solver() == SolverKind::kRti; }
  std::unique_ptr<Controller> make(const Clock* clock = nullptr, IpoptOptions ipopt = {},
                                   RtiOptions rti = {}, TaskRunner* runner = nullptr) const {
    ControllerOptions o;
    o.structure = structure();
    o.solver = solver();
    o.ipopt = ipopt;
    o.rti = rti;
    return make_controller(o, clock, runner);
  }
};

TEST_P(EveryStructure, SteersBackTowardsThePathWithinBounds) {
  FakeClock clock;
  CountingRunner runner;
  auto c = make(&clock, {}, {}, &runner);
  StraightScene scene(0.5);
  ControllerOutput out(c->horizon_steps());
  c->step(scene.input, out);
  const int expected_agents = structure() == ControllerStructure::kCentralized ? 1 : 2;
  ASSERT_EQ(out.agents.count, expected_agents);
  EXPECT_TRUE(out.all_converged);
  // Each phase is timed by two clock calls (2 ms); Ipopt has no preparation phase.
  const double preparation_s = rti() ? 0.002 : 0.0;
  for (int a = 0; a < out.agents.count; ++a) {
    EXPECT_EQ(out.agents.items[a].status, SolveStatus::kConverged);
    EXPECT_FALSE(out.agents.items[a].used_fallback);
    EXPECT_DOUBLE_EQ(out.agents.items[a].feedback_s, 0.002);
    EXPECT_DOUBLE_EQ(out.agents.items[a].preparation_s, preparation_s);
    EXPECT_DOUBLE_EQ(out.agents.items[a].overall_s, 0.002 + preparation_s);
  }
  // The wall time of a phase spans its agents (and their clock calls).
  EXPECT_GE(out.feedback_wall_s, 0.002 * expected_agents);
  EXPECT_GT(out.preparation_wall_s, 0.0);
  // Two real-time agents go through the runner (prepare and feedback); Ipopt never does.
  EXPECT_EQ(runner.pairs, rti() && expected_agents == 2 ? 2 : 0);
  // 0.5 m left of the path heading +x: both steer right (negative) to come back.
  EXPECT_LT(out.command.tractor_rad, 0.0);
  EXPECT_GE(out.command.tractor_rad, -deg_to_rad(35.0));
  EXPECT_LE(std::abs(out.command.trailer_rad), deg_to_rad(25.0));
  // The predicted horizon starts at the estimate and ends closer to the path.
  EXPECT_NEAR(out.predicted_tractor_m(1, 0), 0.5, 1e-9);
  EXPECT_LT(std::abs(out.predicted_tractor_m(1, 30)), 0.5);
  EXPECT_NEAR(out.predicted_trailer_m(0, 0), -2.4, 1e-9);
}

TEST_P(EveryStructure, OnThePathTheCommandIsStraight) {
  auto c = make();
  StraightScene scene(0.0);
  ControllerOutput out(c->horizon_steps());
  c->step(scene.input, out);
  EXPECT_NEAR(out.command.tractor_rad, 0.0, 1e-6);
  EXPECT_NEAR(out.command.trailer_rad, 0.0, 1e-6);
}

TEST_P(EveryStructure, FailedSolveFallsBackToTheShiftedPlan) {
  auto c = make();
  StraightScene scene(0.5);
  ControllerOutput out(c->horizon_steps());
  c->step(scene.input, out);
  ASSERT_TRUE(out.all_converged);
  const SteeringCommand first = out.command;
  // A NaN estimate: the solver refuses, the shifted plan's next input is sent instead.
  scene.input.estimate(kPsiT) = std::nan("");
  c->step(scene.input, out);
  EXPECT_FALSE(out.all_converged);
  EXPECT_EQ(out.agents.items[0].status, SolveStatus::kInvalidInput);
  EXPECT_TRUE(out.agents.items[0].used_fallback);
  EXPECT_TRUE(std::isfinite(out.command.tractor_rad));
  EXPECT_TRUE(std::isfinite(out.command.trailer_rad));
  // The plan's second input is close to, but not exactly, the first one.
  EXPECT_NEAR(out.command.tractor_rad, first.tractor_rad, 0.05);
  EXPECT_NE(out.command.tractor_rad, first.tractor_rad);
}

TEST_P(EveryStructure, IterationLimitIsReportedAndTheMeasuredAngleIsHeld) {
  IpoptOptions tiny;
  tiny.max_iterations = 1;
  tiny.warm_start = false;
  RtiOptions tiny_qp;
  tiny_qp.max_qp_iterations = 1;
  auto c = make(nullptr, tiny, tiny_qp);
  StraightScene scene(rti() ? 3.0 : 1.0);  // RTI: far enough to saturate, so the QP iterates
  scene.input.measured_steer_rad << 0.05, -0.02;
  ControllerOutput out(c->horizon_steps());
  c->step(scene.input, out);
  EXPECT_FALSE(out.all_converged);
  EXPECT_EQ(out.agents.items[0].status, SolveStatus::kMaxIterations);
  EXPECT_TRUE(out.agents.items[0].used_fallback);
  // No plan yet: hold the measured steering angles.
  EXPECT_DOUBLE_EQ(out.command.tractor_rad, 0.05);
  EXPECT_DOUBLE_EQ(out.command.trailer_rad, -0.02);
}

TEST_P(EveryStructure, MissingReferencesHoldTheMeasuredAngles) {
  auto c = make();
  ControllerInput in;
  in.measured_steer_rad << 2.0, std::nan("");  // out of bounds and NaN
  ControllerOutput out(c->horizon_steps());
  c->step(in, out);
  EXPECT_EQ(out.agents.count, 0);
  EXPECT_DOUBLE_EQ(out.command.tractor_rad, deg_to_rad(35.0));
  EXPECT_DOUBLE_EQ(out.command.trailer_rad, 0.0);
}

TEST_P(EveryStructure, FeedbackWithoutPrepareHoldsTheMeasuredAngles) {
  auto c = make();
  StraightScene scene(0.5);
  scene.input.measured_steer_rad << 0.03, -0.01;
  ControllerOutput out(c->horizon_steps());
  c->feedback(scene.input, out);
  EXPECT_EQ(out.agents.count, 0);
  EXPECT_DOUBLE_EQ(out.command.tractor_rad, 0.03);
  EXPECT_DOUBLE_EQ(out.command.trailer_rad, -0.01);
  c->step(scene.input, out);  // a full sample works afterwards
  EXPECT_TRUE(out.all_converged);
  c->feedback(scene.input, out);  // but one preparation serves one feedback only
  EXPECT_EQ(out.agents.count, 0);
}

TEST_P(EveryStructure, FeedbackUsesTheEstimateGivenToIt) {
  auto c = make();
  StraightScene scene(0.5);
  ControllerOutput out(c->horizon_steps());
  c->step(scene.input, out);
  ControllerInput predicted = scene.input;
  predicted.estimate(kYt) += 0.2;  // a wrong guess at preparation time
  predicted.estimate(kYi) += 0.2;
  c->prepare(predicted);
  c->feedback(scene.input, out);
  EXPECT_TRUE(out.all_converged);
  EXPECT_NEAR(out.predicted_tractor_m(1, 0), 0.5, 1e-9);
  EXPECT_NEAR(out.predicted_trailer_m(1, 0), 0.5, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Structures, EveryStructure,
                         ::testing::Combine(::testing::ValuesIn(kControllerStructures),
                                            ::testing::Values(SolverKind::kRti,
                                                              SolverKind::kIpopt)),
                         [](const auto& param_info) {
                           return std::string(to_string(std::get<0>(param_info.param))) + "_" +
                                  std::string(to_string(std::get<1>(param_info.param)));
                         });

TEST(DistributedController, EachAgentUsesTheOthersShiftedPlanFromThePreviousSample) {
  ControllerOptions o;
  o.structure = ControllerStructure::kDistributed;
  o.model.actuator_lag = true;  // its lag states start at the measured angles too
  DistributedController c(o.horizon, o.model, o.weights, o.limits, ipopt_solvers(), nullptr);
  StraightScene scene(0.5);
  scene.input.measured_steer_rad << 0.01, -0.03;
  ControllerOutput out(c.horizon_steps());
  c.step(scene.input, out);
  // First sample: no plans yet, so each assumes the other holds its measured angle.
  EXPECT_TRUE((c.tractor_agent().data().stage_params.array() == -0.03).all());
  EXPECT_TRUE((c.trailer_agent().data().stage_params.array() == 0.01).all());
  const Eigen::MatrixXd tractor_plan = c.tractor_agent().plan().u;
  const Eigen::MatrixXd trailer_plan = c.trailer_agent().plan().u;

  scene.input.estimate(kXt) += 0.1;
  scene.input.estimate(kXi) += 0.1;
  scene.update();
  c.step(scene.input, out);
  const Eigen::MatrixXd& p_tractor = c.trailer_agent().data().stage_params;  // delta_t*
  const Eigen::MatrixXd& p_trailer = c.tractor_agent().data().stage_params;  // delta_i*
  for (int k = 0; k < 29; ++k) {
    EXPECT_DOUBLE_EQ(p_tractor(0, k), tractor_plan(0, k + 1));
    EXPECT_DOUBLE_EQ(p_trailer(0, k), trailer_plan(0, k + 1));
  }
  EXPECT_DOUBLE_EQ(p_tractor(0, 29), tractor_plan(0, 29));
  EXPECT_DOUBLE_EQ(p_trailer(0, 29), trailer_plan(0, 29));
  // The trailer agent carries the tractor yaw as its 4th state, then the lag states of its
  // own actuator and of the tractor's, which start at the measured angles.
  const Eigen::VectorXd& x0 = c.trailer_agent().data().x0;
  ASSERT_EQ(x0.size(), 6);
  EXPECT_DOUBLE_EQ(x0(3), scene.input.estimate(kPsiT));
  EXPECT_DOUBLE_EQ(x0(4), -0.03);
  EXPECT_DOUBLE_EQ(x0(5), 0.01);
  const Eigen::VectorXd& t0 = c.tractor_agent().data().x0;
  ASSERT_EQ(t0.size(), 8);
  EXPECT_DOUBLE_EQ(t0(6), 0.01);
  EXPECT_DOUBLE_EQ(t0(7), -0.03);
}

TEST(DecentralizedController, TrailerHoldsTheTractorYawEstimate) {
  ControllerOptions o;
  o.structure = ControllerStructure::kDecentralized;
  o.model.actuator_lag = true;  // its lag states start at the measured angles too
  DecentralizedController c(o.horizon, o.model, o.weights, o.limits, ipopt_solvers(), nullptr);
  StraightScene scene(0.2);
  scene.input.estimate(kPsiT) = 0.07;
  ControllerOutput out(c.horizon_steps());
  c.step(scene.input, out);
  EXPECT_TRUE((c.trailer_agent().data().stage_params.array() == 0.07).all());
  // Its own kinematic states, then its actuator's lag state at the measured angle.
  ASSERT_EQ(c.tractor_agent().data().x0.size(), 4);
  EXPECT_DOUBLE_EQ(c.tractor_agent().data().x0(3), scene.input.measured_steer_rad(kDeltaT));
  ASSERT_EQ(c.trailer_agent().data().x0.size(), 4);
  EXPECT_DOUBLE_EQ(c.trailer_agent().data().x0(3), scene.input.measured_steer_rad(kDeltaI));
}

TEST(ControllerFactory, NamesAndValidation) {
  EXPECT_EQ(parse_controller_structure("distributed"), ControllerStructure::kDistributed);
  EXPECT_FALSE(parse_controller_structure("central").has_value());
  EXPECT_EQ(to_string(ControllerStructure::kDecentralized), "decentralized");
  EXPECT_EQ(parse_solver_kind("ipopt"), SolverKind::kIpopt);
  EXPECT_EQ(parse_solver_kind("rti"), SolverKind::kRti);
  EXPECT_EQ(ControllerOptions{}.solver, SolverKind::kRti);
  EXPECT_FALSE(parse_solver_kind("acado").has_value());

  auto message = [](const ControllerOptions& o) {
    return testing::invalid_argument_message([&] { make_controller(o, nullptr); });
  };
  ControllerOptions o;
  o.horizon.dt_s = 0.0;
  EXPECT_NE(message(o).find("dt_s"), std::string::npos);
  o = ControllerOptions{};
  o.horizon.horizon_steps = 0;
  EXPECT_NE(message(o).find("horizon_steps"), std::string::npos);
  o = ControllerOptions{};
  o.weights.tractor_q[0] = std::nan("");
  EXPECT_NE(message(o).find("tractor_q"), std::string::npos);
  o = ControllerOptions{};
  o.limits.trailer_max_rad = -1.0;
  EXPECT_NE(message(o).find("trailer_max_rad"), std::string::npos);
  o = ControllerOptions{};
  o.ipopt.max_iterations = 0;
  EXPECT_NE(message(o).find("max_iterations"), std::string::npos);
  o = ControllerOptions{};
  o.rti.max_qp_iterations = -1;
  EXPECT_EQ(message(o), "rti.max_qp_iterations must be > 0");
  o = ControllerOptions{};
  o.model.lag.trailer_time_constant_s = 0.0;
  EXPECT_EQ(message(o), "model.lag.trailer_time_constant_s must be finite and > 0");
  o = ControllerOptions{};
  o.model.speed_mps = std::nan("");
  EXPECT_EQ(message(o), "model.speed_mps must be finite and > 0");
}

}  // namespace
}  // namespace hitch::control

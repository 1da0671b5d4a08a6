// OCP definitions of the five agents, data/solution storage, shift and rollout, validation.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "hitch/control/ocp/agent_ocps.hpp"
#include "support/invalid_argument.hpp"

namespace hitch::control {
namespace {

using hitch::testing::invalid_argument_message;

/// The paper's model: eq. (1), no actuator states.
PredictionModelOptions paper_model() {
  PredictionModelOptions m;
  m.kinematics = PredictionKinematics::kPaper;
  m.actuator_lag = false;
  return m;
}

TEST(AgentOcps, DimensionsAndWeightsFollowThePaper) {
  const HorizonOptions h;
  const PredictionModelOptions m = paper_model();
  const NmpcWeights w = paper_weights();
  const SteeringLimits l;
  const OcpDefinition ce = make_centralized_ocp(h, m, w, l);
  EXPECT_EQ(ce.nx(), 6);
  EXPECT_EQ(ce.nu(), 2);
  EXPECT_EQ(ce.np(), 0);
  EXPECT_EQ(ce.horizon_steps, 30);
  EXPECT_DOUBLE_EQ(ce.model->dt_s(), 0.1);
  EXPECT_DOUBLE_EQ(ce.state_weight(3), 0.001);  // eq. (11)
  EXPECT_DOUBLE_EQ(ce.input_weight(1), 0.01);
  EXPECT_DOUBLE_EQ(ce.terminal_weight(0), 10.0);
  EXPECT_NEAR(ce.input_max(0), deg_to_rad(35.0), 1e-15);
  EXPECT_NEAR(ce.input_max(1), deg_to_rad(25.0), 1e-15);
  EXPECT_DOUBLE_EQ(ce.input_min(1), -ce.input_max(1));

  const OcpDefinition dt = make_decentralized_tractor_ocp(h, m, w, l);
  EXPECT_EQ(dt.nx(), 3);
  EXPECT_EQ(dt.nu(), 1);
  EXPECT_DOUBLE_EQ(dt.input_weight(0), 10.0);  // eq. (22)
  const OcpDefinition di = make_decentralized_trailer_ocp(h, m, w, l);
  EXPECT_EQ(di.np(), 1);
  EXPECT_NEAR(di.input_max(0), deg_to_rad(25.0), 1e-15);

  NmpcWeights rho = w;
  rho.rho_trailer = 0.5;
  const OcpDefinition ct = make_distributed_tractor_ocp(h, m, rho, l);
  EXPECT_EQ(ct.nx(), 6);
  EXPECT_EQ(ct.nu(), 1);
  EXPECT_DOUBLE_EQ(ct.state_weight(0), 1.0);  // rho_1 Q_1
  EXPECT_DOUBLE_EQ(ct.state_weight(3), 0.5);  // rho_2 Q_2
  EXPECT_DOUBLE_EQ(ct.terminal_weight(4), 5.0);
  const OcpDefinition it = make_distributed_trailer_ocp(h, m, w, l);
  EXPECT_EQ(it.nx(), 4);
  EXPECT_DOUBLE_EQ(it.state_weight(3), 0.0);  // psi_t is carried, not tracked
}

TEST(AgentOcps, ActuatorLagStatesFollowTheKinematicStatesWithoutWeight) {
  const HorizonOptions h;
  PredictionModelOptions m;
  m.actuator_lag = true;
  const NmpcWeights w;
  const SteeringLimits l;
  struct Case {
    OcpDefinition def;
    int nx, nu, kinematic_states;
  };
  const Case cases[] = {{make_centralized_ocp(h, m, w, l), 8, 2, 6},
                        {make_decentralized_tractor_ocp(h, m, w, l), 4, 1, 3},
                        {make_decentralized_trailer_ocp(h, m, w, l), 4, 1, 3},
                        {make_distributed_tractor_ocp(h, m, w, l), 8, 1, 6},
                        {make_distributed_trailer_ocp(h, m, w, l), 6, 1, 4}};
  for (const Case& c : cases) {
    EXPECT_EQ(c.def.nx(), c.nx);
    EXPECT_EQ(c.def.nu(), c.nu);
    for (int i = c.kinematic_states; i < c.nx; ++i) {
      EXPECT_EQ(c.def.state_weight(i), 0.0) << "lag state " << i;
      EXPECT_EQ(c.def.terminal_weight(i), 0.0) << "lag state " << i;
    }
    // The constant model parameters reach the agent's data.
    EXPECT_DOUBLE_EQ(OcpData::allocate(c.def).model.lag.trailer_time_constant_s, 0.6);
  }
}

TEST(AgentOcps, BadConfigurationNamesTheField) {
  HorizonOptions h;
  h.dt_s = 0.0;
  EXPECT_NE(invalid_argument_message([&] { make_centralized_ocp(h, {}, {}, {}); }).find("dt_s"),
            std::string::npos);
  h.dt_s = -0.1;
  EXPECT_NE(invalid_argument_message([&] { h.validate(); }).find("dt_s"), std::string::npos);
  h = HorizonOptions{};
  h.horizon_steps = 0;
  EXPECT_NE(
      invalid_argument_message([&] { make_centralized_ocp(h, {}, {}, {}); }).find("horizon_steps"),
      std::string::npos);
  NmpcWeights w;
  w.centralized_q[1] = std::nan("");
  EXPECT_NE(
      invalid_argument_message([&] { make_centralized_ocp({}, {}, w, {}); }).find("centralized_q"),
      std::string::npos);
  w = NmpcWeights{};
  w.trailer_r = 0.0;
  EXPECT_NE(invalid_argument_message([&] { w.validate(); }).find("trailer_r"), std::string::npos);
  w = NmpcWeights{};
  w.rho_tractor = -1.0;
  EXPECT_NE(invalid_argument_message([&] { w.validate(); }).find("rho_tractor"), std::string::npos);
  OcpDefinition d = make_centralized_ocp({}, paper_model(), {}, {});
  d.input_min(0) = d.input_max(0);
  EXPECT_NE(invalid_argument_message([&] { d.validate(); }).find("input_min"), std::string::npos);
}

TEST(OcpSolution, RolloutFollowsTheModelAndShiftMovesOneStage) {
  const OcpDefinition def = make_centralized_ocp({}, paper_model(), {}, {});
  OcpData data = OcpData::allocate(def);
  data.x0 << 0.0, 0.0, 0.0, -2.4, 0.0, 0.0;
  data.input_ref.row(0).setConstant(0.1);
  data.input_ref.row(1).setConstant(2.0);  // beyond the bound: the rollout clamps it
  OcpSolution s = OcpSolution::allocate(def);
  s.initialize_by_rollout(def, data);
  ASSERT_TRUE(s.valid);
  EXPECT_DOUBLE_EQ(s.u(1, 5), def.input_max(1));
  Eigen::VectorXd next(6);
  def.model->step(s.x.col(3).data(), s.u.col(3).data(), nullptr, data.model, next.data());
  EXPECT_TRUE(next.isApprox(s.x.col(4)));
  EXPECT_GT(s.x(kPsiT, 30), 0.0);  // steering left turns left

  s.u(0, 29) = 0.2;
  s.lambda(2, 7) = 3.0;
  s.bound_upper(1, 8) = 4.0;
  const Eigen::MatrixXd x_before = s.x;
  s.shift(def, data);
  EXPECT_TRUE(s.x.col(0).isApprox(x_before.col(1)));
  EXPECT_TRUE(s.x.col(29).isApprox(x_before.col(30)));
  EXPECT_DOUBLE_EQ(s.u(0, 28), 0.2);
  EXPECT_DOUBLE_EQ(s.u(0, 29), 0.2);  // last input repeated
  EXPECT_DOUBLE_EQ(s.lambda(2, 6), 3.0);
  EXPECT_DOUBLE_EQ(s.bound_upper(1, 7), 4.0);
  // The new last state is one step of the model from the old last state.
  def.model->step(x_before.col(30).data(), s.u.col(29).data(), nullptr, data.model, next.data());
  EXPECT_TRUE(next.isApprox(s.x.col(30)));
}

TEST(OcpCost, MatchesTheWeightedSum) {
  const OcpDefinition def = make_decentralized_tractor_ocp({}, paper_model(), paper_weights(), {});
  OcpData data = OcpData::allocate(def);
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(3, 31);
  Eigen::MatrixXd u = Eigen::MatrixXd::Zero(1, 30);
  x(1, 4) = 0.5;   // stage: 1 * 0.25
  x(1, 30) = 0.2;  // terminal: 10 * 0.04
  x(2, 6) = 9.0;   // yaw carries no weight
  u(0, 2) = 0.1;   // input: 10 * 0.01
  EXPECT_NEAR(ocp_cost(def, data, x, u), 0.25 + 0.4 + 0.1, 1e-12);
  EXPECT_FALSE([&] {
    data.stage_params.resize(0, 30);
    data.x0(0) = INFINITY;
    return data.all_finite();
  }());
}

}  // namespace
}  // namespace hitch::control

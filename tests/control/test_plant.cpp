// Tests of the plant simulator: random numbers, scenarios, kinematics, actuators, slip drift,
// bumps and sensor noise.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "hitch/control/sim/plant.hpp"
#include "hitch/control/sim/random.hpp"
#include "hitch/control/sim/scenario.hpp"
#include "hitch/control/types.hpp"

namespace hitch::control {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

bool all_finite(const PlantState& s) {
  return s.x.allFinite() && s.steer_rad.allFinite() && s.bump_yaw_rate_radps.allFinite() &&
         std::isfinite(s.slip.mu) && std::isfinite(s.slip.kappa) && std::isfinite(s.slip.eta) &&
         std::isfinite(s.time_s);
}

bool bit_identical(const PlantState& a, const PlantState& b) {
  return a.x == b.x && a.steer_rad == b.steer_rad &&
         a.bump_yaw_rate_radps == b.bump_yaw_rate_radps && a.slip.mu == b.slip.mu &&
         a.slip.kappa == b.slip.kappa && a.slip.eta == b.slip.eta && a.time_s == b.time_s;
}

bool bit_identical(const PlantMeasurement& a, const PlantMeasurement& b) {
  return a.time_s == b.time_s && a.tractor_position_m == b.tractor_position_m &&
         a.trailer_position_m == b.trailer_position_m && a.tractor_yaw_rad == b.tractor_yaw_rad &&
         a.trailer_yaw_rad == b.trailer_yaw_rad && a.steer_rad == b.steer_rad;
}

/// A smooth, varying command sequence that exercises both actuators.
SteeringCommand wavy_command(int k) {
  return {0.4 * std::sin(0.05 * k), 0.3 * std::sin(0.031 * k + 1.0)};
}

/// Exact chain with ideal actuators, no bumps or noise, constant non-nominal slip.
ScenarioOptions clean_exact_chain() {
  ScenarioOptions s = scenario_by_name("constant-slip");
  s.tractor_actuator.ideal = true;
  s.trailer_actuator.ideal = true;
  s.gnss_sigma_m = 0.0;
  s.yaw_sigma_rad = 0.0;
  s.steer_noise_sigma_rad = 0.0;
  return s;
}

struct Stats {
  double mean = 0.0;
  double std = 0.0;
};

Stats stats(const std::vector<double>& v) {
  Stats s;
  for (double e : v) s.mean += e;
  s.mean /= static_cast<double>(v.size());
  double sq = 0.0;
  for (double e : v) sq += (e - s.mean) * (e - s.mean);
  s.std = std::sqrt(sq / static_cast<double>(v.size() - 1));
  return s;
}

// ---------------------------------------------------------------------------------------------
// Random

TEST(RandomTest, MatchesReferenceXoshiro256StarStarWithSplitmix64Seeding) {
  // Reference values from an independent Python implementation of splitmix64 + xoshiro256**.
  Random r0(0);
  EXPECT_EQ(r0.next_u64(), 0x99ec5f36cb75f2b4ULL);
  EXPECT_EQ(r0.next_u64(), 0xbf6e1f784956452aULL);
  EXPECT_EQ(r0.next_u64(), 0x1a5f849d4933e6e0ULL);
  Random r42(42);
  EXPECT_EQ(r42.next_u64(), 0x15780b2e0c2ec716ULL);
  EXPECT_EQ(r42.next_u64(), 0x6104d9866d113a7eULL);
  EXPECT_EQ(r42.next_u64(), 0xae17533239e499a1ULL);
}

TEST(RandomTest, UniformAndNormalHaveTheRightMoments) {
  Random r(123);
  constexpr int kDraws = 200000;
  std::vector<double> u(kDraws), n(kDraws);
  for (int k = 0; k < kDraws; ++k) {
    u[k] = r.uniform();
    ASSERT_GE(u[k], 0.0);
    ASSERT_LT(u[k], 1.0);
  }
  for (int k = 0; k < kDraws; ++k) {
    n[k] = r.normal();
    ASSERT_TRUE(std::isfinite(n[k]));
  }
  const Stats su = stats(u);
  const Stats sn = stats(n);
  EXPECT_NEAR(su.mean, 0.5, 0.005);
  EXPECT_NEAR(su.std, std::sqrt(1.0 / 12.0), 0.005);
  EXPECT_NEAR(sn.mean, 0.0, 0.01);
  EXPECT_NEAR(sn.std, 1.0, 0.01);
}

TEST(RandomTest, SameSeedSameStream) {
  Random a(99), b(99), c(100);
  bool differs = false;
  for (int k = 0; k < 100; ++k) {
    const double x = a.normal();
    EXPECT_EQ(x, b.normal());
    differs = differs || x != c.normal();
  }
  EXPECT_TRUE(differs);
}

// ---------------------------------------------------------------------------------------------
// Scenarios

TEST(ScenarioTest, NamedScenariosAreValidAndDocumentedNumbersHold) {
  const std::vector<std::string> names = scenario_names();
  ASSERT_EQ(names, (std::vector<std::string>{"ideal", "wet-grass", "constant-slip"}));
  for (const std::string& name : names) {
    const ScenarioOptions s = scenario_by_name(name);
    EXPECT_EQ(s.name, name);
    EXPECT_NO_THROW(s.validate()) << name;
    EXPECT_EQ(s.speed_mps, 1.0);
    EXPECT_EQ(s.geometry.tractor_wheelbase_m, 1.4);
    EXPECT_EQ(s.geometry.trailer_drawbar_m, 1.3);
    EXPECT_EQ(s.geometry.hitch_offset_m, 1.1);
    EXPECT_DOUBLE_EQ(s.tractor_actuator.max_angle_rad, deg_to_rad(35.0));
    EXPECT_DOUBLE_EQ(s.trailer_actuator.max_angle_rad, deg_to_rad(25.0));
  }
  const ScenarioOptions ideal = scenario_by_name("ideal");
  EXPECT_EQ(ideal.kinematics, PlantKinematics::kPredictionModel);
  EXPECT_TRUE(ideal.tractor_actuator.ideal && ideal.trailer_actuator.ideal);
  EXPECT_EQ(ideal.slip.sigma_per_sqrt_s, 0.0);
  EXPECT_EQ(ideal.slip.initial.mu, 1.0);
  EXPECT_EQ(ideal.bump_yaw_rate_sigma_radps, 0.0);
  EXPECT_EQ(ideal.gnss_sigma_m + ideal.yaw_sigma_rad + ideal.steer_noise_sigma_rad, 0.0);
  EXPECT_EQ(ideal.tractor_steer_bias_rad + ideal.trailer_steer_bias_rad, 0.0);

  const ScenarioOptions wet = scenario_by_name("wet-grass");
  EXPECT_EQ(wet.kinematics, PlantKinematics::kExactChain);
  EXPECT_FALSE(wet.tractor_actuator.ideal || wet.trailer_actuator.ideal);
  EXPECT_EQ(wet.tractor_actuator.time_constant_s, 0.3);
  EXPECT_DOUBLE_EQ(wet.tractor_actuator.rate_limit_radps, deg_to_rad(30.0));
  EXPECT_EQ(wet.trailer_actuator.time_constant_s, 0.6);
  EXPECT_DOUBLE_EQ(wet.trailer_actuator.rate_limit_radps, deg_to_rad(15.0));
  EXPECT_EQ(wet.slip.mean.mu, 0.90);
  EXPECT_EQ(wet.slip.mean.kappa, 0.85);
  EXPECT_EQ(wet.slip.mean.eta, 0.85);
  EXPECT_EQ(wet.slip.initial.mu, 0.90);
  EXPECT_EQ(wet.slip.reversion_time_s, 20.0);
  EXPECT_EQ(wet.slip.sigma_per_sqrt_s, 0.01);
  EXPECT_EQ(wet.bump_yaw_rate_sigma_radps, 0.01);
  EXPECT_EQ(wet.bump_correlation_time_s, 0.5);
  EXPECT_EQ(wet.gnss_sigma_m, 0.02);
  EXPECT_DOUBLE_EQ(wet.yaw_sigma_rad, deg_to_rad(1.0));
  EXPECT_DOUBLE_EQ(wet.tractor_steer_bias_rad, deg_to_rad(0.3));
  EXPECT_DOUBLE_EQ(wet.trailer_steer_bias_rad, deg_to_rad(-0.2));
  EXPECT_DOUBLE_EQ(wet.steer_noise_sigma_rad, deg_to_rad(0.1));

  const ScenarioOptions cs = scenario_by_name("constant-slip");
  EXPECT_EQ(cs.kinematics, PlantKinematics::kExactChain);
  EXPECT_EQ(cs.slip.sigma_per_sqrt_s, 0.0);
  EXPECT_EQ(cs.slip.initial.mu, 0.85);
  EXPECT_EQ(cs.slip.initial.kappa, 0.8);
  EXPECT_EQ(cs.slip.initial.eta, 0.9);
  EXPECT_EQ(cs.bump_yaw_rate_sigma_radps, 0.0);
  EXPECT_EQ(cs.gnss_sigma_m, 0.02);
  EXPECT_EQ(cs.tractor_actuator.time_constant_s, 0.3);
}

TEST(ScenarioTest, UnknownNameListsTheKnownOnes) {
  try {
    (void)scenario_by_name("x");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "unknown scenario 'x' (known: ideal, wet-grass, constant-slip)");
  }
  EXPECT_THROW((void)scenario_by_name(""), std::invalid_argument);
  EXPECT_THROW((void)scenario_by_name("Ideal"), std::invalid_argument);
}

struct BadField {
  std::string expected_message;
  std::function<void(ScenarioOptions&)> mutate;
};

TEST(ScenarioTest, ValidateRejectsBadValuesNamingTheField) {
  const std::vector<BadField> cases = {
      {"scenario.gnss_sigma_m must be finite and >= 0", [](auto& s) { s.gnss_sigma_m = kNaN; }},
      {"scenario.gnss_sigma_m must be finite and >= 0", [](auto& s) { s.gnss_sigma_m = -0.1; }},
      {"scenario.yaw_sigma_rad must be finite and >= 0", [](auto& s) { s.yaw_sigma_rad = -1; }},
      {"scenario.steer_noise_sigma_rad must be finite and >= 0",
       [](auto& s) { s.steer_noise_sigma_rad = kInf; }},
      {"scenario.tractor_steer_bias_rad must be finite",
       [](auto& s) { s.tractor_steer_bias_rad = kNaN; }},
      {"scenario.trailer_steer_bias_rad must be finite",
       [](auto& s) { s.trailer_steer_bias_rad = -kInf; }},
      {"scenario.speed_mps must be finite and > 0", [](auto& s) { s.speed_mps = kNaN; }},
      {"scenario.speed_mps must be finite and > 0", [](auto& s) { s.speed_mps = -1.0; }},
      {"scenario.geometry.tractor_wheelbase_m must be finite and > 0",
       [](auto& s) { s.geometry.tractor_wheelbase_m = 0.0; }},
      {"scenario.geometry.trailer_drawbar_m must be finite and > 0",
       [](auto& s) { s.geometry.trailer_drawbar_m = kNaN; }},
      {"scenario.geometry.hitch_offset_m must be finite and > 0",
       [](auto& s) { s.geometry.hitch_offset_m = -1.1; }},
      {"scenario.tractor_actuator.time_constant_s must be finite and > 0",
       [](auto& s) { s.tractor_actuator.time_constant_s = -0.3; }},
      {"scenario.trailer_actuator.rate_limit_radps must be finite and > 0",
       [](auto& s) { s.trailer_actuator.rate_limit_radps = 0.0; }},
      {"scenario.trailer_actuator.max_angle_rad must be finite and > 0",
       [](auto& s) { s.trailer_actuator.max_angle_rad = kNaN; }},
      {"scenario.tractor_actuator.max_angle_rad must be such that",
       [](auto& s) { s.tractor_actuator.max_angle_rad = 1.4; }},
      {"scenario.slip.mean.kappa must be finite and within [slip.min, slip.max]",
       [](auto& s) { s.slip.mean.kappa = 1.3; }},
      {"scenario.slip.initial.mu must be finite and within [slip.min, slip.max]",
       [](auto& s) { s.slip.initial.mu = kNaN; }},
      {"scenario.slip.min must be finite and > 0", [](auto& s) { s.slip.min = -0.5; }},
      {"scenario.slip.max must be finite and >= slip.min", [](auto& s) { s.slip.max = 0.4; }},
      {"scenario.slip.reversion_time_s must be finite and > 0",
       [](auto& s) { s.slip.reversion_time_s = 0.0; }},
      {"scenario.slip.sigma_per_sqrt_s must be finite and >= 0",
       [](auto& s) { s.slip.sigma_per_sqrt_s = -0.01; }},
      {"scenario.bump_yaw_rate_sigma_radps must be finite and >= 0",
       [](auto& s) { s.bump_yaw_rate_sigma_radps = kNaN; }},
      {"scenario.bump_correlation_time_s must be finite and > 0",
       [](auto& s) { s.bump_correlation_time_s = 0.0; }},
      {"scenario.max_substep_s must be finite and > 0", [](auto& s) { s.max_substep_s = kNaN; }},
  };
  for (const BadField& c : cases) {
    ScenarioOptions s = scenario_by_name("wet-grass");
    c.mutate(s);
    try {
      s.validate();
      ADD_FAILURE() << "accepted: " << c.expected_message;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind(c.expected_message, 0), 0u)
          << "got: " << e.what() << "\nexpected prefix: " << c.expected_message;
    }
    EXPECT_THROW(PlantSimulator(s, 1), std::invalid_argument) << c.expected_message;
  }
}

// ---------------------------------------------------------------------------------------------
// Determinism and reset

TEST(PlantTest, SameSeedIsBitIdenticalDifferentSeedDiffers) {
  const ScenarioOptions wet = scenario_by_name("wet-grass");
  PlantSimulator a(wet, 2024), b(wet, 2024), c(wet, 2025);
  const Pose2 start{3.0, -2.0, 0.5};
  a.reset(start, 0.4);
  b.reset(start, 0.4);
  c.reset(start, 0.4);
  bool states_differ = false, measurements_differ = false;
  for (int k = 0; k < 500; ++k) {
    a.step(wavy_command(k), 0.1);
    b.step(wavy_command(k), 0.1);
    c.step(wavy_command(k), 0.1);
    const PlantMeasurement ma = a.measure(), mb = b.measure(), mc = c.measure();
    ASSERT_TRUE(bit_identical(a.state(), b.state())) << "step " << k;
    ASSERT_TRUE(bit_identical(ma, mb)) << "step " << k;
    states_differ = states_differ || !bit_identical(a.state(), c.state());
    measurements_differ = measurements_differ || !bit_identical(ma, mc);
  }
  EXPECT_TRUE(states_differ);
  EXPECT_TRUE(measurements_differ);
  EXPECT_TRUE(all_finite(a.state()));
  EXPECT_NEAR(a.state().time_s, 50.0, 1e-9);
}

TEST(PlantTest, ResetRestartsTheRandomStreamsAndMotionIgnoresMeasureCalls) {
  const ScenarioOptions wet = scenario_by_name("wet-grass");
  PlantSimulator a(wet, 5), b(wet, 5);
  std::vector<PlantState> first;
  std::vector<PlantMeasurement> first_meas;
  for (int k = 0; k < 100; ++k) {
    a.step(wavy_command(k), 0.1);
    first.push_back(a.state());
    first_meas.push_back(a.measure());
  }
  a.reset(Pose2{}, 0.0);
  for (int k = 0; k < 100; ++k) {
    a.step(wavy_command(k), 0.1);
    ASSERT_TRUE(bit_identical(a.state(), first[k]));
    ASSERT_TRUE(bit_identical(a.measure(), first_meas[k]));
    // b is never measured: the motion must not depend on the sensor stream.
    b.step(wavy_command(k), 0.1);
    ASSERT_TRUE(bit_identical(b.state(), first[k]));
  }
}

TEST(PlantTest, ResetPlacesTheTrailerGeometricallyForBothKinematics) {
  for (const char* name : {"ideal", "wet-grass"}) {
    PlantSimulator plant(scenario_by_name(name), 1);
    plant.reset(Pose2{1.0, 2.0, 0.7}, 0.2);
    const PlantState& s = plant.state();
    const double l_d = 1.1, l_i = 1.3;
    EXPECT_NEAR(s.x(kXi), 1.0 - l_d * std::cos(0.7) - l_i * std::cos(0.2), 1e-15) << name;
    EXPECT_NEAR(s.x(kYi), 2.0 - l_d * std::sin(0.7) - l_i * std::sin(0.2), 1e-15) << name;
    EXPECT_EQ(s.x(kPsiT), 0.7);
    EXPECT_EQ(s.x(kPsiI), 0.2);
    EXPECT_EQ(s.steer_rad, Input::Zero());
    EXPECT_EQ(s.time_s, 0.0);
    EXPECT_EQ(s.slip.mu, plant.scenario().slip.initial.mu);
    EXPECT_EQ(s.slip.kappa, plant.scenario().slip.initial.kappa);
    EXPECT_EQ(s.slip.eta, plant.scenario().slip.initial.eta);
  }
}

// ---------------------------------------------------------------------------------------------
// Kinematics

TEST(PlantKinematicsTest, ExactChainTrailerRowsAreTheDerivativeOfTheGeometricPoint) {
  const VehicleGeometry g;
  const SlipParameters slip{0.85, 0.8, 0.9};
  Random r(77);
  for (int trial = 0; trial < 50; ++trial) {
    State x;
    x << 10 * r.normal(), 10 * r.normal(), 3 * r.normal(), 0.0, 0.0, 0.0;
    x(kPsiI) = x(kPsiT) + 0.8 * (2 * r.uniform() - 1);
    const Input u(0.6 * (2 * r.uniform() - 1), 0.43 * (2 * r.uniform() - 1));
    const Eigen::Vector2d bump(0.0, 0.0);
    const State xdot =
        plant_state_derivative(PlantKinematics::kExactChain, g, 1.0, x, u, slip, bump);
    // The trailer wheels point along w = psi_i - eta delta_i and do not slip sideways.
    const double w = x(kPsiI) - slip.eta * u(kDeltaI);
    const Eigen::Vector2d v_i(xdot(kXi), xdot(kYi));
    EXPECT_NEAR(v_i.dot(Eigen::Vector2d(-std::sin(w), std::cos(w))), 0.0, 1e-12);
    EXPECT_GT(v_i.dot(Eigen::Vector2d(std::cos(w), std::sin(w))), 0.0);  // rolling forward
    // Central finite difference of the geometric trailer point along the flow.
    const double eps = 1e-6;
    const auto trailer_at = [&](double t) {
      const State xs = x + t * xdot;
      return trailer_axle_position_m(g, xs.head<2>(), xs(kPsiT), xs(kPsiI));
    };
    const Eigen::Vector2d fd = (trailer_at(eps) - trailer_at(-eps)) / (2 * eps);
    EXPECT_NEAR(fd(0), v_i(0), 1e-8);
    EXPECT_NEAR(fd(1), v_i(1), 1e-8);
  }
}

TEST(PlantKinematicsTest, SimulatedExactChainTrailerMovesAlongItsWheels) {
  const ScenarioOptions s = clean_exact_chain();
  PlantSimulator plant(s, 3);
  plant.reset(Pose2{0.0, 0.0, 0.3}, 0.0);  // beta = 0.3 rad
  const SteeringCommand cmd{0.2, 0.15};
  const double dt = 1e-3;
  std::vector<PlantState> traj;
  for (int k = 0; k < 400; ++k) {
    plant.step(cmd, dt);
    traj.push_back(plant.state());
  }
  const double mu = 0.85, kappa = 0.8, eta = 0.9, l_t = 1.4, l_i = 1.3, l_d = 1.1;
  for (std::size_t k = 1; k + 1 < traj.size(); k += 50) {
    const PlantState& p = traj[k];
    const Eigen::Vector2d v =
        (traj[k + 1].x.segment<2>(kXi) - traj[k - 1].x.segment<2>(kXi)) / (2 * dt);
    const double w = p.x(kPsiI) - eta * p.steer_rad(kDeltaI);
    const Eigen::Vector2d dir(std::cos(w), std::sin(w));
    EXPECT_NEAR((v(0) * dir(1) - v(1) * dir(0)) / v.norm(), 0.0, 1e-6) << "k=" << k;
    EXPECT_GT(v.dot(dir), 0.0);
    // Hand-written formula against the finite difference of the simulated trailer yaw.
    const double psi_t_dot = mu * std::tan(kappa * 0.2) / l_t;
    const double s_rad = eta * 0.15;
    const double beta = p.x(kPsiT) - p.x(kPsiI);
    const double expected =
        (mu * std::sin(beta + s_rad) - l_d * psi_t_dot * std::cos(beta + s_rad)) /
        (l_i * std::cos(s_rad));
    const double fd_rate = (traj[k + 1].x(kPsiI) - traj[k - 1].x(kPsiI)) / (2 * dt);
    EXPECT_NEAR(fd_rate, expected, 1e-7) << "k=" << k;
    // The drawbar length is conserved.
    const Eigen::Vector2d hitch = hitch_position_m(s.geometry, p.x.head<2>(), p.x(kPsiT));
    EXPECT_NEAR((hitch - p.x.segment<2>(kXi)).norm(), l_i, 1e-12);
  }
}

TEST(PlantKinematicsTest, CouplingSignTractorTurningLeftSwingsTheTrailerClockwise) {
  // beta = 0, delta_i = 0, delta_t = 0.2 rad, nominal slip, v = 1 m/s:
  // psi_t' = tan(0.2) / 1.4 = 0.144792882506..., psi_i' = -(1.1 / 1.3) psi_t' = -0.122517054428...
  const VehicleGeometry g;
  State x = State::Zero();
  const Input u(0.2, 0.0);
  const Eigen::Vector2d no_bump = Eigen::Vector2d::Zero();
  for (PlantKinematics k : {PlantKinematics::kPredictionModel, PlantKinematics::kExactChain}) {
    const State xdot = plant_state_derivative(k, g, 1.0, x, u, SlipParameters{}, no_bump);
    EXPECT_NEAR(xdot(kPsiT), 0.14479288250619463, 1e-15);
    EXPECT_NEAR(xdot(kPsiI), -0.12251705442831853, 1e-15);
  }
  // The simulator agrees over a short first step.
  PlantSimulator plant(scenario_by_name("ideal"), 1);
  plant.reset(Pose2{}, 0.0);
  plant.step({0.2, 0.0}, 1e-4);
  EXPECT_LT(plant.state().x(kPsiI), 0.0);
  EXPECT_NEAR(plant.state().x(kPsiI) / 1e-4, -0.12251705442831853, 1e-4);
  // Sign of delta_i: positive turns the trailer counter-clockwise.
  const State xdot_i = plant_state_derivative(PlantKinematics::kExactChain, g, 1.0, x,
                                              Input(0.0, 0.1), SlipParameters{}, no_bump);
  EXPECT_NEAR(xdot_i(kPsiI), std::tan(0.1) / 1.3, 1e-15);
}

TEST(PlantKinematicsTest, StraightDrivingStaysOnALine) {
  for (const char* name : {"ideal", "constant-slip"}) {
    ScenarioOptions s = scenario_by_name(name);
    s.gnss_sigma_m = 0.0;
    PlantSimulator plant(s, 11);
    const double yaw = 0.3;
    plant.reset(Pose2{2.0, 1.0, yaw}, yaw);
    const State x0 = plant.state().x;
    for (int k = 0; k < 300; ++k) plant.step({0.0, 0.0}, 0.1);
    const State& x = plant.state().x;
    const Eigen::Vector2d dir(std::cos(yaw), std::sin(yaw));
    const Eigen::Vector2d nrm(-std::sin(yaw), std::cos(yaw));
    const Eigen::Vector2d dt = x.head<2>() - x0.head<2>();
    const Eigen::Vector2d di = x.segment<2>(kXi) - x0.segment<2>(kXi);
    EXPECT_NEAR(dt.dot(nrm), 0.0, 1e-9) << name;
    EXPECT_NEAR(di.dot(nrm), 0.0, 1e-9) << name;
    // Trailer on the tractor's line as well.
    EXPECT_NEAR((x.segment<2>(kXi) - x.head<2>()).dot(nrm), 0.0, 1e-9) << name;
    EXPECT_NEAR(dt.dot(dir), s.slip.initial.mu * 30.0, 1e-9) << name;
    EXPECT_NEAR(di.dot(dir), s.slip.initial.mu * 30.0, 1e-9) << name;
    EXPECT_NEAR(x(kPsiT), yaw, 1e-12) << name;
    EXPECT_NEAR(x(kPsiI), yaw, 1e-12) << name;
  }
}

/// Eq. (1) with the "-" coupling sign, written out independently of the plant.
State eq1(const State& x, const Input& u) {
  const double v = 1.0, lt = 1.4, li = 1.3, ld = 1.1;
  const double beta = x(2) - x(5);
  State d;
  d << v * std::cos(x(2)), v * std::sin(x(2)), v * std::tan(u(0)) / lt, v * std::cos(x(5)),
      v * std::sin(x(5)),
      (v / li) * std::sin(u(1) + beta) -
          (ld / li) * (v / lt) * std::tan(u(0)) * std::cos(u(1) + beta);
  return d;
}

State rk4_eq1(State x, const Input& u, double dt, int n) {
  const double h = dt / n;
  for (int i = 0; i < n; ++i) {
    const State k1 = eq1(x, u), k2 = eq1(x + h / 2 * k1, u), k3 = eq1(x + h / 2 * k2, u),
                k4 = eq1(x + h * k3, u);
    x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return x;
}

TEST(PlantKinematicsTest, IdealPlantIsTheRk4OfEquationOne) {
  PlantSimulator plant(scenario_by_name("ideal"), 9);
  plant.reset(Pose2{-5.0, 3.0, 1.0}, 0.8);
  State same = plant.state().x;  // same substeps (10 per 0.1 s)
  State fine = same;             // 100 substeps per 0.1 s
  const double max_t = deg_to_rad(35.0), max_i = deg_to_rad(25.0);
  for (int k = 0; k < 300; ++k) {
    const SteeringCommand cmd = wavy_command(3 * k);
    plant.step(cmd, 0.1);
    const Input u(std::clamp(cmd.tractor_rad, -max_t, max_t),
                  std::clamp(cmd.trailer_rad, -max_i, max_i));
    same = rk4_eq1(same, u, 0.1, 10);
    fine = rk4_eq1(fine, u, 0.1, 100);
    ASSERT_LT((plant.state().x - same).cwiseAbs().maxCoeff(), 1e-10) << "step " << k;
    EXPECT_EQ(plant.state().steer_rad, u);
  }
  EXPECT_LT((plant.state().x - fine).cwiseAbs().maxCoeff(), 1e-6);
  // The prediction model does not keep the drawbar length: the trailer drifts off the geometry.
  const State& x = plant.state().x;
  const Eigen::Vector2d geo = trailer_axle_position_m(VehicleGeometry{}, x.head<2>(), x(2), x(5));
  EXPECT_GT((geo - x.segment<2>(kXi)).norm(), 1e-3);
}

// ---------------------------------------------------------------------------------------------
// Actuators

TEST(PlantActuatorTest, FirstOrderStepResponseWhenNotRateLimited) {
  PlantSimulator plant(scenario_by_name("constant-slip"), 1);
  // 5 deg / 0.3 s = 16.7 deg/s < 30 deg/s; 3 deg / 0.6 s = 5 deg/s < 15 deg/s.
  const double a_t = deg_to_rad(5.0), a_i = deg_to_rad(3.0);
  for (int k = 0; k < 3; ++k) plant.step({a_t, a_i}, 0.1);  // t = tau_t = 0.3 s
  const double one_minus_inv_e = 1.0 - std::exp(-1.0);
  EXPECT_NEAR(plant.state().steer_rad(kDeltaT) / a_t, one_minus_inv_e, 1e-9);
  EXPECT_NEAR(plant.state().steer_rad(kDeltaT) / a_t, 0.63, 0.01);
  for (int k = 0; k < 3; ++k) plant.step({a_t, a_i}, 0.1);  // t = tau_i = 0.6 s
  EXPECT_NEAR(plant.state().steer_rad(kDeltaI) / a_i, one_minus_inv_e, 1e-9);
  for (int k = 0; k < 24; ++k) plant.step({a_t, a_i}, 0.1);  // t = 3 s = 5 tau_i
  EXPECT_NEAR(plant.state().steer_rad(kDeltaI) / a_i, 1.0 - std::exp(-5.0), 1e-9);
}

TEST(PlantActuatorTest, SlopeNeverExceedsTheRateLimit) {
  PlantSimulator plant(scenario_by_name("wet-grass"), 1);
  const double rate_t = deg_to_rad(30.0), rate_i = deg_to_rad(15.0), dt = 0.01;
  Input prev = plant.state().steer_rad;
  double max_slope_t = 0.0, max_slope_i = 0.0;
  for (int k = 0; k < 300; ++k) {
    const bool up = k < 150;
    plant.step({up ? 0.6 : -0.6, up ? 0.4 : -0.4}, dt);
    const Input now = plant.state().steer_rad;
    max_slope_t = std::max(max_slope_t, std::abs(now(0) - prev(0)) / dt);
    max_slope_i = std::max(max_slope_i, std::abs(now(1) - prev(1)) / dt);
    prev = now;
    if (k == 49) {  // t = 0.5 s, still slewing: 15 deg and 7.5 deg exactly.
      EXPECT_NEAR(now(0), deg_to_rad(15.0), 1e-12);
      EXPECT_NEAR(now(1), deg_to_rad(7.5), 1e-12);
    }
  }
  EXPECT_LE(max_slope_t, rate_t * (1 + 1e-9));
  EXPECT_LE(max_slope_i, rate_i * (1 + 1e-9));
  EXPECT_GT(max_slope_t, 0.99 * rate_t);  // the limit was actually active
  EXPECT_GT(max_slope_i, 0.99 * rate_i);
}

TEST(PlantActuatorTest, SaturatesAt35And25Degrees) {
  PlantSimulator ideal(scenario_by_name("ideal"), 1);
  ideal.step({1.0, -1.0}, 0.1);
  EXPECT_DOUBLE_EQ(ideal.state().steer_rad(kDeltaT), deg_to_rad(35.0));
  EXPECT_DOUBLE_EQ(ideal.state().steer_rad(kDeltaI), deg_to_rad(-25.0));

  PlantSimulator wet(scenario_by_name("wet-grass"), 1);
  for (int k = 0; k < 300; ++k) {
    wet.step({2.0, 2.0}, 0.1);
    ASSERT_LE(wet.state().steer_rad(kDeltaT), deg_to_rad(35.0) + 1e-15);
    ASSERT_LE(wet.state().steer_rad(kDeltaI), deg_to_rad(25.0) + 1e-15);
  }
  EXPECT_NEAR(wet.state().steer_rad(kDeltaT), deg_to_rad(35.0), 1e-9);
  EXPECT_NEAR(wet.state().steer_rad(kDeltaI), deg_to_rad(25.0), 1e-9);
}

TEST(PlantActuatorTest, NonFiniteCommandHoldsTheAngle) {
  for (const char* name : {"ideal", "wet-grass"}) {
    PlantSimulator plant(scenario_by_name(name), 1);
    for (int k = 0; k < 20; ++k) plant.step({0.2, 0.1}, 0.1);
    const Input held = plant.state().steer_rad;
    for (int k = 0; k < 50; ++k) {
      plant.step({kNaN, kNaN}, 0.1);
      ASSERT_EQ(plant.state().steer_rad, held) << name;
      plant.step({kInf, -kInf}, 0.1);
      ASSERT_EQ(plant.state().steer_rad, held) << name;
      ASSERT_TRUE(all_finite(plant.state())) << name;
    }
    // One non-finite component holds only that actuator.
    plant.step({kNaN, 0.0}, 0.1);
    EXPECT_EQ(plant.state().steer_rad(kDeltaT), held(kDeltaT)) << name;
    EXPECT_LT(std::abs(plant.state().steer_rad(kDeltaI)), std::abs(held(kDeltaI))) << name;
    const PlantMeasurement m = plant.measure();
    EXPECT_TRUE(m.tractor_position_m.allFinite() && m.trailer_position_m.allFinite() &&
                m.steer_rad.allFinite() && std::isfinite(m.tractor_yaw_rad) &&
                std::isfinite(m.trailer_yaw_rad));
    // A non-positive or non-finite dt is ignored.
    const PlantState before = plant.state();
    plant.step({0.3, 0.3}, kNaN);
    plant.step({0.3, 0.3}, 0.0);
    plant.step({0.3, 0.3}, -0.1);
    EXPECT_TRUE(bit_identical(plant.state(), before));
  }
}

TEST(PlantTest, SetSpeedReplacesTheScenarioSpeedAndZeroIsStandstill) {
  const ScenarioOptions wet = scenario_by_name("wet-grass");  // bumps, slip drift, actuator lag
  PlantSimulator a(wet, 9), b(wet, 9);
  EXPECT_EQ(a.speed_mps(), wet.speed_mps);
  // Setting the scenario's own speed changes nothing, bit for bit.
  b.set_speed_mps(wet.speed_mps);
  for (int k = 0; k < 100; ++k) {
    a.step(wavy_command(k), 0.1);
    b.step(wavy_command(k), 0.1);
    ASSERT_TRUE(bit_identical(a.state(), b.state())) << "step " << k;
  }
  // Negative and non-finite speeds are ignored.
  for (const double bad : {-0.5, kNaN, kInf, -kInf}) {
    a.set_speed_mps(bad);
    EXPECT_EQ(a.speed_mps(), wet.speed_mps) << bad;
  }
  // Standstill: the pose freezes (bumps included) while the actuators still follow the command.
  a.set_speed_mps(0.0);
  EXPECT_EQ(a.speed_mps(), 0.0);
  const State parked = a.state().x;
  const Input steer_before = a.state().steer_rad;
  const double time_before = a.state().time_s;
  for (int k = 0; k < 50; ++k) a.step({0.3, -0.2}, 0.1);
  EXPECT_EQ(a.state().x, parked);
  EXPECT_GT(std::abs(a.state().steer_rad(kDeltaT) - steer_before(kDeltaT)), 0.05);
  EXPECT_NEAR(a.state().time_s, time_before + 5.0, 1e-9);
  EXPECT_TRUE(all_finite(a.state()));
  // reset() keeps the speed (an input, like the command).
  a.reset(Pose2{}, 0.0);
  EXPECT_EQ(a.speed_mps(), 0.0);

  // Twice the speed drives twice as far on a straight line.
  ScenarioOptions ideal = scenario_by_name("ideal");
  ideal.gnss_sigma_m = 0.0;
  PlantSimulator fast(ideal, 3);
  fast.set_speed_mps(2.0 * ideal.speed_mps);
  for (int k = 0; k < 100; ++k) fast.step({0.0, 0.0}, 0.1);
  EXPECT_NEAR(fast.state().x(kXt), 2.0 * ideal.speed_mps * ideal.slip.initial.mu * 10.0, 1e-9);
  EXPECT_NEAR(fast.state().x(kYt), 0.0, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Slip drift and bumps

TEST(PlantProcessTest, WetGrassSlipDriftsButStaysInBounds) {
  const ScenarioOptions wet = scenario_by_name("wet-grass");
  PlantSimulator plant(wet, 42);
  std::vector<double> mu, kappa, eta, bump_t, bump_i;
  for (int k = 0; k < 20000; ++k) {  // 2000 s = 100 reversion times
    plant.step(wavy_command(k), 0.1);
    const PlantState& s = plant.state();
    for (double p : {s.slip.mu, s.slip.kappa, s.slip.eta}) {
      ASSERT_GE(p, 0.5);
      ASSERT_LE(p, 1.2);
    }
    mu.push_back(s.slip.mu);
    kappa.push_back(s.slip.kappa);
    eta.push_back(s.slip.eta);
    bump_t.push_back(s.bump_yaw_rate_radps(0));
    bump_i.push_back(s.bump_yaw_rate_radps(1));
  }
  // Stationary std sigma sqrt(T / 2) = 0.01 sqrt(10) = 0.0316; 100 correlation times give a
  // sample std within about +-30 %.
  const double stationary = 0.01 * std::sqrt(10.0);
  const std::vector<std::pair<std::vector<double>*, double>> params = {
      {&mu, 0.90}, {&kappa, 0.85}, {&eta, 0.85}};
  for (const auto& [series, mean] : params) {
    const Stats st = stats(*series);
    EXPECT_GT(st.std, 0.5 * stationary);
    EXPECT_LT(st.std, 1.5 * stationary);
    EXPECT_NEAR(st.mean, mean, 0.03);
    double max_dev = 0.0;
    for (double p : *series) max_dev = std::max(max_dev, std::abs(p - mean));
    EXPECT_GT(max_dev, 0.03);
  }
  // Bumps: stationary std 0.01 rad/s, 4000 correlation times.
  EXPECT_NEAR(stats(bump_t).std, 0.01, 0.001);
  EXPECT_NEAR(stats(bump_i).std, 0.01, 0.001);
  EXPECT_NEAR(stats(bump_t).mean, 0.0, 0.002);
}

TEST(PlantProcessTest, SlipIsClampedToItsBounds) {
  ScenarioOptions wild = scenario_by_name("wet-grass");
  wild.slip.sigma_per_sqrt_s = 0.5;  // stationary std 1.6: hits both bounds
  PlantSimulator plant(wild, 8);
  double lo = 1.0, hi = 1.0;
  for (int k = 0; k < 5000; ++k) {
    plant.step({0.0, 0.0}, 0.1);
    const double mu = plant.state().slip.mu;
    ASSERT_GE(mu, 0.5);
    ASSERT_LE(mu, 1.2);
    lo = std::min(lo, mu);
    hi = std::max(hi, mu);
    ASSERT_TRUE(all_finite(plant.state()));
  }
  EXPECT_EQ(lo, 0.5);
  EXPECT_EQ(hi, 1.2);
}

TEST(PlantProcessTest, ConstantSlipAndIdealHaveNoDriftAndNoBumps) {
  for (const char* name : {"ideal", "constant-slip"}) {
    PlantSimulator plant(scenario_by_name(name), 3);
    const SlipParameters init = plant.scenario().slip.initial;
    for (int k = 0; k < 1000; ++k) plant.step(wavy_command(k), 0.1);
    EXPECT_EQ(plant.state().slip.mu, init.mu) << name;
    EXPECT_EQ(plant.state().slip.kappa, init.kappa) << name;
    EXPECT_EQ(plant.state().slip.eta, init.eta) << name;
    EXPECT_EQ(plant.state().bump_yaw_rate_radps, Eigen::Vector2d::Zero()) << name;
  }
}

// ---------------------------------------------------------------------------------------------
// Sensors

TEST(PlantSensorTest, NoiseStatisticsMatchTheScenario) {
  const ScenarioOptions wet = scenario_by_name("wet-grass");
  PlantSimulator plant(wet, 17);
  plant.reset(Pose2{4.0, 5.0, 0.2}, 0.1);
  for (int k = 0; k < 20; ++k) plant.step({0.1, -0.05}, 0.1);
  const PlantState truth = plant.state();
  constexpr int kDraws = 5000;
  std::vector<std::vector<double>> err(8, std::vector<double>(kDraws));
  for (int k = 0; k < kDraws; ++k) {
    const PlantMeasurement m = plant.measure();
    ASSERT_EQ(m.time_s, truth.time_s);
    err[0][k] = m.tractor_position_m(0) - truth.x(kXt);
    err[1][k] = m.tractor_position_m(1) - truth.x(kYt);
    err[2][k] = m.trailer_position_m(0) - truth.x(kXi);
    err[3][k] = m.trailer_position_m(1) - truth.x(kYi);
    err[4][k] = m.tractor_yaw_rad - truth.x(kPsiT);
    err[5][k] = m.trailer_yaw_rad - truth.x(kPsiI);
    err[6][k] = m.steer_rad(kDeltaT) - truth.steer_rad(kDeltaT);
    err[7][k] = m.steer_rad(kDeltaI) - truth.steer_rad(kDeltaI);
  }
  const double sigma[8] = {
      0.02, 0.02, 0.02, 0.02, deg_to_rad(1.0), deg_to_rad(1.0), deg_to_rad(0.1), deg_to_rad(0.1)};
  const double bias[8] = {0, 0, 0, 0, 0, 0, deg_to_rad(0.3), deg_to_rad(-0.2)};
  for (int c = 0; c < 8; ++c) {
    const Stats st = stats(err[c]);
    EXPECT_NEAR(st.std, sigma[c], 0.1 * sigma[c]) << "channel " << c;
    EXPECT_NEAR(st.mean, bias[c], 4.0 * sigma[c] / std::sqrt(kDraws)) << "channel " << c;
  }
}

TEST(PlantSensorTest, IdealMeasurementsAreExact) {
  PlantSimulator plant(scenario_by_name("ideal"), 1);
  plant.reset(Pose2{1.0, 1.0, 0.5}, 0.3);
  for (int k = 0; k < 30; ++k) plant.step(wavy_command(k), 0.1);
  const PlantMeasurement m = plant.measure();
  const PlantState& s = plant.state();
  EXPECT_EQ(m.tractor_position_m, s.x.head<2>());
  EXPECT_EQ(m.trailer_position_m, s.x.segment<2>(kXi));
  EXPECT_EQ(m.tractor_yaw_rad, s.x(kPsiT));
  EXPECT_EQ(m.trailer_yaw_rad, s.x(kPsiI));
  EXPECT_EQ(m.steer_rad, s.steer_rad);
  EXPECT_EQ(m.time_s, s.time_s);
}

TEST(PlantTest, SubstepsCoverAnyStepLength) {
  // 0.1 s in one call (10 substeps) equals ten calls of 0.01 s for an ideal plant (same
  // substeps, same piecewise-constant command).
  PlantSimulator a(scenario_by_name("ideal"), 1), b(scenario_by_name("ideal"), 1);
  a.step({0.3, 0.2}, 0.1);
  for (int k = 0; k < 10; ++k) b.step({0.3, 0.2}, 0.01);
  EXPECT_LT((a.state().x - b.state().x).cwiseAbs().maxCoeff(), 1e-14);
  // A step that is not a multiple of the substep still advances time exactly.
  PlantSimulator c(scenario_by_name("wet-grass"), 1);
  c.step({0.3, 0.2}, 0.0234);
  EXPECT_EQ(c.state().time_s, 0.0234);
  EXPECT_TRUE(all_finite(c.state()));
}

}  // namespace
}  // namespace hitch::control

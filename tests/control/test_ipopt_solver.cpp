// The Ipopt backend on the agents' OCPs: feasibility, optimality, warm start, Hessian modes,
// failure reporting and serialisation across threads.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "hitch/control/ocp/agent_ocps.hpp"
#include "hitch/control/solvers/ipopt_solver.hpp"

namespace hitch::control {
namespace {

/// The default prediction model: six states, as the data below. (The solver tests use the
/// paper's weights, eq. 11.)
PredictionModelOptions six_states() { return PredictionModelOptions{}; }

/// With the actuators' lag states.
PredictionModelOptions with_lag() {
  PredictionModelOptions m;
  m.actuator_lag = true;
  return m;
}

/// Straight reference along +x at y = 0, both bodies; the vehicle starts 0.5 m to the left.
OcpData straight_line_data(const OcpDefinition& def, double y0) {
  OcpData d = OcpData::allocate(def);
  const int n = def.horizon_steps;
  d.x0 << 0.0, y0, 0.0, -2.4, y0, 0.0;
  for (int k = 0; k <= n; ++k) {
    d.state_ref.col(k) << 0.1 * k + 0.0, 0.0, 0.0, 0.1 * k - 2.4, 0.0, 0.0;
  }
  return d;
}

double max_defect(const OcpDefinition& def, const OcpData& data, const OcpSolution& s) {
  double worst = (s.x.col(0) - data.x0).cwiseAbs().maxCoeff();
  Eigen::VectorXd next(def.nx());
  for (int k = 0; k < def.horizon_steps; ++k) {
    def.model->step(s.x.col(k).data(), s.u.col(k).data(), data.stage_params.col(k).data(),
                    data.model, next.data());
    worst = std::max(worst, (next - s.x.col(k + 1)).cwiseAbs().maxCoeff());
  }
  return worst;
}

/// Cost of the trajectory obtained by simulating inputs u from x0 (always feasible).
double rollout_cost(const OcpDefinition& def, const OcpData& data, const Eigen::MatrixXd& u) {
  Eigen::MatrixXd x(def.nx(), def.horizon_steps + 1);
  x.col(0) = data.x0;
  for (int k = 0; k < def.horizon_steps; ++k) {
    def.model->step(x.col(k).data(), u.col(k).data(), data.stage_params.col(k).data(), data.model,
                    x.col(k + 1).data());
  }
  return ocp_cost(def, data, x, u);
}

TEST(IpoptSolver, CentralizedSolutionIsFeasibleAndLocallyOptimal) {
  const OcpDefinition def = make_centralized_ocp({}, six_states(), paper_weights(), {});
  IpoptSolver solver(def, {});
  const OcpData data = straight_line_data(def, 0.5);
  OcpSolution s = OcpSolution::allocate(def);
  const SolveResult r = solver.solve(data, s);
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.detail;
  EXPECT_LT(max_defect(def, data, s), 1e-8);
  EXPECT_TRUE((s.u.array() <= def.input_max.replicate(1, def.horizon_steps).array() + 1e-9).all());
  EXPECT_TRUE((s.u.array() >= def.input_min.replicate(1, def.horizon_steps).array() - 1e-9).all());
  // Steers right (negative delta_t) to come back to y = 0 from the left.
  EXPECT_LT(s.u(0, 0), 0.0);
  const double best = rollout_cost(def, data, s.u);
  EXPECT_NEAR(best, r.cost, 1e-6 * std::max(1.0, best));
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::MatrixXd u = s.u + 0.01 * Eigen::MatrixXd::Random(def.nu(), def.horizon_steps);
    u = u.cwiseMax(def.input_min.replicate(1, def.horizon_steps))
            .cwiseMin(def.input_max.replicate(1, def.horizon_steps));
    EXPECT_GE(rollout_cost(def, data, u), best - 1e-9);
  }
}

TEST(IpoptSolver, ExactAndGaussNewtonHessiansReachTheSameOptimum) {
  const OcpDefinition def = make_centralized_ocp({}, six_states(), paper_weights(), {});
  IpoptOptions gn;
  gn.hessian = HessianMode::kGaussNewton;
  gn.max_iterations = 300;
  IpoptSolver exact_solver(def, {});
  IpoptSolver gn_solver(def, gn);
  const OcpData data = straight_line_data(def, 1.0);
  OcpSolution a = OcpSolution::allocate(def), b = OcpSolution::allocate(def);
  ASSERT_TRUE(solve_succeeded(exact_solver.solve(data, a).status));
  ASSERT_TRUE(solve_succeeded(gn_solver.solve(data, b).status));
  EXPECT_LT((a.u - b.u).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(IpoptSolver, ActiveBoundIsRespectedWithPositiveMultiplier) {
  const OcpDefinition def = make_centralized_ocp({}, six_states(), paper_weights(), {});
  IpoptSolver solver(def, {});
  const OcpData data = straight_line_data(def, -3.0);  // far right: hard left turn
  OcpSolution s = OcpSolution::allocate(def);
  ASSERT_TRUE(solve_succeeded(solver.solve(data, s).status));
  EXPECT_NEAR(s.u(0, 0), def.input_max(0), 1e-6);
  EXPECT_GT(s.bound_upper(0, 0), 1e-3);
}

TEST(IpoptSolver, WarmStartFromShiftedSolutionNeedsFewerIterations) {
  const OcpDefinition def = make_centralized_ocp({}, six_states(), paper_weights(), {});
  IpoptSolver warm_solver(def, {});
  IpoptOptions cold_options;
  cold_options.warm_start = false;
  IpoptSolver cold_solver(def, cold_options);
  OcpData data = straight_line_data(def, 0.3);
  OcpSolution s = OcpSolution::allocate(def);
  ASSERT_TRUE(solve_succeeded(warm_solver.solve(data, s).status));
  // Next sample: the plant moved along the plan; reference moves 0.1 m.
  data.x0 = s.x.col(1);
  data.state_ref.row(0).array() += 0.1;
  data.state_ref.row(3).array() += 0.1;
  s.shift(def, data);
  OcpSolution cold = OcpSolution::allocate(def);
  const SolveResult rc = cold_solver.solve(data, cold);
  const SolveResult rw = warm_solver.solve(data, s);
  ASSERT_TRUE(solve_succeeded(rw.status));
  ASSERT_TRUE(solve_succeeded(rc.status));
  EXPECT_LT(rw.iterations, rc.iterations);
  EXPECT_LE(rw.iterations, 4);
  EXPECT_LT((s.u - cold.u).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(IpoptSolver, IterationLimitIsReportedAndLeavesThePlanUntouched) {
  const OcpDefinition def = make_centralized_ocp({}, six_states(), paper_weights(), {});
  IpoptOptions o;
  o.max_iterations = 1;
  o.warm_start = false;
  IpoptSolver solver(def, o);
  const OcpData data = straight_line_data(def, 2.0);
  OcpSolution s = OcpSolution::allocate(def);
  s.initialize_by_rollout(def, data);
  s.u.setConstant(0.05);
  const Eigen::MatrixXd before = s.u;
  const SolveResult r = solver.solve(data, s);
  EXPECT_EQ(r.status, SolveStatus::kMaxIterations);
  EXPECT_FALSE(solve_succeeded(r.status));
  EXPECT_EQ(s.u, before);
}

TEST(IpoptSolver, NonFiniteDataIsRejectedWithoutSolving) {
  const OcpDefinition def = make_centralized_ocp({}, six_states(), paper_weights(), {});
  IpoptSolver solver(def, {});
  OcpData data = straight_line_data(def, 0.0);
  data.x0(2) = std::nan("");
  OcpSolution s = OcpSolution::allocate(def);
  EXPECT_EQ(solver.solve(data, s).status, SolveStatus::kInvalidInput);
  data.x0(2) = 0.0;
  data.model.slip.mu = INFINITY;
  EXPECT_EQ(solver.solve(data, s).status, SolveStatus::kInvalidInput);
}

TEST(IpoptSolver, EveryAgentOcpSolves) {
  const HorizonOptions h;
  const NmpcWeights w;
  const SteeringLimits l;
  for (const PredictionModelOptions& m : {six_states(), with_lag()}) {
    for (const OcpDefinition& def :
         {make_decentralized_tractor_ocp(h, m, w, l), make_decentralized_trailer_ocp(h, m, w, l),
          make_distributed_tractor_ocp(h, m, w, l), make_distributed_trailer_ocp(h, m, w, l)}) {
      IpoptSolver solver(def, {});
      OcpData data = OcpData::allocate(def);
      data.x0.setZero();
      data.x0(1) = 0.4;  // lateral offset of the first body in every agent's state
      for (int k = 0; k <= def.horizon_steps; ++k) data.state_ref(0, k) = 0.1 * k;
      OcpSolution s = OcpSolution::allocate(def);
      const SolveResult r = solver.solve(data, s);
      EXPECT_EQ(r.status, SolveStatus::kConverged) << "nx=" << def.nx();
      EXPECT_LT(max_defect(def, data, s), 1e-8);
    }
  }
}

TEST(IpoptSolver, ConcurrentSolvesFromTwoThreadsAreSerialised) {
  // Without the process-wide lock this crashes inside MUMPS or prints MPI_ABORT (which ctest
  // turns into a failure through FAIL_REGULAR_EXPRESSION).
  const OcpDefinition def = make_centralized_ocp({}, six_states(), paper_weights(), {});
  auto work = [&def](double y0, int* ok) {
    IpoptSolver solver(def, {});
    const OcpData data = straight_line_data(def, y0);
    for (int i = 0; i < 15; ++i) {
      OcpSolution s = OcpSolution::allocate(def);
      if (solve_succeeded(solver.solve(data, s).status)) ++*ok;
    }
  };
  int ok1 = 0, ok2 = 0;
  std::thread t1(work, 0.5, &ok1), t2(work, -0.5, &ok2);
  t1.join();
  t2.join();
  EXPECT_EQ(ok1, 15);
  EXPECT_EQ(ok2, 15);
}

}  // namespace
}  // namespace hitch::control

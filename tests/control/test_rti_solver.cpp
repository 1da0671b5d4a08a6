// The real-time iteration: its QP (Riccati active set and condensed BoxQp) against Ipopt on
// random LQ problems and on linearisations of the five agents' OCPs, the RTI iterated to
// convergence against the Ipopt NLP solution, and its failure statuses.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <tuple>

#include "hitch/control/ocp/agent_ocps.hpp"
#include "hitch/control/solvers/ipopt_solver.hpp"
#include "hitch/control/solvers/rti_solver.hpp"
#include "solvers/condensed_qp.hpp"
#include "solvers/riccati_qp.hpp"
#include "support/invalid_argument.hpp"
#include "support/ipopt_dense_qp.hpp"

namespace hitch::control {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// The condensed QP of `lq` built the slow, obvious way (impulse responses), independent of
/// the recursions under test: z = dU, H = G'QG + R, g = G'(Q d + q) + r.
template <int NX, int NU>
void dense_qp(const detail::LqProblem<NX, NU>& lq, Eigen::MatrixXd& h, Eigen::VectorXd& g,
              Eigen::VectorXd& lower, Eigen::VectorXd& upper) {
  const int n = lq.horizon, nz = n * NU;
  // Free response d and impulse responses G (column per input component).
  std::vector<Eigen::VectorXd> d(n + 1);
  d[0] = lq.dx0;
  for (int k = 0; k < n; ++k) d[k + 1] = lq.a[k] * d[k] + lq.c[k];
  std::vector<Eigen::MatrixXd> gk(n + 1, Eigen::MatrixXd::Zero(NX, nz));
  for (int k = 0; k < n; ++k) {
    gk[k + 1] = lq.a[k] * gk[k];
    gk[k + 1].middleCols(k * NU, NU) += lq.b[k];
  }
  h = Eigen::MatrixXd::Zero(nz, nz);
  g = Eigen::VectorXd::Zero(nz);
  for (int k = 0; k <= n; ++k) {
    const Eigen::VectorXd w =
        k < n ? Eigen::VectorXd(lq.state_hessian) : Eigen::VectorXd(lq.terminal_hessian);
    h += gk[k].transpose() * w.asDiagonal() * gk[k];
    g += gk[k].transpose() * (w.asDiagonal() * d[k] + lq.q[k]);
  }
  lower.resize(nz);
  upper.resize(nz);
  for (int k = 0; k < n; ++k) {
    h.block<NU, NU>(k * NU, k * NU) += Eigen::MatrixXd(lq.input_hessian.asDiagonal());
    g.segment<NU>(k * NU) += lq.r[k];
    lower.segment<NU>(k * NU) = lq.lower[k];
    upper.segment<NU>(k * NU) = lq.upper[k];
  }
}

template <int NX, int NU>
detail::LqProblem<NX, NU> random_lq(int n, std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  auto randn = [&] { return normal(rng); };
  detail::LqProblem<NX, NU> lq(n);
  for (int i = 0; i < NX; ++i) {
    lq.state_hessian(i) = uniform(rng) < 0.3 ? 0.0 : 10.0 * uniform(rng);
    lq.terminal_hessian(i) = 10.0 * uniform(rng);
  }
  for (int j = 0; j < NU; ++j) lq.input_hessian(j) = 0.1 + uniform(rng);
  for (int k = 0; k < n; ++k) {
    lq.a[k] = Eigen::Matrix<double, NX, NX>::Identity() +
              0.1 * Eigen::Matrix<double, NX, NX>::NullaryExpr(randn);
    lq.b[k] = Eigen::Matrix<double, NX, NU>::NullaryExpr(randn) * 0.3;
    lq.c[k] = Eigen::Matrix<double, NX, 1>::NullaryExpr(randn) * 0.05;
    lq.r[k] = Eigen::Matrix<double, NU, 1>::NullaryExpr(randn);
    for (int j = 0; j < NU; ++j) {
      const double kind = uniform(rng);
      lq.lower[k](j) = kind < 0.1 ? -kInf : -0.2 - 0.5 * uniform(rng);
      lq.upper[k](j) = kind > 0.9 ? kInf : 0.2 + 0.5 * uniform(rng);
    }
  }
  for (int k = 0; k <= n; ++k) lq.q[k] = Eigen::Matrix<double, NX, 1>::NullaryExpr(randn) * 3.0;
  lq.dx0 = Eigen::Matrix<double, NX, 1>::NullaryExpr(randn);
  return lq;
}

/// Solves `lq` with both QP methods and Ipopt; expects all three to agree to `tol`. Returns
/// the number of active bounds at the solution.
template <int NX, int NU>
int expect_qps_agree(const detail::LqProblem<NX, NU>& lq, double tol) {
  detail::RiccatiQp<NX, NU> riccati(lq.horizon, 200);
  detail::CondensedQp<NX, NU> condensed(lq.horizon, 200);
  EXPECT_EQ(riccati.prepare(lq), SolveStatus::kConverged);
  EXPECT_EQ(condensed.prepare(lq), SolveStatus::kConverged);
  detail::LqSummary sr, sc;
  EXPECT_EQ(riccati.solve(lq, sr), SolveStatus::kConverged);
  EXPECT_EQ(condensed.solve(lq, sc), SolveStatus::kConverged);
  Eigen::MatrixXd h;
  Eigen::VectorXd g, lo, hi, z;
  dense_qp(lq, h, g, lo, hi);
  EXPECT_TRUE(testing::ipopt_dense_qp(h, g, lo, hi, z));
  double worst_ipopt = 0.0, worst_methods = 0.0, worst_states = 0.0;
  for (int k = 0; k < lq.horizon; ++k) {
    const auto& a = riccati.solution();
    const auto& b = condensed.solution();
    worst_ipopt = std::max(worst_ipopt, (a.du[k] - z.segment<NU>(k * NU)).cwiseAbs().maxCoeff());
    worst_methods = std::max(worst_methods, (a.du[k] - b.du[k]).cwiseAbs().maxCoeff());
    worst_states = std::max(worst_states, (a.dx[k + 1] - b.dx[k + 1]).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst_ipopt, tol);
  EXPECT_LT(worst_methods, 1e-8);
  EXPECT_LT(worst_states, 1e-7);
  EXPECT_EQ(sr.active_count, sc.active_count);
  return sr.active_count;
}

TEST(RtiQp, BothMethodsMatchIpoptOnRandomLqProblems) {
  std::mt19937 rng(7);
  int active = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const int n = 5 + 5 * (trial % 4);
    active += expect_qps_agree(random_lq<6, 2>(n, rng), 1e-6);
    active += expect_qps_agree(random_lq<3, 1>(n, rng), 1e-6);
    active += expect_qps_agree(random_lq<4, 1>(n, rng), 1e-6);
  }
  EXPECT_GT(active, 20);  // the bounds matter in these problems
}

/// Straight reference along +x; the full state starts `offset_m` to the left of it.
enum class Agent { kCentralized, kTractor, kTrailer, kCooperative, kIndependent };
struct AgentCase {
  std::string name;
  Agent agent;
  OcpDefinition def;
};

/// The five agents with the default model (steered axle), with its actuator lag states, and with
/// the paper's (eq. 1).
std::vector<AgentCase> agent_cases() {
  const HorizonOptions h;
  const SteeringLimits l;
  std::vector<AgentCase> cases;
  PredictionModelOptions paper;
  paper.kinematics = PredictionKinematics::kPaper;
  PredictionModelOptions lag;
  lag.actuator_lag = true;
  for (const auto& [label, m, w] :
       {std::tuple{std::string(""), PredictionModelOptions{}, NmpcWeights{}},
        std::tuple{std::string(" (lag)"), lag, NmpcWeights{}},
        std::tuple{std::string(" (paper)"), paper, paper_weights()}}) {
    cases.push_back({"centralized" + label, Agent::kCentralized, make_centralized_ocp(h, m, w, l)});
    cases.push_back({"decentralized-tractor" + label, Agent::kTractor,
                     make_decentralized_tractor_ocp(h, m, w, l)});
    cases.push_back({"decentralized-trailer" + label, Agent::kTrailer,
                     make_decentralized_trailer_ocp(h, m, w, l)});
    cases.push_back({"distributed-tractor" + label, Agent::kCooperative,
                     make_distributed_tractor_ocp(h, m, w, l)});
    cases.push_back({"distributed-trailer" + label, Agent::kIndependent,
                     make_distributed_trailer_ocp(h, m, w, l)});
  }
  return cases;
}

/// The agent's kinematic states of the full state `x` (lag states, if any, stay 0).
void fill_kinematic(Agent agent, const Eigen::Matrix<double, 6, 1>& x,
                    Eigen::Ref<Eigen::VectorXd> out) {
  out.setZero();
  switch (agent) {
    case Agent::kCentralized:
    case Agent::kCooperative: out.head<6>() = x; break;
    case Agent::kTractor: out.head<3>() = x.head<3>(); break;
    case Agent::kTrailer: out.head<3>() = x.segment<3>(3); break;
    case Agent::kIndependent: out.head<4>() << x.segment<3>(3), x(2); break;
  }
}

OcpData straight_data(const AgentCase& c, double offset_m) {
  const OcpDefinition& def = c.def;
  OcpData d = OcpData::allocate(def);
  const int n = def.horizon_steps;
  Eigen::Matrix<double, 6, 1> full;
  full << 0.0, offset_m, 0.05, -2.4, offset_m, 0.0;
  for (int k = 0; k <= n; ++k) {
    Eigen::Matrix<double, 6, 1> r;
    r << 0.1 * k, 0.0, 0.0, 0.1 * k - 2.4, 0.0, 0.0;
    fill_kinematic(c.agent, r, d.state_ref.col(k));
  }
  fill_kinematic(c.agent, full, d.x0);
  d.stage_params.setZero();  // the other agent's plan at 0
  if (c.agent == Agent::kTrailer) d.stage_params.setConstant(full(2));  // psi_t held
  d.model.slip = {0.9, 0.85, 0.9};
  return d;
}

/// Linearises `def` around a rollout of u = ubar (the first RTI's linearisation point).
template <int NX, int NU>
detail::LqProblem<NX, NU> linearise(const OcpDefinition& def, const OcpData& data,
                                    const Eigen::MatrixXd& ubar) {
  const int n = def.horizon_steps;
  detail::LqProblem<NX, NU> lq(n);
  lq.state_hessian = 2.0 * def.state_weight;
  lq.terminal_hessian = 2.0 * def.terminal_weight;
  lq.input_hessian = 2.0 * def.input_weight;
  Eigen::MatrixXd x(NX, n + 1);
  x.col(0) = data.x0;
  for (int k = 0; k < n; ++k) {
    def.model->step(x.col(k).data(), ubar.col(k).data(), data.stage_params.col(k).data(),
                    data.model, x.col(k + 1).data());
  }
  // A small initial deviation, as at feedback time.
  lq.dx0 = Eigen::Matrix<double, NX, 1>::Constant(0.02);
  Eigen::Matrix<double, NX, 1> next;
  for (int k = 0; k < n; ++k) {
    def.model->step_with_jacobians(x.col(k).data(), ubar.col(k).data(),
                                   data.stage_params.col(k).data(), data.model, next.data(),
                                   lq.a[k].data(), lq.b[k].data());
    lq.c[k] = next - x.col(k + 1);
    lq.r[k] = lq.input_hessian.cwiseProduct(ubar.col(k) - data.input_ref.col(k));
    lq.lower[k] = def.input_min - ubar.col(k);
    lq.upper[k] = def.input_max - ubar.col(k);
  }
  for (int k = 0; k <= n; ++k) {
    const auto& w = k < n ? lq.state_hessian : lq.terminal_hessian;
    lq.q[k] = w.cwiseProduct(x.col(k) - data.state_ref.col(k));
  }
  return lq;
}

template <int NX, int NU>
int check_linearisation(const AgentCase& c, double offset_m) {
  const OcpData data = straight_data(c, offset_m);
  const Eigen::MatrixXd ubar = Eigen::MatrixXd::Constant(NU, c.def.horizon_steps, 0.05);
  return expect_qps_agree(linearise<NX, NU>(c.def, data, ubar), 1e-6);
}

TEST(RtiQp, BothMethodsMatchIpoptOnLinearisationsOfEveryAgent) {
  int active = 0;
  for (const AgentCase& c : agent_cases()) {
    SCOPED_TRACE(c.name);
    for (double offset_m : {0.3, 3.0}) {  // 3 m saturates the steering at first
      const int nx = c.def.nx(), nu = c.def.nu();
      if (nx == 6 && nu == 2) active += check_linearisation<6, 2>(c, offset_m);
      if (nx == 3) active += check_linearisation<3, 1>(c, offset_m);
      if (nx == 6 && nu == 1) active += check_linearisation<6, 1>(c, offset_m);
      if (nx == 4) active += check_linearisation<4, 1>(c, offset_m);
      if (nx == 8 && nu == 2) active += check_linearisation<8, 2>(c, offset_m);
      if (nx == 8 && nu == 1) active += check_linearisation<8, 1>(c, offset_m);
    }
  }
  EXPECT_GT(active, 5);
}

TEST(RtiSolver, IteratedToConvergenceReachesTheIpoptOptimumForEveryAgent) {
  for (const RtiQpMethod method : {RtiQpMethod::kRiccati, RtiQpMethod::kCondensed}) {
    for (const AgentCase& c : agent_cases()) {
      SCOPED_TRACE(std::string(c.name) + " " + std::string(to_string(method)));
      const OcpData data = straight_data(c, 1.0);
      IpoptSolver ipopt(c.def, {});
      OcpSolution reference = OcpSolution::allocate(c.def);
      ASSERT_TRUE(solve_succeeded(ipopt.solve(data, reference).status));

      RtiOptions options;
      options.qp = method;
      auto rti = make_rti_solver(c.def, options);
      OcpSolution plan = OcpSolution::allocate(c.def);
      for (int it = 0; it < 30; ++it) {  // Gauss-Newton SQP without shifting
        ASSERT_EQ(rti->solve(data, plan).status, SolveStatus::kConverged) << "iteration " << it;
      }
      // Inputs to 5e-6 rad: the centralized trailer input costs 500 times less than the
      // tractor's, so Ipopt's KKT tolerance (1e-8) pins it down less tightly (1.6e-6 rad here;
      // the RTI no longer moves between iterations 30 and 60).
      EXPECT_LT((plan.u - reference.u).cwiseAbs().maxCoeff(), 5e-6);
      EXPECT_LT((plan.x - reference.x).cwiseAbs().maxCoeff(), 1e-6);
    }
  }
}

/// The centralized agent with the default model.
AgentCase centralized_case() { return agent_cases().front(); }

TEST(RtiSolver, PrepareThenFeedbackEqualsSolve) {
  const AgentCase ce = centralized_case();
  const OcpDefinition& def = ce.def;
  const OcpData data = straight_data(ce, 0.5);
  auto a = make_rti_solver(def, {});
  auto b = make_rti_solver(def, {});
  OcpSolution pa = OcpSolution::allocate(def), pb = OcpSolution::allocate(def);
  ASSERT_EQ(a->solve(data, pa).status, SolveStatus::kConverged);
  OcpData guess = data;
  guess.x0(1) += 0.3;  // prepare() only uses x0 for the cold-start rollout ...
  ASSERT_EQ(b->prepare(data, pb).status, SolveStatus::kConverged);
  ASSERT_EQ(b->feedback(data, pb).status, SolveStatus::kConverged);
  EXPECT_LT((pa.u - pb.u).cwiseAbs().maxCoeff(), 1e-12);
  // ... and the feedback always starts the plan at the estimate it is given.
  auto c = make_rti_solver(def, {});
  OcpSolution pc = OcpSolution::allocate(def);
  ASSERT_EQ(c->prepare(guess, pc).status, SolveStatus::kConverged);
  ASSERT_EQ(c->feedback(data, pc).status, SolveStatus::kConverged);
  EXPECT_LT((pc.x.col(0) - data.x0).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(RtiSolver, FailuresAreStatusesAndLeaveThePlanUntouched) {
  const AgentCase ce = centralized_case();
  const OcpDefinition& def = ce.def;
  OcpData data = straight_data(ce, 3.0);
  auto rti = make_rti_solver(def, {});
  OcpSolution plan = OcpSolution::allocate(def);
  ASSERT_EQ(rti->solve(data, plan).status, SolveStatus::kConverged);
  const OcpSolution before = plan;

  EXPECT_EQ(rti->feedback(data, plan).status, SolveStatus::kNumericalFailure);  // no prepare
  ASSERT_EQ(rti->prepare(data, plan).status, SolveStatus::kConverged);
  data.x0(0) = std::nan("");
  EXPECT_EQ(rti->feedback(data, plan).status, SolveStatus::kInvalidInput);
  EXPECT_EQ(rti->prepare(data, plan).status, SolveStatus::kInvalidInput);
  EXPECT_TRUE(plan.u == before.u && plan.x == before.x);

  RtiOptions tight;
  tight.max_qp_iterations = 1;
  auto limited = make_rti_solver(def, tight);
  OcpSolution cold = OcpSolution::allocate(def);
  const OcpData saturating = straight_data(ce, 3.0);
  const SolveResult r = limited->solve(saturating, cold);
  EXPECT_EQ(r.status, SolveStatus::kMaxIterations);
  EXPECT_FALSE(cold.valid);
}

TEST(RtiSolver, ConstructionChecksOptionsAndSizes) {
  const OcpDefinition def = centralized_case().def;
  RtiOptions bad;
  bad.max_qp_iterations = 0;
  EXPECT_EQ(testing::invalid_argument_message([&] { make_rti_solver(def, bad); }),
            "rti.max_qp_iterations must be > 0");
  EXPECT_EQ(parse_rti_qp_method("condensed"), RtiQpMethod::kCondensed);
  EXPECT_FALSE(parse_rti_qp_method("dense").has_value());

  class TwoStates final : public OcpModel {
   public:
    int state_dim() const noexcept override { return 2; }
    int input_dim() const noexcept override { return 1; }
    int parameter_dim() const noexcept override { return 0; }
    double dt_s() const noexcept override { return 0.1; }
    void step(const double*, const double*, const double*, const ModelParameters&,
              double*) const noexcept override {}
    void step_with_jacobians(const double*, const double*, const double*, const ModelParameters&,
                             double*, double*, double*) const noexcept override {}
    void weighted_hessian(const double*, const double*, const double*, const ModelParameters&,
                          const double*, double*) const noexcept override {}
  };
  OcpDefinition other;
  other.model = std::make_shared<TwoStates>();
  other.horizon_steps = 10;
  other.state_weight = Eigen::VectorXd::Ones(2);
  other.terminal_weight = Eigen::VectorXd::Ones(2);
  other.input_weight = Eigen::VectorXd::Ones(1);
  other.input_min = -Eigen::VectorXd::Ones(1);
  other.input_max = Eigen::VectorXd::Ones(1);
  EXPECT_EQ(testing::invalid_argument_message([&] { make_rti_solver(other, {}); }),
            "rti: no real-time solver for 2 states and 1 inputs");
}

}  // namespace
}  // namespace hitch::control

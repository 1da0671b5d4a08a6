#pragma once
/// \file
/// A multiple-shooting optimal control problem, kept separate from the solvers that solve it
/// (Drake's MathematicalProgram / SolverInterface split):
///
///     min   sum_{k=0}^{N-1} |x_k - xr_k|^2_Q + |u_k - ur_k|^2_R  +  |x_N - xr_N|^2_S
///     s.t.  x_0 = x0_hat,   x_{k+1} = F(x_k, u_k, p_k),   u_min <= u_k <= u_max
///
/// F is one RK4 step of an agent model (model/rk4.hpp), p_k per-stage parameters (the other
/// agent's planned inputs, or quantities held constant). Weights are diagonal, as in the paper
/// (eq. 11, 22). The cost is the plain sum over the nodes, as ACADO's least-squares objective,
/// not multiplied by Ts (a common scale does not change the minimiser).

#include <Eigen/Core>
#include <memory>

#include "hitch/control/model/tractor_trailer_model.hpp"

namespace hitch::control {

/// Discrete-time agent model behind a size-erased interface: the Ipopt backend works on any
/// agent through it. Implementations are const and allocation-free.
class OcpModel {
 public:
  virtual ~OcpModel() = default;
  virtual int state_dim() const noexcept = 0;      ///< nx
  virtual int input_dim() const noexcept = 0;      ///< nu
  virtual int parameter_dim() const noexcept = 0;  ///< np (per stage)
  virtual double dt_s() const noexcept = 0;        ///< Length of one shooting interval.

  /// x_next = F(x, u, p). Pointers to nx, nu, np and nx doubles.
  virtual void step(const double* x, const double* u, const double* p, const ModelParameters& m,
                    double* x_next) const noexcept = 0;
  /// x_next = F(x, u, p) with A = dF/dx (nx x nx) and B = dF/du (nx x nu), column-major.
  virtual void step_with_jacobians(const double* x, const double* u, const double* p,
                                   const ModelParameters& m, double* x_next, double* a,
                                   double* b) const noexcept = 0;
  /// hess = d^2(lambda^T F)/dz^2 with z = (x, u): (nx+nu) x (nx+nu), column-major.
  virtual void weighted_hessian(const double* x, const double* u, const double* p,
                                const ModelParameters& m, const double* lambda,
                                double* hess) const noexcept = 0;
};

/// Constant definition of one agent's OCP. Validated once by validate().
struct OcpDefinition {
  std::shared_ptr<const OcpModel> model;
  int horizon_steps = 30;           ///< N
  Eigen::VectorXd state_weight;     ///< diag(Q), nx, >= 0
  Eigen::VectorXd input_weight;     ///< diag(R), nu, > 0
  Eigen::VectorXd terminal_weight;  ///< diag(S), nx, >= 0
  Eigen::VectorXd input_min;        ///< nu, rad
  Eigen::VectorXd input_max;        ///< nu, rad
  /// The model's constant parameters (geometry, speed, actuator lag); OcpData::allocate starts
  /// from them and the controllers update the slip estimate every sample.
  ModelParameters parameters;

  int nx() const noexcept { return model->state_dim(); }
  int nu() const noexcept { return model->input_dim(); }
  int np() const noexcept { return model->parameter_dim(); }
  /// Throws std::invalid_argument naming the field (`prefix` + field) that is wrong.
  void validate(const char* prefix = "ocp") const;
};

/// What changes every sample: initial state, references, stage parameters, model parameters.
struct OcpData {
  Eigen::VectorXd x0;            ///< nx
  Eigen::MatrixXd state_ref;     ///< nx x (N+1)
  Eigen::MatrixXd input_ref;     ///< nu x N
  Eigen::MatrixXd stage_params;  ///< np x N
  ModelParameters model;

  /// Storage sized for `def`, zero-filled.
  static OcpData allocate(const OcpDefinition& def);
  /// True when every number is finite.
  bool all_finite() const noexcept;
};

/// A primal-dual trajectory: the solver's output and the next solve's warm start.
struct OcpSolution {
  Eigen::MatrixXd x;            ///< nx x (N+1)
  Eigen::MatrixXd u;            ///< nu x N
  Eigen::MatrixXd lambda;       ///< nx x (N+1): multipliers of x_0 = x0 and of each x_{k+1} = F
  Eigen::MatrixXd bound_lower;  ///< nu x N: multipliers of u >= u_min (>= 0)
  Eigen::MatrixXd bound_upper;  ///< nu x N: multipliers of u <= u_max (>= 0)
  bool valid = false;           ///< Holds a trajectory worth warm-starting from.

  static OcpSolution allocate(const OcpDefinition& def);

  /// Shifts by one stage for the next sample (the usual MPC warm start): every stage moves one
  /// step earlier, the last input is repeated, the new last state is F(x_N, u_{N-1}, p).
  /// Allocation-free.
  void shift(const OcpDefinition& def, const OcpData& data) noexcept;
  /// Cold start: u = input reference, x by forward simulation from data.x0; multipliers 0.
  void initialize_by_rollout(const OcpDefinition& def, const OcpData& data) noexcept;
  /// Warm start from given inputs: keeps u (clamped to the bounds), x by forward simulation
  /// from data.x0 with the stage parameters of `data`; multipliers 0; valid. Allocation-free.
  void rollout_inputs(const OcpDefinition& def, const OcpData& data) noexcept;
};

/// Cost of (x, u) under `def` and `data` (for tests and reporting).
double ocp_cost(const OcpDefinition& def, const OcpData& data, const Eigen::MatrixXd& x,
                const Eigen::MatrixXd& u);

}  // namespace hitch::control

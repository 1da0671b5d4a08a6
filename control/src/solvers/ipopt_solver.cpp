// Ipopt backend: the multiple-shooting OCP of ocp_problem.hpp as an Ipopt TNLP.
//
// Variables z = (x_0, u_0, x_1, u_1, ..., x_{N-1}, u_{N-1}, x_N); constraints
// c_0 = x_0 - x0_hat, c_{k+1} = x_{k+1} - F(x_k, u_k, p_k). Exact first derivatives from AD;
// the Lagrangian Hessian is the constant cost Hessian plus, in exact mode, the per-stage blocks
// -lambda_{k+1}^T d^2F/dz_k^2 (the sign follows from c_{k+1} = x_{k+1} - F).
#include "hitch/control/solvers/ipopt_solver.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "solvers/ipopt_common.hpp"

namespace hitch::control {

std::mutex& detail::ipopt_mutex() {
  static std::mutex m;
  return m;
}

SolveStatus detail::map_ipopt_status(Ipopt::ApplicationReturnStatus s) noexcept {
  switch (s) {
    case Ipopt::Solve_Succeeded: return SolveStatus::kConverged;
    case Ipopt::Solved_To_Acceptable_Level: return SolveStatus::kAcceptable;
    case Ipopt::Maximum_Iterations_Exceeded:
    case Ipopt::Maximum_CpuTime_Exceeded: return SolveStatus::kMaxIterations;
    case Ipopt::Infeasible_Problem_Detected: return SolveStatus::kInfeasible;
    default: return SolveStatus::kNumericalFailure;
  }
}

namespace {

using detail::ipopt_mutex;

using Ipopt::Index;
using Ipopt::Number;

class ShootingTnlp final : public Ipopt::TNLP {
 public:
  explicit ShootingTnlp(const OcpDefinition& def)
      : def_(def),
        nx_(def.nx()),
        nu_(def.nu()),
        nz_(nx_ + nu_),
        n_stages_(def.horizon_steps),
        a_(static_cast<std::size_t>(nx_ * nx_)),
        b_(static_cast<std::size_t>(nx_ * nu_)),
        h_(static_cast<std::size_t>(nz_ * nz_)),
        xn_(static_cast<std::size_t>(nx_)) {}

  void set_problem(const OcpData* data, const OcpSolution* warm, bool use_warm_start) {
    data_ = data;
    warm_ = warm;
    use_warm_start_ = use_warm_start;
    finalized_ = false;
  }
  bool finalized() const { return finalized_; }
  const std::vector<Number>& primal() const { return z_out_; }
  const std::vector<Number>& multipliers() const { return lambda_out_; }
  const std::vector<Number>& bound_lower() const { return zl_out_; }
  const std::vector<Number>& bound_upper() const { return zu_out_; }
  Number objective() const { return obj_out_; }

  Index n_vars() const { return n_stages_ * nz_ + nx_; }
  Index n_cons() const { return (n_stages_ + 1) * nx_; }
  Index x_offset(int k) const { return k * nz_; }
  Index u_offset(int k) const { return k * nz_ + nx_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = n_vars();
    m = n_cons();
    nnz_jac_g = nx_ + n_stages_ * nx_ * (nz_ + 1);
    nnz_h_lag = n_stages_ * nz_ * (nz_ + 1) / 2 + nx_;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = -2e19;
      x_u[i] = 2e19;
    }
    for (int k = 0; k < n_stages_; ++k) {
      for (int j = 0; j < nu_; ++j) {
        x_l[u_offset(k) + j] = def_.input_min(j);
        x_u[u_offset(k) + j] = def_.input_max(j);
      }
    }
    for (Index i = 0; i < m; ++i) g_l[i] = g_u[i] = 0.0;
    return true;
  }

  bool get_starting_point(Index /*n*/, bool init_x, Number* x, bool init_z, Number* z_L,
                          Number* z_U, Index m, bool init_lambda, Number* lambda) override {
    const OcpSolution& w = *warm_;
    if (init_x) {
      for (int k = 0; k <= n_stages_; ++k) {
        for (int i = 0; i < nx_; ++i) x[x_offset(k) + i] = w.x(i, k);
        if (k < n_stages_) {
          for (int j = 0; j < nu_; ++j) {
            // Strictly inside the bounds: Ipopt would push it anyway.
            x[u_offset(k) + j] = w.u(j, k);
          }
        }
      }
    }
    if (init_z) {
      for (Index i = 0; i < n_vars(); ++i) z_L[i] = z_U[i] = 0.0;
      for (int k = 0; k < n_stages_; ++k) {
        for (int j = 0; j < nu_; ++j) {
          z_L[u_offset(k) + j] = use_warm_start_ ? w.bound_lower(j, k) : 0.0;
          z_U[u_offset(k) + j] = use_warm_start_ ? w.bound_upper(j, k) : 0.0;
        }
      }
    }
    if (init_lambda) {
      for (Index i = 0; i < m; ++i) lambda[i] = 0.0;
      if (use_warm_start_) {
        for (int k = 0; k <= n_stages_; ++k) {
          for (int i = 0; i < nx_; ++i) lambda[k * nx_ + i] = w.lambda(i, k);
        }
      }
    }
    return true;
  }

  bool eval_f(Index /*n*/, const Number* z, bool /*new_x*/, Number& obj_value) override {
    double f = 0.0;
    for (int k = 0; k <= n_stages_; ++k) {
      const Eigen::VectorXd& q = k < n_stages_ ? def_.state_weight : def_.terminal_weight;
      for (int i = 0; i < nx_; ++i) {
        const double e = z[x_offset(k) + i] - data_->state_ref(i, k);
        f += q(i) * e * e;
      }
      if (k < n_stages_) {
        for (int j = 0; j < nu_; ++j) {
          const double e = z[u_offset(k) + j] - data_->input_ref(j, k);
          f += def_.input_weight(j) * e * e;
        }
      }
    }
    obj_value = f;
    return std::isfinite(f);
  }

  bool eval_grad_f(Index n, const Number* z, bool /*new_x*/, Number* grad_f) override {
    for (Index i = 0; i < n; ++i) grad_f[i] = 0.0;
    for (int k = 0; k <= n_stages_; ++k) {
      const Eigen::VectorXd& q = k < n_stages_ ? def_.state_weight : def_.terminal_weight;
      for (int i = 0; i < nx_; ++i) {
        grad_f[x_offset(k) + i] = 2.0 * q(i) * (z[x_offset(k) + i] - data_->state_ref(i, k));
      }
      if (k < n_stages_) {
        for (int j = 0; j < nu_; ++j) {
          grad_f[u_offset(k) + j] =
              2.0 * def_.input_weight(j) * (z[u_offset(k) + j] - data_->input_ref(j, k));
        }
      }
    }
    return true;
  }

  bool eval_g(Index /*n*/, const Number* z, bool /*new_x*/, Index /*m*/, Number* g) override {
    for (int i = 0; i < nx_; ++i) g[i] = z[i] - data_->x0(i);
    for (int k = 0; k < n_stages_; ++k) {
      def_.model->step(z + x_offset(k), z + u_offset(k), data_->stage_params.col(k).data(),
                       data_->model, xn_.data());
      for (int i = 0; i < nx_; ++i) g[(k + 1) * nx_ + i] = z[x_offset(k + 1) + i] - xn_[i];
    }
    for (Index i = 0; i < n_cons(); ++i) {
      if (!std::isfinite(g[i])) return false;
    }
    return true;
  }

  bool eval_jac_g(Index /*n*/, const Number* z, bool /*new_x*/, Index /*m*/, Index /*nele*/,
                  Index* i_row, Index* j_col, Number* values) override {
    Index e = 0;
    if (values == nullptr) {
      for (int i = 0; i < nx_; ++i, ++e) {
        i_row[e] = i;
        j_col[e] = i;
      }
      for (int k = 0; k < n_stages_; ++k) {
        for (int i = 0; i < nx_; ++i) {
          const Index row = (k + 1) * nx_ + i;
          for (int c = 0; c < nz_; ++c, ++e) {  // -[A B] on (x_k, u_k), contiguous in z
            i_row[e] = row;
            j_col[e] = x_offset(k) + c;
          }
          i_row[e] = row;  // +I on x_{k+1}
          j_col[e] = x_offset(k + 1) + i;
          ++e;
        }
      }
      return true;
    }
    for (int i = 0; i < nx_; ++i) values[e++] = 1.0;
    for (int k = 0; k < n_stages_; ++k) {
      def_.model->step_with_jacobians(z + x_offset(k), z + u_offset(k),
                                      data_->stage_params.col(k).data(), data_->model, xn_.data(),
                                      a_.data(), b_.data());
      for (int i = 0; i < nx_; ++i) {
        for (int c = 0; c < nx_; ++c) values[e++] = -a_[c * nx_ + i];
        for (int c = 0; c < nu_; ++c) values[e++] = -b_[c * nx_ + i];
        values[e++] = 1.0;
      }
    }
    return true;
  }

  bool eval_h(Index /*n*/, const Number* z, bool /*new_x*/, Number obj_factor, Index /*m*/,
              const Number* lambda, bool /*new_lambda*/, Index /*nele*/, Index* i_row, Index* j_col,
              Number* values) override {
    Index e = 0;
    if (values == nullptr) {
      for (int k = 0; k < n_stages_; ++k) {
        for (int r = 0; r < nz_; ++r) {
          for (int c = 0; c <= r; ++c, ++e) {
            i_row[e] = x_offset(k) + r;
            j_col[e] = x_offset(k) + c;
          }
        }
      }
      for (int i = 0; i < nx_; ++i, ++e) {
        i_row[e] = x_offset(n_stages_) + i;
        j_col[e] = x_offset(n_stages_) + i;
      }
      return true;
    }
    const bool exact = hessian_ == HessianMode::kExact;
    for (int k = 0; k < n_stages_; ++k) {
      if (exact) {
        // Constraint rows (k+1)*nx.. carry lambda_{k+1}; c = x_{k+1} - F, hence the minus.
        def_.model->weighted_hessian(z + x_offset(k), z + u_offset(k),
                                     data_->stage_params.col(k).data(), data_->model,
                                     lambda + (k + 1) * nx_, h_.data());
      }
      for (int r = 0; r < nz_; ++r) {
        for (int c = 0; c <= r; ++c, ++e) {
          double v = exact ? -h_[c * nz_ + r] : 0.0;
          if (r == c) {
            v += obj_factor * 2.0 * (r < nx_ ? def_.state_weight(r) : def_.input_weight(r - nx_));
          }
          values[e] = v;
        }
      }
    }
    for (int i = 0; i < nx_; ++i) values[e++] = obj_factor * 2.0 * def_.terminal_weight(i);
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn /*status*/, Index n, const Number* z,
                         const Number* z_L, const Number* z_U, Index m, const Number* /*g*/,
                         const Number* lambda, Number obj_value, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    z_out_.assign(z, z + n);
    zl_out_.assign(z_L, z_L + n);
    zu_out_.assign(z_U, z_U + n);
    lambda_out_.assign(lambda, lambda + m);
    obj_out_ = obj_value;
    finalized_ = true;
  }

  void set_hessian_mode(HessianMode mode) { hessian_ = mode; }

 private:
  const OcpDefinition& def_;
  int nx_, nu_, nz_, n_stages_;
  HessianMode hessian_ = HessianMode::kExact;
  const OcpData* data_ = nullptr;
  const OcpSolution* warm_ = nullptr;
  bool use_warm_start_ = false;
  bool finalized_ = false;
  std::vector<Number> a_, b_, h_, xn_;
  std::vector<Number> z_out_, zl_out_, zu_out_, lambda_out_;
  Number obj_out_ = 0.0;
};

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace

void IpoptOptions::validate() const {
  require(max_iterations >= 1, "ipopt.max_iterations must be >= 1");
  require(std::isfinite(tolerance) && tolerance > 0.0, "ipopt.tolerance must be finite and > 0");
  require(std::isfinite(acceptable_tolerance) && acceptable_tolerance >= tolerance,
          "ipopt.acceptable_tolerance must be finite and >= ipopt.tolerance");
  require(print_level >= 0 && print_level <= 12, "ipopt.print_level must be in [0, 12]");
}

struct IpoptSolver::Impl {
  OcpDefinition def;
  IpoptOptions options;
  Ipopt::SmartPtr<ShootingTnlp> tnlp;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  OcpSolution start;  ///< Starting point of the current solve.
  bool solved_once = false;
};

IpoptSolver::IpoptSolver(OcpDefinition definition, const IpoptOptions& options)
    : impl_(std::make_unique<Impl>()) {
  definition.validate();
  options.validate();
  impl_->def = std::move(definition);
  impl_->options = options;
  impl_->start = OcpSolution::allocate(impl_->def);
  std::lock_guard<std::mutex> lock(ipopt_mutex());
  impl_->tnlp = new ShootingTnlp(impl_->def);
  impl_->tnlp->set_hessian_mode(options.hessian);
  impl_->app = IpoptApplicationFactory();
  Ipopt::OptionsList& o = *impl_->app->Options();
  o.SetStringValue("sb", "yes");
  o.SetIntegerValue("print_level", options.print_level);
  o.SetIntegerValue("max_iter", options.max_iterations);
  o.SetNumericValue("tol", options.tolerance);
  o.SetNumericValue("acceptable_tol", options.acceptable_tolerance);
  // No CPU-time limit: in 3.11 ReOptimizeTNLP keeps the CPU clock of the first solve, so
  // max_cpu_time would be a budget for the whole run, and every solve fails once it is spent
  // (seen here after ~1100 samples). max_iter bounds each solve instead.
  o.SetNumericValue("max_cpu_time", 1e9);
  // Measured on the CeNMPC lap (docs/benchmarks.md): most of a solve is MUMPS overhead on a
  // small KKT system, so skip iterative refinement, second-order corrections and MUMPS scaling.
  // Feasibility and optimality are still checked to `tol` by Ipopt (and in the tests).
  o.SetIntegerValue("min_refinement_steps", 0);
  o.SetIntegerValue("max_refinement_steps", 0);
  o.SetIntegerValue("max_soc", 0);
  o.SetIntegerValue("mumps_scaling", 0);
  o.SetIntegerValue("mumps_permuting_scaling", 0);
  o.SetStringValue("hessian_approximation", "exact");
  o.SetStringValue("linear_solver", "mumps");
  if (options.warm_start) {
    // Start at the shifted previous primal-dual point with a small barrier parameter: the
    // problem changes little between samples, so the old active set is nearly right.
    o.SetStringValue("warm_start_init_point", "yes");
    o.SetNumericValue("warm_start_bound_push", 1e-9);
    o.SetNumericValue("warm_start_bound_frac", 1e-9);
    o.SetNumericValue("warm_start_slack_bound_push", 1e-9);
    o.SetNumericValue("warm_start_slack_bound_frac", 1e-9);
    o.SetNumericValue("warm_start_mult_bound_push", 1e-9);
    o.SetNumericValue("mu_init", 1e-6);
  }
  // Initialize() would read ./ipopt.opt, whose values override options set in code;
  // Initialize("") reads no file.
  if (impl_->app->Initialize("") != Ipopt::Solve_Succeeded) {
    throw std::invalid_argument("ipopt: initialisation failed");
  }
}

IpoptSolver::~IpoptSolver() {
  if (!impl_) return;
  std::lock_guard<std::mutex> lock(ipopt_mutex());
  impl_->app = nullptr;
  impl_->tnlp = nullptr;
}

const OcpDefinition& IpoptSolver::definition() const noexcept { return impl_->def; }

SolveResult IpoptSolver::solve(const OcpData& data, OcpSolution& solution) noexcept {
  SolveResult result;
  if (!data.all_finite()) {
    result.status = SolveStatus::kInvalidInput;
    result.detail = "non-finite estimate, reference or parameter";
    return result;
  }
  try {
    Impl& im = *impl_;
    const bool warm = im.options.warm_start && solution.valid;
    // The starting point lives in a scratch copy, so that a failed solve leaves `solution`
    // (the caller's fallback plan) exactly as it was.
    if (warm) {
      im.start = solution;
    } else {
      im.start.initialize_by_rollout(im.def, data);
    }
    im.start.x.col(0) = data.x0;  // start from the current estimate
    std::lock_guard<std::mutex> lock(ipopt_mutex());
    im.tnlp->set_problem(&data, &im.start, warm);
    // ReOptimizeTNLP after the first solve reuses the problem structure (same sparsity).
    const Ipopt::SmartPtr<Ipopt::TNLP> problem(im.tnlp);
    const Ipopt::ApplicationReturnStatus st =
        im.solved_once ? im.app->ReOptimizeTNLP(problem) : im.app->OptimizeTNLP(problem);
    im.solved_once = true;
    result.status = detail::map_ipopt_status(st);
    Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = im.app->Statistics();
    if (IsValid(stats)) result.iterations = stats->IterationCount();
    if (!im.tnlp->finalized()) {
      result.status = SolveStatus::kNumericalFailure;
      result.detail = "ipopt returned without a solution";
      return result;
    }
    const auto& z = im.tnlp->primal();
    bool finite = true;
    for (double v : z) finite = finite && std::isfinite(v);
    if (!finite) {
      result.status = SolveStatus::kNumericalFailure;
      result.detail = "ipopt returned non-finite values";
      return result;
    }
    result.cost = im.tnlp->objective();
    if (!solve_succeeded(result.status)) {
      result.detail = "ipopt did not converge";
      return result;
    }
    const int nx = im.def.nx(), nu = im.def.nu(), nz = nx + nu, n = im.def.horizon_steps;
    const auto& lam = im.tnlp->multipliers();
    const auto& zl = im.tnlp->bound_lower();
    const auto& zu = im.tnlp->bound_upper();
    for (int k = 0; k <= n; ++k) {
      for (int i = 0; i < nx; ++i) {
        solution.x(i, k) = z[static_cast<std::size_t>(k * nz + i)];
        solution.lambda(i, k) = lam[static_cast<std::size_t>(k * nx + i)];
      }
      if (k < n) {
        for (int j = 0; j < nu; ++j) {
          const auto idx = static_cast<std::size_t>(k * nz + nx + j);
          solution.u(j, k) = z[idx];
          solution.bound_lower(j, k) = zl[idx];
          solution.bound_upper(j, k) = zu[idx];
        }
      }
    }
    solution.valid = true;
    result.detail = "ok";
  } catch (...) {
    result.status = SolveStatus::kNumericalFailure;
    result.detail = "exception inside ipopt";
  }
  return result;
}

}  // namespace hitch::control

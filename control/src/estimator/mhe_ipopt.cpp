// Ipopt reference for the MHE: the window NLP of MheProblem as a TNLP with n = 9 + 5 (L - 1)
// variables, box bounds on every p_k, no constraints (the dynamics are eliminated), the exact
// cost and gradient, and the Gauss-Newton Hessian J^T J (dense lower triangle).
#include "estimator/mhe_ipopt.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "solvers/ipopt_common.hpp"

namespace hitch::control::detail {
namespace {

using Ipopt::Index;
using Ipopt::Number;

class MheTnlp final : public Ipopt::TNLP {
 public:
  explicit MheTnlp(int capacity) : h_(capacity, capacity), g_(capacity) {}

  void set_problem(MheProblem* problem) {
    problem_ = problem;
    finalized_ = false;
  }
  bool finalized() const { return finalized_; }
  const std::vector<Number>& primal() const { return z_out_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = problem_->size();
    m = 0;
    nnz_jac_g = 0;
    nnz_h_lag = n * (n + 1) / 2;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index /*m*/, Number* /*g_l*/,
                       Number* /*g_u*/) override {
    problem_->variable_bounds(x_l, x_u);
    for (Index i = 0; i < n; ++i) {
      if (std::isinf(x_l[i])) x_l[i] = -2e19;
      if (std::isinf(x_u[i])) x_u[i] = 2e19;
    }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_l, Number* z_u,
                          Index /*m*/, bool /*init_lambda*/, Number* /*lambda*/) override {
    if (init_x) {
      for (Index i = 0; i < n; ++i) x[i] = problem_->iterate()(i);
    }
    if (init_z) {
      for (Index i = 0; i < n; ++i) z_l[i] = z_u[i] = 0.0;
    }
    return true;
  }

  bool eval_f(Index /*n*/, const Number* z, bool /*new_x*/, Number& obj_value) override {
    obj_value = problem_->cost(z);
    return std::isfinite(obj_value);
  }

  bool eval_grad_f(Index n, const Number* z, bool /*new_x*/, Number* grad_f) override {
    problem_->linearize(z);
    problem_->gradient(z, true, g_);
    for (Index i = 0; i < n; ++i) grad_f[i] = g_(i);
    return g_.head(n).allFinite();
  }

  bool eval_g(Index /*n*/, const Number* /*z*/, bool /*new_x*/, Index /*m*/,
              Number* /*g*/) override {
    return true;
  }

  bool eval_jac_g(Index /*n*/, const Number* /*z*/, bool /*new_x*/, Index /*m*/, Index /*nele*/,
                  Index* /*i_row*/, Index* /*j_col*/, Number* /*values*/) override {
    return true;
  }

  bool eval_h(Index n, const Number* z, bool /*new_x*/, Number obj_factor, Index /*m*/,
              const Number* /*lambda*/, bool /*new_lambda*/, Index /*nele*/, Index* i_row,
              Index* j_col, Number* values) override {
    Index e = 0;
    if (values == nullptr) {
      for (Index r = 0; r < n; ++r) {
        for (Index c = 0; c <= r; ++c, ++e) {
          i_row[e] = r;
          j_col[e] = c;
        }
      }
      return true;
    }
    problem_->linearize(z);
    problem_->hessian(h_);
    for (Index r = 0; r < n; ++r) {
      for (Index c = 0; c <= r; ++c, ++e) values[e] = obj_factor * h_(r, c);
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn /*status*/, Index n, const Number* z,
                         const Number* /*z_l*/, const Number* /*z_u*/, Index /*m*/,
                         const Number* /*g*/, const Number* /*lambda*/, Number /*obj_value*/,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    z_out_.assign(z, z + n);
    finalized_ = true;
  }

 private:
  MheProblem* problem_ = nullptr;
  Eigen::MatrixXd h_;
  Eigen::VectorXd g_;
  std::vector<Number> z_out_;
  bool finalized_ = false;
};

}  // namespace

struct MheIpopt::Impl {
  Ipopt::SmartPtr<MheTnlp> tnlp;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  int last_size = -1;  ///< ReOptimizeTNLP only for an unchanged problem size.
};

MheIpopt::MheIpopt(const MheOptions& options) : impl_(std::make_unique<Impl>()) {
  std::lock_guard<std::mutex> lock(ipopt_mutex());
  impl_->tnlp = new MheTnlp(MheProblem::size_for(options.horizon_samples + 1));
  impl_->app = IpoptApplicationFactory();
  Ipopt::OptionsList& o = *impl_->app->Options();
  o.SetStringValue("sb", "yes");
  o.SetIntegerValue("print_level", 0);
  o.SetIntegerValue("max_iter", options.ipopt_max_iterations);
  o.SetNumericValue("tol", options.ipopt_tolerance);
  o.SetNumericValue("compl_inf_tol", options.ipopt_tolerance);
  // The weights already scale the problem (1/sigma^2); Ipopt's gradient scaling would make
  // `tol` mean something else per sample.
  o.SetStringValue("nlp_scaling_method", "none");
  // 3.11 keeps the CPU clock of the first solve across ReOptimizeTNLP (ipopt_solver.cpp).
  o.SetNumericValue("max_cpu_time", 1e9);
  o.SetStringValue("hessian_approximation", "exact");  // we hand it J^T J
  o.SetStringValue("linear_solver", "mumps");
  if (impl_->app->Initialize("") != Ipopt::Solve_Succeeded) {
    throw std::invalid_argument("mhe.ipopt: initialisation failed");
  }
}

MheIpopt::~MheIpopt() {
  if (!impl_) return;
  std::lock_guard<std::mutex> lock(ipopt_mutex());
  impl_->app = nullptr;
  impl_->tnlp = nullptr;
}

SolveStatus MheIpopt::solve(MheProblem& problem, int& iterations) noexcept {
  iterations = 0;
  try {
    Impl& im = *impl_;
    problem.clamp_slip(problem.iterate().data());
    std::lock_guard<std::mutex> lock(ipopt_mutex());
    im.tnlp->set_problem(&problem);
    const Ipopt::SmartPtr<Ipopt::TNLP> nlp(im.tnlp);
    const int n = problem.size();
    const Ipopt::ApplicationReturnStatus st =
        n == im.last_size ? im.app->ReOptimizeTNLP(nlp) : im.app->OptimizeTNLP(nlp);
    im.last_size = n;
    SolveStatus status = detail::map_ipopt_status(st);
    Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = im.app->Statistics();
    if (IsValid(stats)) iterations = stats->IterationCount();
    if (!im.tnlp->finalized()) return SolveStatus::kNumericalFailure;
    const std::vector<Number>& z = im.tnlp->primal();
    if (static_cast<int>(z.size()) != n) return SolveStatus::kNumericalFailure;
    for (double v : z) {
      if (!std::isfinite(v)) return SolveStatus::kNumericalFailure;
    }
    if (!solve_succeeded(status)) return status;
    for (int i = 0; i < n; ++i) problem.iterate()(i) = z[static_cast<std::size_t>(i)];
    problem.clamp_slip(problem.iterate().data());
    return status;
  } catch (...) {
    return SolveStatus::kNumericalFailure;
  }
}

}  // namespace hitch::control::detail

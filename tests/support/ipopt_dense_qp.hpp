#pragma once
// Test helper: Ipopt as the independent reference for dense box-constrained QPs,
//   min 1/2 z'Hz + g'z  s.t.  lower <= z <= upper.
// Tests using it link PkgConfig::IPOPT and call it from one thread only (Ipopt 3.11 is not
// thread-safe).

#include <Eigen/Core>
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <cmath>

namespace hitch::testing {

class DenseQpTnlp final : public Ipopt::TNLP {
 public:
  using Index = Ipopt::Index;
  using Number = Ipopt::Number;
  DenseQpTnlp(const Eigen::MatrixXd& h, const Eigen::VectorXd& g, const Eigen::VectorXd& lower,
              const Eigen::VectorXd& upper)
      : h_(h), g_(g), lower_(lower), upper_(upper), z_(Eigen::VectorXd::Zero(g.size())) {}
  const Eigen::VectorXd& solution() const { return z_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = static_cast<Index>(g_.size());
    m = 0;
    nnz_jac = 0;
    nnz_h = n * (n + 1) / 2;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* xl, Number* xu, Index, Number*, Number*) override {
    for (Index i = 0; i < n; ++i) {
      xl[i] = std::isfinite(lower_(i)) ? lower_(i) : -1e20;
      xu[i] = std::isfinite(upper_(i)) ? upper_(i) : 1e20;
    }
    return true;
  }
  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool,
                          Number*) override {
    for (Index i = 0; i < n; ++i) {
      const double lo = std::isfinite(lower_(i)) ? lower_(i) : -1.0;
      const double hi = std::isfinite(upper_(i)) ? upper_(i) : 1.0;
      x[i] = 0.5 * (std::max(lo, -1.0) + std::min(hi, 1.0));
      if (x[i] < lower_(i)) x[i] = lower_(i);
      if (x[i] > upper_(i)) x[i] = upper_(i);
    }
    return true;
  }
  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    const Eigen::Map<const Eigen::VectorXd> z(x, n);
    f = 0.5 * z.dot(h_.selfadjointView<Eigen::Lower>() * z) + g_.dot(z);
    return true;
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    const Eigen::Map<const Eigen::VectorXd> z(x, n);
    Eigen::Map<Eigen::VectorXd>(grad, n) = h_.selfadjointView<Eigen::Lower>() * z + g_;
    return true;
  }
  bool eval_g(Index, const Number*, bool, Index, Number*) override { return true; }
  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index*, Index*, Number*) override {
    return true;
  }
  bool eval_h(Index n, const Number*, bool, Number obj_factor, Index, const Number*, bool, Index,
              Index* irow, Index* jcol, Number* values) override {
    Index idx = 0;
    for (Index i = 0; i < n; ++i) {
      for (Index j = 0; j <= i; ++j, ++idx) {
        if (values == nullptr) {
          irow[idx] = i;
          jcol[idx] = j;
        } else {
          values[idx] = obj_factor * h_(i, j);
        }
      }
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    z_ = Eigen::Map<const Eigen::VectorXd>(x, n);
  }

 private:
  Eigen::MatrixXd h_;
  Eigen::VectorXd g_, lower_, upper_;
  Eigen::VectorXd z_;
};

/// Solves the QP (H: lower triangle read) with Ipopt to tight tolerances; returns false when
/// Ipopt does not report success.
inline bool ipopt_dense_qp(const Eigen::MatrixXd& h, const Eigen::VectorXd& g,
                           const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                           Eigen::VectorXd& z) {
  Ipopt::SmartPtr<DenseQpTnlp> tnlp = new DenseQpTnlp(h, g, lower, upper);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetNumericValue("tol", 1e-12);
  app->Options()->SetStringValue("hessian_constant", "yes");
  app->Options()->SetStringValue("jac_c_constant", "yes");
  app->Options()->SetStringValue("jac_d_constant", "yes");
  // Solve the box as given: by default Ipopt relaxes bounds by 1e-8 relative.
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);
  app->Options()->SetIntegerValue("max_iter", 3000);
  if (app->Initialize("") != Ipopt::Solve_Succeeded) return false;  // "": no ./ipopt.opt
  const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(tnlp);
  z = tnlp->solution();
  return st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level;
}

}  // namespace hitch::testing

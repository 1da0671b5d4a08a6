// Real-time iteration backend: linearisation of the shooting OCP around the shifted plan
// (lq_problem.hpp), one QP (riccati_qp.hpp or condensed_qp.hpp), full Gauss-Newton step.
#include "hitch/control/solvers/rti_solver.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "solvers/condensed_qp.hpp"
#include "solvers/lq_problem.hpp"
#include "solvers/riccati_qp.hpp"

namespace hitch::control {

std::string_view to_string(RtiQpMethod m) noexcept {
  switch (m) {
    case RtiQpMethod::kRiccati: return "riccati";
    case RtiQpMethod::kCondensed: return "condensed";
  }
  return "unknown";
}

std::optional<RtiQpMethod> parse_rti_qp_method(std::string_view name) noexcept {
  for (RtiQpMethod m : {RtiQpMethod::kRiccati, RtiQpMethod::kCondensed}) {
    if (name == to_string(m)) return m;
  }
  return std::nullopt;
}

void RtiOptions::validate() const {
  if (qp != RtiQpMethod::kRiccati && qp != RtiQpMethod::kCondensed) {
    throw std::invalid_argument("rti.qp is unknown");
  }
  if (max_qp_iterations <= 0) throw std::invalid_argument("rti.max_qp_iterations must be > 0");
}

namespace {

template <int NX, int NU, class Qp>
class RtiSolver final : public OcpSolver {
 public:
  using Lq = detail::LqProblem<NX, NU>;
  using VecX = typename Lq::VecX;
  using VecU = typename Lq::VecU;

  RtiSolver(OcpDefinition definition, const RtiOptions& options)
      : def_(std::move(definition)),
        n_(def_.horizon_steps),
        lq_(n_),
        qp_(n_, options.max_qp_iterations),
        xbar_(n_ + 1, VecX::Zero()),
        ubar_(n_, VecU::Zero()) {
    lq_.state_hessian = 2.0 * def_.state_weight;
    lq_.terminal_hessian = 2.0 * def_.terminal_weight;
    lq_.input_hessian = 2.0 * def_.input_weight;
    u_min_ = def_.input_min;
    u_max_ = def_.input_max;
  }

  std::string_view name() const noexcept override { return "rti"; }
  bool concurrent() const noexcept override { return true; }
  bool splits_phases() const noexcept override { return true; }

  SolveResult solve(const OcpData& data, OcpSolution& solution) noexcept override {
    const SolveResult r = prepare(data, solution);
    if (!solve_succeeded(r.status)) return r;
    return feedback(data, solution);
  }

  SolveResult prepare(const OcpData& data, const OcpSolution& plan) noexcept override {
    prepared_ = false;
    SolveResult r;
    if (!data.all_finite()) return fail(r, SolveStatus::kInvalidInput, "non-finite data");
    set_linearisation_point(data, plan);
    for (int k = 0; k < n_; ++k) {
      def_.model->step_with_jacobians(xbar_[k].data(), ubar_[k].data(), stage_params(data, k),
                                      data.model, x_next_.data(), lq_.a[k].data(), lq_.b[k].data());
      lq_.c[k] = x_next_ - xbar_[k + 1];
      lq_.lower[k] = u_min_ - ubar_[k];
      lq_.upper[k] = u_max_ - ubar_[k];
      if (!lq_.a[k].allFinite() || !lq_.b[k].allFinite() || !lq_.c[k].allFinite()) {
        return fail(r, SolveStatus::kNumericalFailure, "non-finite linearisation");
      }
    }
    set_gradients(data);
    if (plan.valid) qp_.shift_working_set();
    r.status = qp_.prepare(lq_);
    if (r.status != SolveStatus::kConverged) {
      qp_.reset_working_set();
      return fail(r, r.status, "qp factorisation failed");
    }
    prepared_ = true;
    r.detail = "ok";
    return r;
  }

  SolveResult feedback(const OcpData& data, OcpSolution& solution) noexcept override {
    SolveResult r;
    if (!prepared_) return fail(r, SolveStatus::kNumericalFailure, "feedback without prepare");
    prepared_ = false;  // one feedback per preparation
    if (!data.all_finite()) return fail(r, SolveStatus::kInvalidInput, "non-finite data");
    for (int i = 0; i < NX; ++i) lq_.dx0(i) = data.x0(i) - xbar_[0](i);
    set_gradients(data);  // the references may have moved since prepare()
    detail::LqSummary summary;
    r.status = qp_.solve(lq_, summary);
    r.iterations = summary.iterations;
    if (r.status != SolveStatus::kConverged) {
      qp_.reset_working_set();
      return fail(r, r.status,
                  r.status == SolveStatus::kMaxIterations ? "qp iteration limit" : "qp failed");
    }
    // Full step; the caller's plan is written only now that everything is known to be finite.
    const detail::LqSolution<NX, NU>& step = qp_.solution();
    double cost = 0.0;
    for (int k = 0; k <= n_; ++k) {
      x_next_ = xbar_[k] + step.dx[k];
      const auto xr = data.state_ref.col(k);
      for (int i = 0; i < NX; ++i) {
        solution.x(i, k) = x_next_(i);
        const double e = x_next_(i) - xr(i);
        cost += (k < n_ ? lq_.state_hessian(i) : lq_.terminal_hessian(i)) * 0.5 * e * e;
        solution.lambda(i, k) = 0.0;
      }
      if (k == n_) break;
      for (int j = 0; j < NU; ++j) {
        double u = ubar_[k](j) + step.du[k](j);
        u = u < u_min_(j) ? u_min_(j) : (u > u_max_(j) ? u_max_(j) : u);
        solution.u(j, k) = u;
        solution.bound_lower(j, k) = step.lower_multiplier[k](j);
        solution.bound_upper(j, k) = step.upper_multiplier[k](j);
        const double e = u - data.input_ref(j, k);
        cost += lq_.input_hessian(j) * 0.5 * e * e;
      }
    }
    solution.valid = true;
    r.cost = cost;
    r.detail = "ok";
    return r;
  }

 private:
  static SolveResult& fail(SolveResult& r, SolveStatus s, std::string_view why) noexcept {
    r.status = s;
    r.detail = why;
    return r;
  }

  const double* stage_params(const OcpData& data, int k) const noexcept {
    return def_.np() > 0 ? data.stage_params.col(k).data() : nullptr;
  }

  /// xbar, ubar: the (shifted) plan, inputs clamped into the bounds so that du = 0 is
  /// feasible; without a plan, a rollout of the input reference from the estimate.
  void set_linearisation_point(const OcpData& data, const OcpSolution& plan) noexcept {
    for (int k = 0; k < n_; ++k) {
      for (int j = 0; j < NU; ++j) {
        double u = plan.valid ? plan.u(j, k) : data.input_ref(j, k);
        if (!std::isfinite(u)) u = 0.0;
        ubar_[k](j) = u < u_min_(j) ? u_min_(j) : (u > u_max_(j) ? u_max_(j) : u);
      }
    }
    if (plan.valid && plan.x.allFinite()) {
      for (int k = 0; k <= n_; ++k) xbar_[k] = plan.x.col(k);
      return;
    }
    qp_.reset_working_set();
    xbar_[0] = data.x0;
    for (int k = 0; k < n_; ++k) {
      def_.model->step(xbar_[k].data(), ubar_[k].data(), stage_params(data, k), data.model,
                       xbar_[k + 1].data());
    }
  }

  /// q_k = Q (xbar_k - xr_k), r_k = R (ubar_k - ur_k) (Q, R the doubled weights).
  void set_gradients(const OcpData& data) noexcept {
    for (int k = 0; k <= n_; ++k) {
      const VecX& h = k < n_ ? lq_.state_hessian : lq_.terminal_hessian;
      for (int i = 0; i < NX; ++i) lq_.q[k](i) = h(i) * (xbar_[k](i) - data.state_ref(i, k));
    }
    for (int k = 0; k < n_; ++k) {
      for (int j = 0; j < NU; ++j) {
        lq_.r[k](j) = lq_.input_hessian(j) * (ubar_[k](j) - data.input_ref(j, k));
      }
    }
  }

  OcpDefinition def_;
  int n_;
  Lq lq_;
  Qp qp_;
  std::vector<VecX> xbar_;
  std::vector<VecU> ubar_;
  VecU u_min_, u_max_;
  VecX x_next_;
  bool prepared_ = false;
};

template <int NX, int NU>
std::unique_ptr<OcpSolver> make_sized(OcpDefinition def, const RtiOptions& options) {
  if (options.qp == RtiQpMethod::kCondensed) {
    return std::make_unique<RtiSolver<NX, NU, detail::CondensedQp<NX, NU>>>(std::move(def),
                                                                            options);
  }
  return std::make_unique<RtiSolver<NX, NU, detail::RiccatiQp<NX, NU>>>(std::move(def), options);
}

}  // namespace

std::unique_ptr<OcpSolver> make_rti_solver(OcpDefinition definition, const RtiOptions& options) {
  definition.validate();
  options.validate();
  const int nx = definition.nx(), nu = definition.nu();
  if (nx == 6 && nu == 2) return make_sized<6, 2>(std::move(definition), options);
  if (nx == 3 && nu == 1) return make_sized<3, 1>(std::move(definition), options);
  if (nx == 6 && nu == 1) return make_sized<6, 1>(std::move(definition), options);
  if (nx == 4 && nu == 1) return make_sized<4, 1>(std::move(definition), options);
  // The same agents with their actuators' lag states (model/actuator_lag.hpp).
  if (nx == 8 && nu == 2) return make_sized<8, 2>(std::move(definition), options);
  if (nx == 8 && nu == 1) return make_sized<8, 1>(std::move(definition), options);
  throw std::invalid_argument("rti: no real-time solver for " + std::to_string(nx) +
                              " states and " + std::to_string(nu) + " inputs");
}

}  // namespace hitch::control

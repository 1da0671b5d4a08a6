#pragma once
// Private to hitch_control: the RK4 discretisation of an agent model behind the size-erased
// OcpModel interface (ocp_problem.hpp), defined here so that each translation unit that builds
// agents instantiates the models it needs.

#include <cmath>
#include <memory>
#include <stdexcept>

#include "hitch/control/model/rk4.hpp"
#include "hitch/control/ocp/ocp_problem.hpp"

namespace hitch::control {

namespace detail {
template <class Dyn>
class Rk4OcpModel final : public OcpModel {
 public:
  using I = Rk4<Dyn>;
  Rk4OcpModel(double dt_s, int substeps) : dt_s_(dt_s), substeps_(substeps) {}
  int state_dim() const noexcept override { return Dyn::kNx; }
  int input_dim() const noexcept override { return Dyn::kNu; }
  int parameter_dim() const noexcept override { return Dyn::kNp; }
  double dt_s() const noexcept override { return dt_s_; }

  void step(const double* x, const double* u, const double* p, const ModelParameters& m,
            double* x_next) const noexcept override {
    Eigen::Map<typename I::StateVec>{x_next} =
        I::step(Eigen::Map<const typename I::StateVec>(x),
                Eigen::Map<const typename I::InputVec>(u), params(p), m, dt_s_, substeps_);
  }
  void step_with_jacobians(const double* x, const double* u, const double* p,
                           const ModelParameters& m, double* x_next, double* a,
                           double* b) const noexcept override {
    typename I::StateVec xn;
    typename I::StateJac aa;
    typename I::InputJac bb;
    I::step_with_jacobians(Eigen::Map<const typename I::StateVec>(x),
                           Eigen::Map<const typename I::InputVec>(u), params(p), m, dt_s_,
                           substeps_, xn, aa, bb);
    Eigen::Map<typename I::StateVec>{x_next} = xn;
    Eigen::Map<typename I::StateJac>{a} = aa;
    Eigen::Map<typename I::InputJac>{b} = bb;
  }
  void weighted_hessian(const double* x, const double* u, const double* p, const ModelParameters& m,
                        const double* lambda, double* hess) const noexcept override {
    typename I::Hessian h;
    I::weighted_hessian(Eigen::Map<const typename I::StateVec>(x),
                        Eigen::Map<const typename I::InputVec>(u), params(p), m, dt_s_, substeps_,
                        Eigen::Map<const typename I::StateVec>(lambda), h);
    Eigen::Map<typename I::Hessian>{hess} = h;
  }

 private:
  static typename I::ParamVec params(const double* p) {
    typename I::ParamVec v;
    for (int i = 0; i < Dyn::kNp; ++i) v(i) = p[i];
    return v;
  }
  double dt_s_;
  int substeps_;
};

}  // namespace detail

template <class Dyn>
inline std::shared_ptr<const OcpModel> make_rk4_model(double dt_s, int substeps) {
  if (!(std::isfinite(dt_s) && dt_s > 0.0)) {
    throw std::invalid_argument("ocp.dt_s must be finite and > 0");
  }
  if (substeps < 1) throw std::invalid_argument("ocp.integrator_substeps must be >= 1");
  return std::make_shared<detail::Rk4OcpModel<Dyn>>(dt_s, substeps);
}

}  // namespace hitch::control

#pragma once
/// \file
/// Explicit fourth-order Runge-Kutta discretisation x+ = F(x, u, p) of a model from
/// tractor_trailer_model.hpp, with its sensitivities dF/dx, dF/du and the second derivative of
/// lambda^T F, by forward-mode automatic differentiation with fixed-size derivative types
/// (Eigen::AutoDiffScalar). Input and stage parameters are held constant over the step
/// (zero-order hold). All functions are allocation-free.
///
///     k1 = f(x, u), k2 = f(x + h/2 k1, u), k3 = f(x + h/2 k2, u), k4 = f(x + h k3, u)
///     x+ = x + h/6 (k1 + 2 k2 + 2 k3 + k4),   h = dt / substeps

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include "hitch/control/model/tractor_trailer_model.hpp"

namespace hitch::control {

/// RK4 integrator for the agent model `Dyn` (one of the structs in tractor_trailer_model.hpp).
template <class Dyn>
struct Rk4 {
  static constexpr int kNx = Dyn::kNx;
  static constexpr int kNu = Dyn::kNu;
  static constexpr int kNp = Dyn::kNp;
  static constexpr int kNz = kNx + kNu;  ///< Size of z = (x, u), the differentiation variable.

  using StateVec = Eigen::Matrix<double, kNx, 1>;
  using InputVec = Eigen::Matrix<double, kNu, 1>;
  using ParamVec = Eigen::Matrix<double, kNp, 1>;
  using StateJac = Eigen::Matrix<double, kNx, kNx>;
  using InputJac = Eigen::Matrix<double, kNx, kNu>;
  using Hessian = Eigen::Matrix<double, kNz, kNz>;

  /// One step of length dt_s split into `substeps` RK4 substeps, for any scalar type.
  template <class T>
  static Eigen::Matrix<T, kNx, 1> integrate(const Eigen::Matrix<T, kNx, 1>& x,
                                            const Eigen::Matrix<T, kNu, 1>& u, const ParamVec& p,
                                            const ModelParameters& m, double dt_s, int substeps) {
    using Vec = Eigen::Matrix<T, kNx, 1>;
    const double h = dt_s / substeps;
    Vec xk = x;
    Vec k1, k2, k3, k4, tmp;
    // Element-wise updates, scalar on the right: this also works for nested AutoDiffScalar,
    // for which Eigen defines no double * Matrix<AutoDiffScalar<...>> expression.
    auto axpy = [&tmp, &xk](const Vec& k, double c) {
      for (int j = 0; j < kNx; ++j) tmp(j) = xk(j) + k(j) * c;
    };
    for (int i = 0; i < substeps; ++i) {
      Dyn::template rhs<T>(xk, u, p, m, k1);
      axpy(k1, 0.5 * h);
      Dyn::template rhs<T>(tmp, u, p, m, k2);
      axpy(k2, 0.5 * h);
      Dyn::template rhs<T>(tmp, u, p, m, k3);
      axpy(k3, h);
      Dyn::template rhs<T>(tmp, u, p, m, k4);
      for (int j = 0; j < kNx; ++j) {
        xk(j) += (k1(j) + k2(j) * 2.0 + k3(j) * 2.0 + k4(j)) * (h / 6.0);
      }
    }
    return xk;
  }

  /// x+ only.
  static StateVec step(const StateVec& x, const InputVec& u, const ParamVec& p,
                       const ModelParameters& m, double dt_s, int substeps = 1) {
    return integrate<double>(x, u, p, m, dt_s, substeps);
  }

  /// x+ together with A = dF/dx and B = dF/du.
  static void step_with_jacobians(const StateVec& x, const InputVec& u, const ParamVec& p,
                                  const ModelParameters& m, double dt_s, int substeps,
                                  StateVec& x_next, StateJac& a, InputJac& b) {
    using Ad = Eigen::AutoDiffScalar<Eigen::Matrix<double, kNz, 1>>;
    Eigen::Matrix<Ad, kNx, 1> xa;
    Eigen::Matrix<Ad, kNu, 1> ua;
    for (int i = 0; i < kNx; ++i) xa(i) = Ad(x(i), kNz, i);
    for (int j = 0; j < kNu; ++j) ua(j) = Ad(u(j), kNz, kNx + j);
    const Eigen::Matrix<Ad, kNx, 1> xn = integrate<Ad>(xa, ua, p, m, dt_s, substeps);
    for (int i = 0; i < kNx; ++i) {
      x_next(i) = xn(i).value();
      a.row(i) = xn(i).derivatives().template head<kNx>().transpose();
      b.row(i) = xn(i).derivatives().template tail<kNu>().transpose();
    }
  }

  /// Hessian with respect to z = (x, u) of lambda^T F(x, u): the constraint part of the exact
  /// Lagrangian Hessian of a multiple-shooting OCP. Forward-over-forward AD.
  static void weighted_hessian(const StateVec& x, const InputVec& u, const ParamVec& p,
                               const ModelParameters& m, double dt_s, int substeps,
                               const StateVec& lambda, Hessian& hess) {
    using Inner = Eigen::AutoDiffScalar<Eigen::Matrix<double, kNz, 1>>;
    using Outer = Eigen::AutoDiffScalar<Eigen::Matrix<Inner, kNz, 1>>;
    Eigen::Matrix<Outer, kNx, 1> xa;
    Eigen::Matrix<Outer, kNu, 1> ua;
    for (int i = 0; i < kNz; ++i) {
      const double value = i < kNx ? x(i) : u(i - kNx);
      Outer v(Inner(value, kNz, i), kNz, i);
      // The outer derivatives must carry inner (second-order) derivatives of zero.
      for (int j = 0; j < kNz; ++j) v.derivatives()(j).derivatives().setZero();
      if (i < kNx) {
        xa(i) = v;
      } else {
        ua(i - kNx) = v;
      }
    }
    const Eigen::Matrix<Outer, kNx, 1> xn = integrate<Outer>(xa, ua, p, m, dt_s, substeps);
    hess.setZero();
    for (int i = 0; i < kNx; ++i) {
      for (int r = 0; r < kNz; ++r) {
        hess.row(r) += lambda(i) * xn(i).derivatives()(r).derivatives().transpose();
      }
    }
  }
};

}  // namespace hitch::control

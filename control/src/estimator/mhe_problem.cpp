// The MHE window NLP (equations in moving_horizon_estimator.hpp): single-shooting simulation
// with forward sensitivities G_{k+1} = A_k G_k + [E on w_k] + [B_k on p_{k+1}], G_0 = [I 0],
// and the Gauss-Newton pieces built from them. No allocation after the constructor.
#include "estimator/mhe_problem.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

#include "hitch/control/estimator/slip_model.hpp"
#include "hitch/control/model/rk4.hpp"

namespace hitch::control::detail {
namespace {

using Integrator = Rk4<SlipAsInputDynamics>;  // the exact chain (slip_model.hpp)
using PaperIntegrator = Rk4<SlipAsInputPaperDynamics>;

/// One RK4 step of the estimator's model (MheOptions::model), with or without Jacobians.
State step_model(PredictionKinematics model, const State& x, const SlipVec& p, const Input& u,
                 const ModelParameters& m, double dt_s) noexcept {
  return model == PredictionKinematics::kSteeredAxle ? Integrator::step(x, p, u, m, dt_s, 1)
                                                     : PaperIntegrator::step(x, p, u, m, dt_s, 1);
}
void step_model_with_jacobians(PredictionKinematics model, const State& x, const SlipVec& p,
                               const Input& u, const ModelParameters& m, double dt_s, State& x_next,
                               Integrator::StateJac& a, Integrator::InputJac& b) noexcept {
  if (model == PredictionKinematics::kSteeredAxle) {
    Integrator::step_with_jacobians(x, p, u, m, dt_s, 1, x_next, a, b);
  } else {
    PaperIntegrator::step_with_jacobians(x, p, u, m, dt_s, 1, x_next, a, b);
  }
}
/// State rows measured by GNSS, in the order of a GNSS vector (P_t, P_i).
constexpr int kGnssRow[kMheGnssDim] = {kXt, kYt, kXi, kYi};
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Smallest covariance added in every arrival-cost update (bounds P from above).
NodeVec covariance_floor() {
  NodeVec f;
  f << 1e-6, 1e-6, 1e-8, 1e-6, 1e-6, 1e-8, 1e-8, 1e-8, 1e-8;
  return f;
}

}  // namespace

MheProblem::MheProblem(const ModelParameters& nominal, const MheOptions& options)
    : model_(nominal),
      options_(options),
      max_nodes_(options.horizon_samples + 1),
      gnss_(kMheGnssDim, max_nodes_),
      steer_(kInputDim, max_nodes_),
      gnss_valid_(max_nodes_),
      z_(size_for(max_nodes_)),
      x_(kStateDim, max_nodes_),
      sens_(kStateDim * max_nodes_, size_for(max_nodes_)) {
  const double wt = 1.0 / (options.tractor_gnss_sigma_m * options.tractor_gnss_sigma_m);
  const double wi = 1.0 / (options.trailer_gnss_sigma_m * options.trailer_gnss_sigma_m);
  gnss_weight_ << wt, wt, wi, wi;
  const SlipParameters& s = options.slip_walk_sigma;
  walk_weight_ << 1.0 / (s.mu * s.mu), 1.0 / (s.kappa * s.kappa), 1.0 / (s.eta * s.eta);
  noise_weight_ = 1.0 / (options.yaw_noise_sigma_rad * options.yaw_noise_sigma_rad);
  NodeVec prior_sigma;
  const double sp = options.prior_position_sigma_m, sy = options.prior_yaw_sigma_rad;
  const double ss = options.prior_slip_sigma;
  prior_sigma << sp, sp, sy, sp, sp, sy, ss, ss, ss;
  initial_weight_ = prior_sigma.cwiseInverse().cwiseAbs2().asDiagonal();
  gnss_.setZero();
  steer_.setZero();
  gnss_valid_.setZero();
  z_.setZero();
  x_.setZero();
  sens_.setZero();
  reset(State::Zero(), SlipVec::Ones());
}

void MheProblem::reset(const State& x, const SlipVec& p) noexcept {
  nodes_ = 0;
  newest_steer_known_ = false;
  prior_.head<kStateDim>() = x;
  prior_.tail<kMheSlipDim>() = p;
  prior_weight_ = initial_weight_;
}

bool MheProblem::add_node() noexcept {
  if (nodes_ == 0) {
    nodes_ = 1;
    z_.head<kMheNodeDim>() = prior_;
    gnss_.col(0).setZero();
    steer_.col(0).setZero();
    gnss_valid_(0) = 1;
    newest_steer_known_ = false;
    return false;
  }
  bool shifted = false;
  if (full()) {
    update_arrival_cost();
    shift();
    shifted = true;
  }
  const int k = nodes_;  // index of the new node
  nodes_ += 1;
  z_.segment<kMheNoiseDim>(noise_index(k - 1)).setZero();
  z_.segment<kMheSlipDim>(slip_index(k)) = z_.segment<kMheSlipDim>(slip_index(k - 1));
  gnss_.col(k).setZero();
  steer_.col(k) = steer_.col(k - 1);
  gnss_valid_(k) = 1;  // pending: assumed valid in the Hessian
  newest_steer_known_ = false;
  return shifted;
}

bool MheProblem::set_newest_measurement(const MheMeasurement& m) noexcept {
  const int k = nodes_ - 1;
  Eigen::Vector4d y;
  y << m.tractor_position_m, m.trailer_position_m;
  bool ok = true;
  if (y.allFinite()) {
    gnss_.col(k) = y;
    gnss_valid_(k) = 1;
  } else {
    gnss_valid_(k) = 0;
    ok = false;
  }
  for (int j = 0; j < kInputDim; ++j) {
    if (std::isfinite(m.steer_rad(j))) {
      steer_(j, k) = m.steer_rad(j);
    } else {
      steer_(j, k) = k > 0 ? steer_(j, k - 1) : 0.0;
      ok = false;
    }
  }
  newest_steer_known_ = true;
  return ok;
}

Input MheProblem::interval_input(int k) const noexcept {
  if (options_.steer_hold == MheSteerHold::kZeroOrder) return steer_.col(k);
  if (k + 1 < nodes_ - 1 || newest_steer_known_) {
    return 0.5 * (steer_.col(k) + steer_.col(k + 1));
  }
  if (k >= 1) return 1.5 * steer_.col(k) - 0.5 * steer_.col(k - 1);
  return steer_.col(k);
}

void MheProblem::simulate(const double* z) noexcept {
  x_.col(0) = Eigen::Map<const State>(z);
  for (int k = 0; k + 1 < nodes_; ++k) {
    State xn = step_model(options_.model, x_.col(k), slip(z, k + 1), interval_input(k), model_,
                          options_.sample_time_s);
    xn(kPsiT) += z[noise_index(k)];
    xn(kPsiI) += z[noise_index(k) + 1];
    x_.col(k + 1) = xn;
  }
}

void MheProblem::simulate_newest(const double* z) noexcept {
  const int k = nodes_ - 1;
  if (k == 0) {
    x_.col(0) = Eigen::Map<const State>(z);
    return;
  }
  State xn = step_model(options_.model, x_.col(k - 1), slip(z, k), interval_input(k - 1), model_,
                        options_.sample_time_s);
  xn(kPsiT) += z[noise_index(k - 1)];
  xn(kPsiI) += z[noise_index(k - 1) + 1];
  x_.col(k) = xn;
}

void MheProblem::linearize(const double* z) noexcept {
  x_.col(0) = Eigen::Map<const State>(z);
  sens_.topLeftCorner<kStateDim, kStateDim>().setIdentity();
  Integrator::StateJac a;
  Integrator::InputJac b;
  State xn;
  for (int k = 0; k + 1 < nodes_; ++k) {
    step_model_with_jacobians(options_.model, x_.col(k), slip(z, k + 1), interval_input(k), model_,
                              options_.sample_time_s, xn, a, b);
    const int wk = noise_index(k);
    xn(kPsiT) += z[wk];
    xn(kPsiI) += z[wk + 1];
    x_.col(k + 1) = xn;
    const int c = state_width(k), c1 = state_width(k + 1);
    const int r0 = kStateDim * k, r1 = kStateDim * (k + 1);
    sens_.middleRows<kStateDim>(r1).leftCols(c).noalias() =
        a.lazyProduct(sens_.middleRows<kStateDim>(r0).leftCols(c));
    sens_.middleRows<kStateDim>(r1).middleCols(c, c1 - c).setZero();
    sens_(r1 + kPsiT, wk) = 1.0;
    sens_(r1 + kPsiI, wk + 1) = 1.0;
    sens_.block<kStateDim, kMheSlipDim>(r1, slip_index(k + 1)) = b;
  }
}

double MheProblem::cost(const double* z) noexcept {
  simulate(z);
  double v = 0.0;
  for (int k = 0; k < nodes_; ++k) {
    if (gnss_valid_(k) == 0) continue;
    for (int r = 0; r < kMheGnssDim; ++r) {
      const double e = x_(kGnssRow[r], k) - gnss_(r, k);
      v += gnss_weight_(r) * e * e;
    }
  }
  for (int k = 1; k < nodes_; ++k) {
    const SlipVec d = slip(z, k) - slip(z, k - 1);
    v += d.cwiseAbs2().dot(walk_weight_);
  }
  for (int k = 0; k + 1 < nodes_; ++k) {
    const double w0 = z[noise_index(k)], w1 = z[noise_index(k) + 1];
    v += noise_weight_ * (w0 * w0 + w1 * w1);
  }
  const NodeVec d = Eigen::Map<const NodeVec>(z) - prior_;
  v += d.dot(prior_weight_ * d);
  return 0.5 * v;
}

void MheProblem::hessian(Eigen::Ref<Eigen::MatrixXd> h) const noexcept {
  const int n = size();
  auto hh = h.topLeftCorner(n, n);
  hh.setZero();
  for (int k = 0; k < nodes_; ++k) {
    if (gnss_valid_(k) == 0) continue;
    const int c = state_width(k);
    for (int r = 0; r < kMheGnssDim; ++r) {
      hh.topLeftCorner(c, c).selfadjointView<Eigen::Lower>().rankUpdate(
          sens_.row(kStateDim * k + kGnssRow[r]).head(c).transpose(), gnss_weight_(r));
    }
  }
  for (int k = 1; k < nodes_; ++k) {
    const int a = slip_index(k - 1), b = slip_index(k);
    for (int j = 0; j < kMheSlipDim; ++j) {
      hh(a + j, a + j) += walk_weight_(j);
      hh(b + j, b + j) += walk_weight_(j);
      hh(b + j, a + j) -= walk_weight_(j);
    }
  }
  for (int k = 0; k + 1 < nodes_; ++k) {
    hh(noise_index(k), noise_index(k)) += noise_weight_;
    hh(noise_index(k) + 1, noise_index(k) + 1) += noise_weight_;
  }
  hh.topLeftCorner<kMheNodeDim, kMheNodeDim>().triangularView<Eigen::Lower>() += prior_weight_;
}

void MheProblem::add_newest_gnss_gradient(Eigen::Ref<Eigen::VectorXd> g) const noexcept {
  const int k = nodes_ - 1;
  if (gnss_valid_(k) == 0) return;
  const int c = state_width(k);
  for (int r = 0; r < kMheGnssDim; ++r) {
    const double e = gnss_weight_(r) * (x_(kGnssRow[r], k) - gnss_(r, k));
    g.head(c) += e * sens_.row(kStateDim * k + kGnssRow[r]).head(c).transpose();
  }
}

void MheProblem::gradient(const double* z, bool include_newest_gnss,
                          Eigen::Ref<Eigen::VectorXd> g) const noexcept {
  const int n = size();
  g.head(n).setZero();
  const int last = include_newest_gnss ? nodes_ : nodes_ - 1;
  for (int k = 0; k < last; ++k) {
    if (gnss_valid_(k) == 0) continue;
    const int c = state_width(k);
    for (int r = 0; r < kMheGnssDim; ++r) {
      const double e = gnss_weight_(r) * (x_(kGnssRow[r], k) - gnss_(r, k));
      g.head(c) += e * sens_.row(kStateDim * k + kGnssRow[r]).head(c).transpose();
    }
  }
  for (int k = 1; k < nodes_; ++k) {
    const SlipVec d = (slip(z, k) - slip(z, k - 1)).cwiseProduct(walk_weight_);
    g.segment<kMheSlipDim>(slip_index(k)) += d;
    g.segment<kMheSlipDim>(slip_index(k - 1)) -= d;
  }
  for (int k = 0; k + 1 < nodes_; ++k) {
    g(noise_index(k)) += noise_weight_ * z[noise_index(k)];
    g(noise_index(k) + 1) += noise_weight_ * z[noise_index(k) + 1];
  }
  const NodeVec d = Eigen::Map<const NodeVec>(z) - prior_;
  g.head<kMheNodeDim>().noalias() += prior_weight_ * d;
}

void MheProblem::variable_bounds(double* lower, double* upper) const noexcept {
  const int n = size();
  for (int i = 0; i < n; ++i) {
    lower[i] = -kInf;
    upper[i] = kInf;
  }
  for (int k = 0; k < nodes_; ++k) {
    for (int j = 0; j < kMheSlipDim; ++j) {
      lower[slip_index(k) + j] = options_.slip_min;
      upper[slip_index(k) + j] = options_.slip_max;
    }
  }
}

void MheProblem::step_bounds(const double* z, Eigen::Ref<Eigen::VectorXd> lower,
                             Eigen::Ref<Eigen::VectorXd> upper) const noexcept {
  variable_bounds(lower.data(), upper.data());
  for (int k = 0; k < nodes_; ++k) {
    for (int j = 0; j < kMheSlipDim; ++j) {
      const int i = slip_index(k) + j;
      lower(i) -= z[i];
      upper(i) -= z[i];
    }
  }
}

void MheProblem::clamp_slip(double* z) const noexcept {
  for (int k = 0; k < nodes_; ++k) {
    for (int j = 0; j < kMheSlipDim; ++j) {
      double& v = z[slip_index(k) + j];
      v = std::clamp(v, options_.slip_min, options_.slip_max);
    }
  }
}

void MheProblem::update_arrival_cost() noexcept {
  simulate(z_.data());
  const State x0 = x_.col(0);
  const SlipVec p1 = slip(z_.data(), 1);
  State f;
  Integrator::StateJac a;
  Integrator::InputJac b;
  step_model_with_jacobians(options_.model, x0, p1, interval_input(0), model_,
                            options_.sample_time_s, f, a, b);
  // Measurement update of node 0 (GNSS is linear in the state).
  NodeMat info = prior_weight_;
  NodeVec rhs = prior_weight_ * prior_;
  if (gnss_valid_(0) != 0) {
    for (int r = 0; r < kMheGnssDim; ++r) {
      info(kGnssRow[r], kGnssRow[r]) += gnss_weight_(r);
      rhs(kGnssRow[r]) += gnss_weight_(r) * gnss_(r, 0);
    }
  }
  const Eigen::LLT<NodeMat> info_llt(info);
  NodeVec m0 = info_llt.solve(rhs);
  const NodeMat cov0 = info_llt.solve(NodeMat::Identity());
  // Propagation through the chain linearised at (x_0, p_1).
  NodeMat phi = NodeMat::Identity();
  phi.topLeftCorner<kStateDim, kStateDim>() = a;
  phi.topRightCorner<kStateDim, kMheSlipDim>() = b;
  Eigen::Matrix<double, kMheNodeDim, kMheBlockDim> gamma =
      Eigen::Matrix<double, kMheNodeDim, kMheBlockDim>::Zero();
  gamma(kPsiT, 0) = 1.0;
  gamma(kPsiI, 1) = 1.0;
  gamma.topRightCorner<kStateDim, kMheSlipDim>() = b;
  gamma.bottomRightCorner<kMheSlipDim, kMheSlipDim>().setIdentity();
  Eigen::Matrix<double, kMheBlockDim, 1> q;
  const double sw2 = options_.yaw_noise_sigma_rad * options_.yaw_noise_sigma_rad;
  q << sw2, sw2, walk_weight_.cwiseInverse();
  NodeMat cov1 = phi * cov0 * phi.transpose();
  cov1.noalias() += gamma * q.asDiagonal() * gamma.transpose();
  cov1 += covariance_floor().asDiagonal();
  cov1 = (0.5 * (cov1 + cov1.transpose())).eval();
  NodeVec m1;
  m1.head<kStateDim>() = f + a * (m0.head<kStateDim>() - x0) + b * (m0.tail<kMheSlipDim>() - p1);
  m1.tail<kMheSlipDim>() = m0.tail<kMheSlipDim>();
  const Eigen::LLT<NodeMat> cov_llt(cov1);
  NodeMat weight = cov_llt.solve(NodeMat::Identity());
  weight = (0.5 * (weight + weight.transpose())).eval();
  const bool ok = info_llt.info() == Eigen::Success && cov_llt.info() == Eigen::Success &&
                  m1.allFinite() && weight.allFinite() && (weight.diagonal().array() > 0.0).all();
  if (ok) {
    prior_ = m1;
    prior_weight_ = weight;
  } else {
    prior_.head<kStateDim>() = x_.col(1);
    prior_.tail<kMheSlipDim>() = p1;
    prior_weight_ = initial_weight_;
  }
  for (int j = 0; j < kMheSlipDim; ++j) {
    prior_(kStateDim + j) = std::clamp(prior_(kStateDim + j), options_.slip_min, options_.slip_max);
  }
}

void MheProblem::shift() noexcept {
  // x_ holds the simulation of z_ (update_arrival_cost ran simulate()).
  z_.head<kStateDim>() = x_.col(1);
  z_.segment<kMheSlipDim>(slip_index(0)) = z_.segment<kMheSlipDim>(slip_index(1));
  for (int j = 0; j + 2 < nodes_; ++j) {
    z_.segment<kMheBlockDim>(noise_index(j)) = z_.segment<kMheBlockDim>(noise_index(j + 1));
  }
  for (int k = 0; k + 1 < nodes_; ++k) {
    gnss_.col(k) = gnss_.col(k + 1);
    steer_.col(k) = steer_.col(k + 1);
    gnss_valid_(k) = gnss_valid_(k + 1);
    x_.col(k) = x_.col(k + 1);
  }
  nodes_ -= 1;
}

}  // namespace hitch::control::detail

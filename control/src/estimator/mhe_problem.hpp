#pragma once
// Private to hitch_control: the MHE window NLP of moving_horizon_estimator.hpp (data, iterate,
// arrival cost; cost, Gauss-Newton gradient and Hessian at any z), shared by the RTI and the
// Ipopt reference. Everything is sized in the constructor; no member function allocates.

#include <Eigen/Core>

#include "hitch/control/estimator/moving_horizon_estimator.hpp"

namespace hitch::control::detail {

inline constexpr int kMheNodeDim = 9;                            // s_k = (x_k, p_k)
inline constexpr int kMheNoiseDim = 2;                           // w_k on (psi_t, psi_i)
inline constexpr int kMheSlipDim = 3;                            // p_k = (mu, kappa, eta)
inline constexpr int kMheBlockDim = kMheNoiseDim + kMheSlipDim;  // [w_{k-1}, p_k]
inline constexpr int kMheGnssDim = 4;                            // (P_t, P_i)

using NodeVec = Eigen::Matrix<double, kMheNodeDim, 1>;
using NodeMat = Eigen::Matrix<double, kMheNodeDim, kMheNodeDim>;
using SlipVec = Eigen::Matrix<double, kMheSlipDim, 1>;

class MheProblem {
 public:
  MheProblem(const ModelParameters& nominal, const MheOptions& options);

  // --- layout ---
  int nodes() const noexcept { return nodes_; }
  int max_nodes() const noexcept { return max_nodes_; }
  bool full() const noexcept { return nodes_ == max_nodes_; }
  int size() const noexcept { return size_for(nodes_); }
  static int size_for(int nodes) noexcept { return kMheNodeDim + kMheBlockDim * (nodes - 1); }
  /// Index of p_k in z.
  static int slip_index(int k) noexcept {
    return k == 0 ? kStateDim : kMheNodeDim + kMheBlockDim * (k - 1) + kMheNoiseDim;
  }
  /// Index of w_k (noise of interval k -> k+1) in z.
  static int noise_index(int k) noexcept { return kMheNodeDim + kMheBlockDim * k; }
  /// Columns of z that x_k depends on (a prefix of z).
  static int state_width(int k) noexcept { return k == 0 ? kStateDim : size_for(k + 1); }

  // --- window management ---
  /// Empty window, arrival cost centred at (x, p) with the options' prior weight.
  void reset(const State& x, const SlipVec& p) noexcept;
  /// Adds a node for the coming measurement: when full, first updates the arrival cost and
  /// shifts out node 0. The new stage starts at w = 0 and the previous slip; its GNSS is
  /// pending (counted in the Hessian, not in the gradient) and its steering unknown.
  /// Returns true when the window was shifted.
  bool add_node() noexcept;
  /// Stores the newest node's measurement. Non-finite GNSS marks the node as without GNSS;
  /// a non-finite steering component is replaced by the previous node's. Returns false for
  /// any non-finite entry.
  bool set_newest_measurement(const MheMeasurement& m) noexcept;

  // --- evaluation ---
  /// Forward simulation of z into states() (n = size() entries).
  void simulate(const double* z) noexcept;
  /// Only the newest node, from states() of the node before (after a steering update).
  void simulate_newest(const double* z) noexcept;
  /// simulate() plus the sensitivities G_k = dx_k/dz.
  void linearize(const double* z) noexcept;
  /// V(z) (runs simulate()).
  double cost(const double* z) noexcept;
  /// Gauss-Newton Hessian J^T J (full symmetric n x n) at the last linearize().
  void hessian(Eigen::Ref<Eigen::MatrixXd> h) const noexcept;
  /// Gradient J^T r at z and the last linearize() (states() must belong to z). With
  /// include_newest_gnss = false the newest node's GNSS residual is left out.
  void gradient(const double* z, bool include_newest_gnss,
                Eigen::Ref<Eigen::VectorXd> g) const noexcept;
  /// Adds the newest node's GNSS residual gradient (nothing if it has no valid GNSS).
  void add_newest_gnss_gradient(Eigen::Ref<Eigen::VectorXd> g) const noexcept;
  /// Box bounds of the step dz at z (+-inf for states and noise).
  void step_bounds(const double* z, Eigen::Ref<Eigen::VectorXd> lower,
                   Eigen::Ref<Eigen::VectorXd> upper) const noexcept;
  /// Box bounds of z itself.
  void variable_bounds(double* lower, double* upper) const noexcept;
  /// Clamps every p_k of z into the bounds.
  void clamp_slip(double* z) const noexcept;

  // --- access ---
  Eigen::VectorXd& iterate() noexcept { return z_; }
  const Eigen::VectorXd& iterate() const noexcept { return z_; }
  State state(int k) const noexcept { return x_.col(k); }
  SlipVec slip(const double* z, int k) const noexcept {
    return Eigen::Map<const SlipVec>(z + slip_index(k));
  }
  const NodeVec& prior() const noexcept { return prior_; }
  const NodeMat& prior_weight() const noexcept { return prior_weight_; }
  const MheOptions& options() const noexcept { return options_; }

 private:
  Input interval_input(int k) const noexcept;
  void update_arrival_cost() noexcept;
  void shift() noexcept;

  ModelParameters model_;
  MheOptions options_;
  int max_nodes_;
  int nodes_ = 0;
  bool newest_steer_known_ = false;
  Eigen::Vector4d gnss_weight_;  // 1/sigma^2 for (x_t, y_t, x_i, y_i)
  SlipVec walk_weight_;          // 1/sigma_p^2
  double noise_weight_;          // 1/sigma_w^2
  NodeMat initial_weight_;
  // Data per node.
  Eigen::Matrix<double, kMheGnssDim, Eigen::Dynamic> gnss_;
  Eigen::Matrix<double, kInputDim, Eigen::Dynamic> steer_;
  Eigen::Matrix<int, 1, Eigen::Dynamic> gnss_valid_;  // 1 valid/pending, 0 missing
  // Iterate, arrival cost, simulation and sensitivities.
  Eigen::VectorXd z_;
  NodeVec prior_ = NodeVec::Zero();
  NodeMat prior_weight_ = NodeMat::Identity();
  Eigen::Matrix<double, kStateDim, Eigen::Dynamic> x_;
  Eigen::MatrixXd sens_;  // rows 6k..6k+5: G_k (6 x n)
};

}  // namespace hitch::control::detail

#include "hitch/control/ocp/ocp_problem.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace hitch::control {

namespace {

void require(bool ok, const char* prefix, const char* field, const char* what) {
  if (!ok) throw std::invalid_argument(std::string(prefix) + "." + field + " " + what);
}

bool finite_nonneg(const Eigen::VectorXd& v) { return v.allFinite() && (v.array() >= 0.0).all(); }

}  // namespace

void OcpDefinition::validate(const char* prefix) const {
  require(model != nullptr, prefix, "model", "must be set");
  require(horizon_steps >= 1, prefix, "horizon_steps", "must be >= 1");
  require(state_weight.size() == nx() && finite_nonneg(state_weight), prefix, "state_weight",
          "must have one finite value >= 0 per state");
  require(terminal_weight.size() == nx() && finite_nonneg(terminal_weight), prefix,
          "terminal_weight", "must have one finite value >= 0 per state");
  require(
      input_weight.size() == nu() && input_weight.allFinite() && (input_weight.array() > 0.0).all(),
      prefix, "input_weight", "must have one finite value > 0 per input");
  require(input_min.size() == nu() && input_max.size() == nu() && input_min.allFinite() &&
              input_max.allFinite() && (input_min.array() < input_max.array()).all(),
          prefix, "input_min/input_max", "must be finite with input_min < input_max");
}

OcpData OcpData::allocate(const OcpDefinition& def) {
  const int n = def.horizon_steps;
  OcpData d;
  d.x0 = Eigen::VectorXd::Zero(def.nx());
  d.state_ref = Eigen::MatrixXd::Zero(def.nx(), n + 1);
  d.input_ref = Eigen::MatrixXd::Zero(def.nu(), n);
  d.stage_params = Eigen::MatrixXd::Zero(def.np(), n);
  d.model = def.parameters;
  return d;
}

bool OcpData::all_finite() const noexcept {
  return x0.allFinite() && state_ref.allFinite() && input_ref.allFinite() &&
         stage_params.allFinite() && std::isfinite(model.speed_mps) &&
         std::isfinite(model.slip.mu) && std::isfinite(model.slip.kappa) &&
         std::isfinite(model.slip.eta);
}

OcpSolution OcpSolution::allocate(const OcpDefinition& def) {
  const int n = def.horizon_steps;
  OcpSolution s;
  s.x = Eigen::MatrixXd::Zero(def.nx(), n + 1);
  s.u = Eigen::MatrixXd::Zero(def.nu(), n);
  s.lambda = Eigen::MatrixXd::Zero(def.nx(), n + 1);
  s.bound_lower = Eigen::MatrixXd::Zero(def.nu(), n);
  s.bound_upper = Eigen::MatrixXd::Zero(def.nu(), n);
  return s;
}

void OcpSolution::shift(const OcpDefinition& def, const OcpData& data) noexcept {
  const int n = def.horizon_steps;
  for (int k = 0; k < n; ++k) {
    x.col(k) = x.col(k + 1);
    lambda.col(k) = lambda.col(k + 1);
  }
  for (int k = 0; k + 1 < n; ++k) {
    u.col(k) = u.col(k + 1);
    bound_lower.col(k) = bound_lower.col(k + 1);
    bound_upper.col(k) = bound_upper.col(k + 1);
  }
  // x.col(n-1) now holds the old x_N; extend by one step with the repeated last input.
  def.model->step(x.col(n - 1).data(), u.col(n - 1).data(), data.stage_params.col(n - 1).data(),
                  data.model, x.col(n).data());
}

void OcpSolution::initialize_by_rollout(const OcpDefinition& def, const OcpData& data) noexcept {
  u = data.input_ref;
  rollout_inputs(def, data);
}

void OcpSolution::rollout_inputs(const OcpDefinition& def, const OcpData& data) noexcept {
  const int n = def.horizon_steps;
  x.col(0) = data.x0;
  for (int k = 0; k < n; ++k) {
    u.col(k) = u.col(k).cwiseMax(def.input_min).cwiseMin(def.input_max);
    def.model->step(x.col(k).data(), u.col(k).data(), data.stage_params.col(k).data(), data.model,
                    x.col(k + 1).data());
  }
  lambda.setZero();
  bound_lower.setZero();
  bound_upper.setZero();
  valid = true;
}

double ocp_cost(const OcpDefinition& def, const OcpData& data, const Eigen::MatrixXd& x,
                const Eigen::MatrixXd& u) {
  const int n = def.horizon_steps;
  double cost = 0.0;
  for (int k = 0; k < n; ++k) {
    cost += (x.col(k) - data.state_ref.col(k)).array().square().matrix().dot(def.state_weight);
    cost += (u.col(k) - data.input_ref.col(k)).array().square().matrix().dot(def.input_weight);
  }
  cost += (x.col(n) - data.state_ref.col(n)).array().square().matrix().dot(def.terminal_weight);
  return cost;
}

}  // namespace hitch::control

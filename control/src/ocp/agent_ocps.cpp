#include "hitch/control/ocp/agent_ocps.hpp"

#include <cmath>
#include <initializer_list>
#include <stdexcept>
#include <string>

#include "hitch/control/model/actuator_lag.hpp"
#include "ocp/rk4_ocp_model.hpp"

namespace hitch::control {

namespace {

template <std::size_t N>
void require_weights(const std::array<double, N>& w, const char* field, bool strictly_positive) {
  for (double v : w) {
    if (!std::isfinite(v) || v < 0.0 || (strictly_positive && v <= 0.0)) {
      throw std::invalid_argument(std::string("weights.") + field + " must be finite and " +
                                  (strictly_positive ? "> 0" : ">= 0"));
    }
  }
}

void require_positive(double v, const char* prefix, const char* field) {
  if (!std::isfinite(v) || v <= 0.0) {
    throw std::invalid_argument(std::string(prefix) + field + " must be finite and > 0");
  }
}

using Kin = PredictionKinematics;

/// The agent's OCP skeleton for model `Dyn`: discretisation, horizon, constant model
/// parameters, and the lag states' (zero) weights appended to the given kinematic weights.
template <class Dyn>
OcpDefinition skeleton(const HorizonOptions& h, const PredictionModelOptions& m) {
  OcpDefinition d;
  d.model = make_rk4_model<Dyn>(h.dt_s, h.integrator_substeps);
  d.horizon_steps = h.horizon_steps;
  d.parameters = m.parameters();
  return d;
}

/// skeleton() of the agent whose models are Plain<K> (no lag) and Lagged<K>, as chosen by
/// `m` (kinematics, actuator_lag).
template <template <Kin> class Plain, template <Kin> class Lagged>
OcpDefinition skeleton_for(const HorizonOptions& h, const PredictionModelOptions& m) {
  h.validate();
  m.validate();
  if (m.actuator_lag) {
    return m.kinematics == Kin::kPaper ? skeleton<Lagged<Kin::kPaper>>(h, m)
                                       : skeleton<Lagged<Kin::kSteeredAxle>>(h, m);
  }
  return m.kinematics == Kin::kPaper ? skeleton<Plain<Kin::kPaper>>(h, m)
                                     : skeleton<Plain<Kin::kSteeredAxle>>(h, m);
}

/// The tractor is the same in both kinematics: adapters so that skeleton_for() applies.
template <Kin>
struct TractorOf : TractorDynamics {};
template <Kin>
struct LaggedTractorOf : LaggedTractorDynamics {};

/// Weights over the agent's states: `kinematic` for the kinematic states, 0 for the lag states.
Eigen::VectorXd state_weights(const OcpDefinition& d, std::initializer_list<double> kinematic) {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(d.nx());
  int i = 0;
  for (double w : kinematic) v(i++) = w;
  return v;
}

Eigen::VectorXd scalar(double v) { return Eigen::VectorXd::Constant(1, v); }

}  // namespace

void HorizonOptions::validate() const {
  if (horizon_steps < 1) throw std::invalid_argument("horizon.horizon_steps (N) must be >= 1");
  if (!std::isfinite(dt_s) || dt_s <= 0.0) {
    throw std::invalid_argument("horizon.dt_s (Ts) must be finite and > 0");
  }
  if (integrator_substeps < 1) {
    throw std::invalid_argument("horizon.integrator_substeps must be >= 1");
  }
}

void PredictionModelOptions::validate() const {
  if (kinematics != Kin::kSteeredAxle && kinematics != Kin::kPaper) {
    throw std::invalid_argument("model.kinematics is unknown");
  }
  require_positive(geometry.tractor_wheelbase_m, "model.", "geometry.tractor_wheelbase_m");
  require_positive(geometry.trailer_drawbar_m, "model.", "geometry.trailer_drawbar_m");
  require_positive(geometry.hitch_offset_m, "model.", "geometry.hitch_offset_m");
  require_positive(speed_mps, "model.", "speed_mps");
  require_positive(lag.tractor_time_constant_s, "model.", "lag.tractor_time_constant_s");
  require_positive(lag.trailer_time_constant_s, "model.", "lag.trailer_time_constant_s");
}

ModelParameters PredictionModelOptions::parameters() const noexcept {
  ModelParameters p;
  p.geometry = geometry;
  p.speed_mps = speed_mps;
  p.lag = lag;
  return p;
}

NmpcWeights paper_weights() noexcept {
  NmpcWeights w;
  w.centralized_q = {1, 1, 0, 0.001, 0.001, 0};
  w.centralized_r = {10, 0.01};
  w.centralized_s = {10, 10, 0, 0.01, 0.01, 0};
  w.tractor_q = {1, 1, 0};
  w.tractor_r = 10.0;
  w.tractor_s = {10, 10, 0};
  w.trailer_q = {1, 1, 0};
  w.trailer_r = 10.0;
  w.trailer_s = {10, 10, 0};
  w.rho_tractor = 1.0;
  w.rho_trailer = 1.0;
  return w;
}

void NmpcWeights::validate() const {
  require_weights(centralized_q, "centralized_q", false);
  require_weights(centralized_r, "centralized_r", true);
  require_weights(centralized_s, "centralized_s", false);
  require_weights(tractor_q, "tractor_q", false);
  require_weights(tractor_s, "tractor_s", false);
  require_weights(trailer_q, "trailer_q", false);
  require_weights(trailer_s, "trailer_s", false);
  require_positive(tractor_r, "weights.", "tractor_r");
  require_positive(trailer_r, "weights.", "trailer_r");
  require_positive(rho_tractor, "weights.", "rho_tractor");
  require_positive(rho_trailer, "weights.", "rho_trailer");
}

OcpDefinition make_centralized_ocp(const HorizonOptions& h, const PredictionModelOptions& model,
                                   const NmpcWeights& w, const SteeringLimits& limits) {
  w.validate();
  OcpDefinition d = skeleton_for<FullDynamicsT, LaggedFullDynamicsT>(h, model);
  const auto& q = w.centralized_q;
  const auto& s = w.centralized_s;
  d.state_weight = state_weights(d, {q[0], q[1], q[2], q[3], q[4], q[5]});
  d.terminal_weight = state_weights(d, {s[0], s[1], s[2], s[3], s[4], s[5]});
  d.input_weight = Eigen::Vector2d(w.centralized_r[0], w.centralized_r[1]);
  d.input_max = Eigen::Vector2d(limits.tractor_max_rad, limits.trailer_max_rad);
  d.input_min = -d.input_max;
  d.validate("centralized");
  return d;
}

OcpDefinition make_decentralized_tractor_ocp(const HorizonOptions& h,
                                             const PredictionModelOptions& model,
                                             const NmpcWeights& w, const SteeringLimits& limits) {
  w.validate();
  OcpDefinition d = skeleton_for<TractorOf, LaggedTractorOf>(h, model);
  d.state_weight = state_weights(d, {w.tractor_q[0], w.tractor_q[1], w.tractor_q[2]});
  d.terminal_weight = state_weights(d, {w.tractor_s[0], w.tractor_s[1], w.tractor_s[2]});
  d.input_weight = scalar(w.tractor_r);
  d.input_max = scalar(limits.tractor_max_rad);
  d.input_min = -d.input_max;
  d.validate("decentralized_tractor");
  return d;
}

OcpDefinition make_decentralized_trailer_ocp(const HorizonOptions& h,
                                             const PredictionModelOptions& model,
                                             const NmpcWeights& w, const SteeringLimits& limits) {
  w.validate();
  OcpDefinition d =
      skeleton_for<DecoupledTrailerDynamicsT, LaggedDecoupledTrailerDynamicsT>(h, model);
  d.state_weight = state_weights(d, {w.trailer_q[0], w.trailer_q[1], w.trailer_q[2]});
  d.terminal_weight = state_weights(d, {w.trailer_s[0], w.trailer_s[1], w.trailer_s[2]});
  d.input_weight = scalar(w.trailer_r);
  d.input_max = scalar(limits.trailer_max_rad);
  d.input_min = -d.input_max;
  d.validate("decentralized_trailer");
  return d;
}

OcpDefinition make_distributed_tractor_ocp(const HorizonOptions& h,
                                           const PredictionModelOptions& model,
                                           const NmpcWeights& w, const SteeringLimits& limits) {
  w.validate();
  OcpDefinition d = skeleton_for<CooperativeDynamicsT, LaggedCooperativeDynamicsT>(h, model);
  const double r1 = w.rho_tractor, r2 = w.rho_trailer;
  const auto& qt = w.tractor_q;
  const auto& qi = w.trailer_q;
  const auto& st = w.tractor_s;
  const auto& si = w.trailer_s;
  d.state_weight =
      state_weights(d, {r1 * qt[0], r1 * qt[1], r1 * qt[2], r2 * qi[0], r2 * qi[1], r2 * qi[2]});
  d.terminal_weight =
      state_weights(d, {r1 * st[0], r1 * st[1], r1 * st[2], r2 * si[0], r2 * si[1], r2 * si[2]});
  d.input_weight = scalar(r1 * w.tractor_r);
  d.input_max = scalar(limits.tractor_max_rad);
  d.input_min = -d.input_max;
  d.validate("distributed_tractor");
  return d;
}

OcpDefinition make_distributed_trailer_ocp(const HorizonOptions& h,
                                           const PredictionModelOptions& model,
                                           const NmpcWeights& w, const SteeringLimits& limits) {
  w.validate();
  OcpDefinition d =
      skeleton_for<IndependentTrailerDynamicsT, LaggedIndependentTrailerDynamicsT>(h, model);
  // No weight on the carried tractor yaw (index 3).
  d.state_weight = state_weights(d, {w.trailer_q[0], w.trailer_q[1], w.trailer_q[2], 0.0});
  d.terminal_weight = state_weights(d, {w.trailer_s[0], w.trailer_s[1], w.trailer_s[2], 0.0});
  d.input_weight = scalar(w.trailer_r);
  d.input_max = scalar(limits.trailer_max_rad);
  d.input_min = -d.input_max;
  d.validate("distributed_trailer");
  return d;
}

}  // namespace hitch::control

#include "hitch/control/ocp/agent_ocps.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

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

void require_positive(double v, const char* field) {
  if (!std::isfinite(v) || v <= 0.0) {
    throw std::invalid_argument(std::string("weights.") + field + " must be finite and > 0");
  }
}

template <class Dyn>
OcpDefinition base_definition(const HorizonOptions& h) {
  h.validate();
  OcpDefinition d;
  d.model = make_rk4_model<Dyn>(h.dt_s, h.integrator_substeps);
  d.horizon_steps = h.horizon_steps;
  return d;
}

template <std::size_t N>
Eigen::VectorXd vec(const std::array<double, N>& a, double scale = 1.0) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(N));
  for (std::size_t i = 0; i < N; ++i) v(static_cast<Eigen::Index>(i)) = scale * a[i];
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

void NmpcWeights::validate() const {
  require_weights(centralized_q, "centralized_q", false);
  require_weights(centralized_r, "centralized_r", true);
  require_weights(centralized_s, "centralized_s", false);
  require_weights(tractor_q, "tractor_q", false);
  require_weights(tractor_s, "tractor_s", false);
  require_weights(trailer_q, "trailer_q", false);
  require_weights(trailer_s, "trailer_s", false);
  require_positive(tractor_r, "tractor_r");
  require_positive(trailer_r, "trailer_r");
  require_positive(rho_tractor, "rho_tractor");
  require_positive(rho_trailer, "rho_trailer");
}

OcpDefinition make_centralized_ocp(const HorizonOptions& h, const NmpcWeights& w,
                                   const SteeringLimits& limits) {
  w.validate();
  OcpDefinition d = base_definition<FullDynamics>(h);
  d.state_weight = vec(w.centralized_q);
  d.input_weight = vec(w.centralized_r);
  d.terminal_weight = vec(w.centralized_s);
  d.input_max = Eigen::Vector2d(limits.tractor_max_rad, limits.trailer_max_rad);
  d.input_min = -d.input_max;
  d.validate("centralized");
  return d;
}

OcpDefinition make_decentralized_tractor_ocp(const HorizonOptions& h, const NmpcWeights& w,
                                             const SteeringLimits& limits) {
  w.validate();
  OcpDefinition d = base_definition<TractorDynamics>(h);
  d.state_weight = vec(w.tractor_q);
  d.input_weight = scalar(w.tractor_r);
  d.terminal_weight = vec(w.tractor_s);
  d.input_max = scalar(limits.tractor_max_rad);
  d.input_min = -d.input_max;
  d.validate("decentralized_tractor");
  return d;
}

OcpDefinition make_decentralized_trailer_ocp(const HorizonOptions& h, const NmpcWeights& w,
                                             const SteeringLimits& limits) {
  w.validate();
  OcpDefinition d = base_definition<DecoupledTrailerDynamics>(h);
  d.state_weight = vec(w.trailer_q);
  d.input_weight = scalar(w.trailer_r);
  d.terminal_weight = vec(w.trailer_s);
  d.input_max = scalar(limits.trailer_max_rad);
  d.input_min = -d.input_max;
  d.validate("decentralized_trailer");
  return d;
}

OcpDefinition make_distributed_tractor_ocp(const HorizonOptions& h, const NmpcWeights& w,
                                           const SteeringLimits& limits) {
  w.validate();
  OcpDefinition d = base_definition<CooperativeDynamics>(h);
  d.state_weight.resize(6);
  d.state_weight << vec(w.tractor_q, w.rho_tractor), vec(w.trailer_q, w.rho_trailer);
  d.terminal_weight.resize(6);
  d.terminal_weight << vec(w.tractor_s, w.rho_tractor), vec(w.trailer_s, w.rho_trailer);
  d.input_weight = scalar(w.rho_tractor * w.tractor_r);
  d.input_max = scalar(limits.tractor_max_rad);
  d.input_min = -d.input_max;
  d.validate("distributed_tractor");
  return d;
}

OcpDefinition make_distributed_trailer_ocp(const HorizonOptions& h, const NmpcWeights& w,
                                           const SteeringLimits& limits) {
  w.validate();
  OcpDefinition d = base_definition<IndependentTrailerDynamics>(h);
  d.state_weight.resize(4);
  d.state_weight << vec(w.trailer_q), 0.0;
  d.terminal_weight.resize(4);
  d.terminal_weight << vec(w.trailer_s), 0.0;
  d.input_weight = scalar(w.trailer_r);
  d.input_max = scalar(limits.trailer_max_rad);
  d.input_min = -d.input_max;
  d.validate("distributed_trailer");
  return d;
}

}  // namespace hitch::control

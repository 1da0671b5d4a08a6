#pragma once
/// \file
/// The OCP definitions of the five NMPC agents (paper, section III) from typed options.

#include <array>

#include "hitch/control/ocp/ocp_problem.hpp"
#include "hitch/control/types.hpp"

namespace hitch::control {

/// Horizon and discretisation shared by all agents (SPEC 4: 3 s horizon, Ts = 0.1 s, N = 30).
struct HorizonOptions {
  int horizon_steps = 30;       ///< N
  double dt_s = 0.1;            ///< Ts, also the control period.
  int integrator_substeps = 1;  ///< RK4 substeps per shooting interval.
  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// Weights of all agents. Defaults are the paper's (eq. 11 for CeNMPC, eq. 22 for the
/// subsystems; the paper's S has a 7th entry for its speed state, dropped here).
struct NmpcWeights {
  std::array<double, 6> centralized_q{1, 1, 0, 0.001, 0.001, 0};
  std::array<double, 2> centralized_r{10, 0.01};
  std::array<double, 6> centralized_s{10, 10, 0, 0.01, 0.01, 0};
  std::array<double, 3> tractor_q{1, 1, 0};  ///< Q_1, on (x_t, y_t, psi_t)
  double tractor_r = 10.0;                   ///< R_1, on delta_t
  std::array<double, 3> tractor_s{10, 10, 0};
  std::array<double, 3> trailer_q{1, 1, 0};  ///< Q_2, on (x_i, y_i, psi_i)
  double trailer_r = 10.0;                   ///< R_2, on delta_i
  std::array<double, 3> trailer_s{10, 10, 0};
  double rho_tractor = 1.0;  ///< rho_1 of eq. (28)
  double rho_trailer = 1.0;  ///< rho_2 of eq. (28)
  /// Throws std::invalid_argument naming the field (NaN, negative, R not > 0, rho not > 0).
  void validate() const;
};

/// CeNMPC: FullDynamics, u = (delta_t, delta_i).
OcpDefinition make_centralized_ocp(const HorizonOptions& h, const NmpcWeights& w,
                                   const SteeringLimits& limits);
/// DeNMPC tractor: TractorDynamics, x = (x_t, y_t, psi_t), u = delta_t.
OcpDefinition make_decentralized_tractor_ocp(const HorizonOptions& h, const NmpcWeights& w,
                                             const SteeringLimits& limits);
/// DeNMPC trailer: DecoupledTrailerDynamics, x = (x_i, y_i, psi_i), u = delta_i, p = psi_t.
OcpDefinition make_decentralized_trailer_ocp(const HorizonOptions& h, const NmpcWeights& w,
                                             const SteeringLimits& limits);
/// cDiNMPC tractor (eq. 29): CooperativeDynamics, x = full state, u = delta_t, p = delta_i*;
/// cost rho_1 V_1 + rho_2 V_2 (V_2's input term is on delta_i*, a constant, and drops out).
OcpDefinition make_distributed_tractor_ocp(const HorizonOptions& h, const NmpcWeights& w,
                                           const SteeringLimits& limits);
/// iDiNMPC trailer (eq. 31): IndependentTrailerDynamics, x = (x_i, y_i, psi_i, psi_t),
/// u = delta_i, p = delta_t*; cost V_2 only (no weight on psi_t).
OcpDefinition make_distributed_trailer_ocp(const HorizonOptions& h, const NmpcWeights& w,
                                           const SteeringLimits& limits);

}  // namespace hitch::control

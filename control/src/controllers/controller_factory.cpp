#include <cmath>
#include <stdexcept>

#include "controllers/coordination.hpp"
#include "hitch/control/controllers/nmpc_controllers.hpp"

namespace hitch::control {

std::string_view to_string(ControllerStructure s) noexcept {
  switch (s) {
    case ControllerStructure::kCentralized: return "centralized";
    case ControllerStructure::kDecentralized: return "decentralized";
    case ControllerStructure::kDistributed: return "distributed";
  }
  return "unknown";
}

std::optional<ControllerStructure> parse_controller_structure(std::string_view name) noexcept {
  for (ControllerStructure s : kControllerStructures) {
    if (name == to_string(s)) return s;
  }
  return std::nullopt;
}

std::string_view to_string(SolverKind k) noexcept {
  switch (k) {
    case SolverKind::kRti: return "rti";
    case SolverKind::kIpopt: return "ipopt";
  }
  return "unknown";
}

std::optional<SolverKind> parse_solver_kind(std::string_view name) noexcept {
  for (SolverKind k : {SolverKind::kRti, SolverKind::kIpopt}) {
    if (name == to_string(k)) return k;
  }
  return std::nullopt;
}

ControllerOutput::ControllerOutput(int horizon_steps)
    : predicted_tractor_m(Eigen::Matrix<double, 2, Eigen::Dynamic>::Zero(2, horizon_steps + 1)),
      predicted_trailer_m(Eigen::Matrix<double, 2, Eigen::Dynamic>::Zero(2, horizon_steps + 1)) {}

namespace detail {
void hold_measured(const ControllerInput& in, const SteeringLimits& limits,
                   ControllerOutput& out) noexcept {
  auto clamp = [](double v, double max) {
    if (!std::isfinite(v)) return 0.0;
    return v < -max ? -max : (v > max ? max : v);
  };
  out.command.tractor_rad = clamp(in.measured_steer_rad(kDeltaT), limits.tractor_max_rad);
  out.command.trailer_rad = clamp(in.measured_steer_rad(kDeltaI), limits.trailer_max_rad);
  out.agents.count = 0;
  out.all_converged = false;
  out.preparation_wall_s = 0.0;
  out.feedback_wall_s = 0.0;
}
}  // namespace detail

void ControllerOptions::validate() const {
  horizon.validate();
  model.validate();
  weights.validate();
  if (!(std::isfinite(limits.tractor_max_rad) && limits.tractor_max_rad > 0.0 &&
        limits.tractor_max_rad < kPi / 2)) {
    throw std::invalid_argument("limits.tractor_max_rad must be in (0, pi/2)");
  }
  if (!(std::isfinite(limits.trailer_max_rad) && limits.trailer_max_rad > 0.0 &&
        limits.trailer_max_rad < kPi / 2)) {
    throw std::invalid_argument("limits.trailer_max_rad must be in (0, pi/2)");
  }
  if (solver != SolverKind::kRti && solver != SolverKind::kIpopt) {
    throw std::invalid_argument("controller.solver is unknown");
  }
  ipopt.validate();
  rti.validate();
}

SolverFactory make_solver_factory(const ControllerOptions& options) {
  options.validate();
  if (options.solver == SolverKind::kIpopt) {
    const IpoptOptions ipopt = options.ipopt;
    return [ipopt](const OcpDefinition& def) -> std::unique_ptr<OcpSolver> {
      return std::make_unique<IpoptSolver>(def, ipopt);
    };
  }
  const RtiOptions rti = options.rti;
  return [rti](const OcpDefinition& def) { return make_rti_solver(def, rti); };
}

std::unique_ptr<Controller> make_controller(const ControllerOptions& options, const Clock* clock,
                                            TaskRunner* runner) {
  return make_controller(options, make_solver_factory(options), clock, runner);
}

std::unique_ptr<Controller> make_controller(const ControllerOptions& options,
                                            const SolverFactory& solvers, const Clock* clock,
                                            TaskRunner* runner) {
  options.validate();
  if (!solvers) throw std::invalid_argument("controller: empty solver factory");
  switch (options.structure) {
    case ControllerStructure::kCentralized:
      return std::make_unique<CentralizedController>(
          options.horizon, options.model, options.weights, options.limits, solvers, clock, runner);
    case ControllerStructure::kDecentralized:
      return std::make_unique<DecentralizedController>(
          options.horizon, options.model, options.weights, options.limits, solvers, clock, runner);
    case ControllerStructure::kDistributed:
      return std::make_unique<DistributedController>(
          options.horizon, options.model, options.weights, options.limits, solvers, clock, runner);
  }
  throw std::invalid_argument("controller.structure is unknown");
}

}  // namespace hitch::control

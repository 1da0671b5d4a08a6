#pragma once
/// \file
/// The three NMPC structures of the paper as coordinators of agents, and a factory that builds
/// them from typed options.

#include <functional>
#include <memory>

#include "hitch/control/controllers/agent.hpp"
#include "hitch/control/controllers/controller.hpp"
#include "hitch/control/controllers/task_runner.hpp"
#include "hitch/control/ocp/agent_ocps.hpp"
#include "hitch/control/solvers/ipopt_solver.hpp"
#include "hitch/control/solvers/rti_solver.hpp"

namespace hitch::control {

/// CeNMPC (paper III-A): one OCP on the full model, both inputs.
class CentralizedController final : public Controller {
 public:
  CentralizedController(const HorizonOptions& horizon, const PredictionModelOptions& model,
                        const NmpcWeights& weights, const SteeringLimits& limits,
                        const SolverFactory& solvers, const Clock* clock,
                        TaskRunner* runner = nullptr);
  ControllerStructure structure() const noexcept override {
    return ControllerStructure::kCentralized;
  }
  int horizon_steps() const noexcept override { return horizon_.horizon_steps; }
  void reset() noexcept override;
  void prepare(const ControllerInput& predicted) noexcept override;
  void feedback(const ControllerInput& input, ControllerOutput& output) noexcept override;
  bool planned_inputs(Eigen::Matrix<double, 2, Eigen::Dynamic>& out) const noexcept override;
  bool warm_start(const Eigen::Matrix<double, 2, Eigen::Dynamic>& inputs) noexcept override;
  /// Read access for inspection and tests.
  const Agent& agent() const noexcept { return agent_; }

 private:
  HorizonOptions horizon_;
  SteeringLimits limits_;
  const Clock* clock_;
  bool prepared_ = false;
  double preparation_wall_s_ = 0.0;
  Agent agent_;
};

/// DeNMPC (paper III-B): tractor and trailer agents without communication; the trailer model
/// drops the coupling term and holds the current tractor yaw estimate in beta.
class DecentralizedController final : public Controller {
 public:
  DecentralizedController(const HorizonOptions& horizon, const PredictionModelOptions& model,
                          const NmpcWeights& weights, const SteeringLimits& limits,
                          const SolverFactory& solvers, const Clock* clock,
                          TaskRunner* runner = nullptr);
  ControllerStructure structure() const noexcept override {
    return ControllerStructure::kDecentralized;
  }
  int horizon_steps() const noexcept override { return horizon_.horizon_steps; }
  void reset() noexcept override;
  void prepare(const ControllerInput& predicted) noexcept override;
  void feedback(const ControllerInput& input, ControllerOutput& output) noexcept override;
  bool planned_inputs(Eigen::Matrix<double, 2, Eigen::Dynamic>& out) const noexcept override;
  bool warm_start(const Eigen::Matrix<double, 2, Eigen::Dynamic>& inputs) noexcept override;
  /// Read access for inspection and tests.
  const Agent& tractor_agent() const noexcept { return tractor_; }
  const Agent& trailer_agent() const noexcept { return trailer_; }

 private:
  HorizonOptions horizon_;
  SteeringLimits limits_;
  const Clock* clock_;
  TaskRunner* runner_;
  bool prepared_ = false;
  double preparation_wall_s_ = 0.0;
  Agent tractor_;
  Agent trailer_;
};

/// DiNMPC (paper III-C): cooperative tractor agent (eq. 29) and independent trailer agent
/// (eq. 31). Each uses the other's input plan from the previous sample, shifted by one step
/// (one exchange per sample, Jacobi-style, so the two solves are independent of each other).
class DistributedController final : public Controller {
 public:
  DistributedController(const HorizonOptions& horizon, const PredictionModelOptions& model,
                        const NmpcWeights& weights, const SteeringLimits& limits,
                        const SolverFactory& solvers, const Clock* clock,
                        TaskRunner* runner = nullptr);
  ControllerStructure structure() const noexcept override {
    return ControllerStructure::kDistributed;
  }
  int horizon_steps() const noexcept override { return horizon_.horizon_steps; }
  void reset() noexcept override;
  void prepare(const ControllerInput& predicted) noexcept override;
  void feedback(const ControllerInput& input, ControllerOutput& output) noexcept override;
  bool planned_inputs(Eigen::Matrix<double, 2, Eigen::Dynamic>& out) const noexcept override;
  bool warm_start(const Eigen::Matrix<double, 2, Eigen::Dynamic>& inputs) noexcept override;
  /// Read access for inspection and tests.
  const Agent& tractor_agent() const noexcept { return tractor_; }
  const Agent& trailer_agent() const noexcept { return trailer_; }

 private:
  HorizonOptions horizon_;
  SteeringLimits limits_;
  const Clock* clock_;
  TaskRunner* runner_;
  bool prepared_ = false;
  double preparation_wall_s_ = 0.0;
  Agent tractor_;
  Agent trailer_;
};

/// Which backend solves the agents' OCPs.
enum class SolverKind : std::uint8_t {
  kRti,    ///< Real-time iteration (solvers/rti_solver.hpp): the real-time path, the default.
  kIpopt,  ///< Ipopt to convergence (solvers/ipopt_solver.hpp): the reference.
};
std::string_view to_string(SolverKind k) noexcept;
std::optional<SolverKind> parse_solver_kind(std::string_view name) noexcept;

/// Everything needed to build a controller. validate() throws std::invalid_argument naming the
/// field.
struct ControllerOptions {
  ControllerStructure structure = ControllerStructure::kCentralized;
  HorizonOptions horizon;
  PredictionModelOptions model;
  NmpcWeights weights;
  SteeringLimits limits;
  SolverKind solver = SolverKind::kRti;
  IpoptOptions ipopt;
  RtiOptions rti;
  void validate() const;
};

/// Builds the controller (validates first). `clock` may be null (times are then 0); `runner`
/// may be null (agents run one after the other) and is used only with a backend whose solvers
/// may run concurrently (RTI, not Ipopt). Both must outlive the controller.
std::unique_ptr<Controller> make_controller(const ControllerOptions& options, const Clock* clock,
                                            TaskRunner* runner = nullptr);
/// The same with the agents' solvers made by `solvers` (e.g. a test wrapper around
/// make_solver_factory(options)); the runner is used only if every solver is concurrent().
std::unique_ptr<Controller> make_controller(const ControllerOptions& options,
                                            const SolverFactory& solvers, const Clock* clock,
                                            TaskRunner* runner = nullptr);
/// The backend options.solver selects (validates first): RTI or Ipopt solvers per agent.
SolverFactory make_solver_factory(const ControllerOptions& options);

}  // namespace hitch::control

#pragma once
/// \file
/// The interface shared by the three NMPC structures (paper, section III): estimate and
/// references in, steering command, per-agent timing and solver status out.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "hitch/control/controllers/agent_report.hpp"
#include "hitch/control/path/horizon_reference.hpp"
#include "hitch/control/types.hpp"

namespace hitch::control {

enum class ControllerStructure : std::uint8_t { kCentralized, kDecentralized, kDistributed };
/// Every structure, in declaration order.
inline constexpr std::array<ControllerStructure, 3> kControllerStructures{
    ControllerStructure::kCentralized, ControllerStructure::kDecentralized,
    ControllerStructure::kDistributed};

/// "centralized", "decentralized", "distributed".
std::string_view to_string(ControllerStructure s) noexcept;
/// Inverse of to_string; std::nullopt for anything else.
std::optional<ControllerStructure> parse_controller_structure(std::string_view name) noexcept;

/// Inputs of one control sample. The references must have the controller's horizon length.
struct ControllerInput {
  State estimate = State::Zero();            ///< x_hat = (x_t, y_t, psi_t, x_i, y_i, psi_i)
  SlipParameters slip;                       ///< Current estimate of mu, kappa, eta.
  Input measured_steer_rad = Input::Zero();  ///< u_r: the last measured steering angles.
  const HorizonReference* tractor_reference = nullptr;
  const HorizonReference* trailer_reference = nullptr;
};

/// Outputs of one control sample.
struct ControllerOutput {
  /// Allocates the predicted horizons for N steps.
  explicit ControllerOutput(int horizon_steps);
  SteeringCommand command;  ///< Always finite and within the steering limits.
  AgentReports agents;
  /// True when every agent's command comes from a successful solve this sample.
  bool all_converged = false;
  /// Wall time of the two phases of this sample over all its agents, s (with two agents on two
  /// threads this is less than the sum of their times; 0 without a clock).
  double preparation_wall_s = 0.0;
  double feedback_wall_s = 0.0;
  /// Predicted positions of the tractor and trailer over the horizon (rows x_m, y_m).
  Eigen::Matrix<double, 2, Eigen::Dynamic> predicted_tractor_m;
  Eigen::Matrix<double, 2, Eigen::Dynamic> predicted_trailer_m;
};

/// One NMPC structure. Not thread-safe; one instance per control loop.
class Controller {
 public:
  virtual ~Controller() = default;
  virtual ControllerStructure structure() const noexcept = 0;
  virtual int horizon_steps() const noexcept = 0;
  /// Forgets every plan (the next sample cold-starts).
  virtual void reset() noexcept = 0;
  /// Preparation phase of the sample: shifts the plans, takes references, slip and the other
  /// agent's plan from `predicted`, and prepares the solvers. `predicted.estimate` is only a
  /// guess of the state at feedback time (used for cold starts). Never throws.
  virtual void prepare(const ControllerInput& predicted) noexcept = 0;
  /// Feedback phase: takes the estimate and the (possibly refreshed) references from `input`
  /// and computes the command. Never throws. If an agent's solve fails, its part of the command
  /// comes from its shifted previous plan (AgentReport::used_fallback); without any plan it
  /// holds the measured steering angle. Non-finite values never leave this function.
  virtual void feedback(const ControllerInput& input, ControllerOutput& output) noexcept = 0;
  /// The planned inputs (delta_t; delta_i) over the horizon, 2 x N, rad: the plans of the last
  /// feedback (row 0 the tractor's, row 1 the trailer's). False (out unchanged) while an agent
  /// has no plan. `out` must be 2 x N (no allocation then).
  virtual bool planned_inputs(Eigen::Matrix<double, 2, Eigen::Dynamic>& out) const noexcept = 0;
  /// Seeds every agent from another structure's planned_inputs() taken after its last
  /// feedback (Agent::seed_inputs): the next prepare() shifts the seed by one sample and rolls
  /// the states out from the estimate, so that a mode switch at a sample boundary continues the
  /// steering in progress instead of cold-starting. Replaces any plan of this controller.
  /// Returns false (and changes nothing) unless `inputs` is a finite 2 x N matrix.
  virtual bool warm_start(const Eigen::Matrix<double, 2, Eigen::Dynamic>& inputs) noexcept = 0;
  /// prepare(input) then feedback(input, output): one sample when the estimate is available at
  /// once (the simulator).
  void step(const ControllerInput& input, ControllerOutput& output) noexcept {
    prepare(input);
    feedback(input, output);
  }
};

}  // namespace hitch::control

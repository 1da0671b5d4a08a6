#pragma once
/// \file
/// One closed-loop run on the simulated plant: measure -> estimate -> references -> controller
/// -> plant, sample by sample, accumulating the paper's metrics. Pure computation: the clock
/// that times the solves is injected; per-sample rows go to an optional observer (the
/// application writes them to CSV).

#include <cstdint>
#include <memory>

#include "hitch/control/controllers/nmpc_controllers.hpp"
#include "hitch/control/estimator/moving_horizon_estimator.hpp"
#include "hitch/control/metrics/metrics.hpp"
#include "hitch/control/path/path.hpp"
#include "hitch/control/sim/scenario.hpp"

namespace hitch::control {

struct ClosedLoopOptions {
  ScenarioOptions scenario;          ///< Plant (see sim/scenario.hpp).
  std::uint64_t seed = 1;            ///< Seed of every random process of the plant.
  double laps = 1.0;                 ///< Stop when the tractor has covered laps * path length.
  ControllerOptions controller;      ///< Structure, horizon, weights, solver.
  std::shared_ptr<const Path> path;  ///< Null: the default figure-8 (SPEC 3).
  double start_s_m = 5.0;
  /// Space the horizon references mu_hat v Ts apart (the estimated slip) instead of v Ts.
  bool reference_spacing_from_slip =
      true;  ///< Tractor starts on the path at this arc length, aligned with it.
  /// The moving horizon estimator that gives the controllers their state and slip estimate
  /// from the GNSS positions and measured steering angles (yaws are not measured, SPEC 5). Its
  /// sample_time_s is replaced by controller.horizon.dt_s (it runs at the control rate) and
  /// its model by the scenario's plant kinematics (MheModel); it starts from the planned start
  /// pose and nominal slip.
  MheOptions estimator;
  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// Everything known about one sample, for CSV output and tests.
struct SampleRecord {
  int index = 0;
  double time_s = 0.0;
  State true_state = State::Zero();
  State estimate = State::Zero();
  Input true_steer_rad = Input::Zero();      ///< Actual actuator angles after the step.
  Input measured_steer_rad = Input::Zero();  ///< What the controller saw.
  SlipParameters true_slip;
  SlipParameters estimated_slip;  ///< What the controller used.
  SolveStatus estimator_status = SolveStatus::kNotRun;
  double estimator_preparation_s = 0.0;
  double estimator_feedback_s = 0.0;
  Pose2 tractor_reference;  ///< First reference point of each body (k = 0).
  Pose2 trailer_reference;
  double tractor_error_m = 0.0;  ///< Euclidean error of the true tractor point.
  double trailer_error_m = 0.0;
  bool tractor_on_curve = false;
  bool trailer_on_curve = false;
  SteeringCommand command;
  AgentReports agents;
  double preparation_wall_s = 0.0;  ///< Wall time of the controller's phases (both agents).
  double feedback_wall_s = 0.0;
};

/// Receives every sample of a run (e.g. to write CSV). Called on the caller's thread.
class SampleObserver {
 public:
  virtual ~SampleObserver() = default;
  virtual void on_sample(const SampleRecord& record) = 0;
};

struct ClosedLoopResult {
  RunSummary summary;
  bool completed = false;  ///< Reached the requested laps before the sample limit.
  double final_progress_m = 0.0;
};

/// Runs one closed loop. Validates options first (std::invalid_argument). `clock` may be null;
/// `runner` (may be null: sequential) runs the two agents of a structure, see make_controller().
ClosedLoopResult run_closed_loop(const ClosedLoopOptions& options, const Clock* clock,
                                 SampleObserver* observer = nullptr, TaskRunner* runner = nullptr);

}  // namespace hitch::control

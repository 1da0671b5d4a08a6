#include "controllers/coordination.hpp"
#include "hitch/control/controllers/nmpc_controllers.hpp"

namespace hitch::control {

CentralizedController::CentralizedController(const HorizonOptions& horizon,
                                             const PredictionModelOptions& model,
                                             const NmpcWeights& weights,
                                             const SteeringLimits& limits,
                                             const SolverFactory& solvers, const Clock* clock,
                                             TaskRunner* /*runner: one agent*/)
    : horizon_(horizon),
      limits_(limits),
      clock_(clock),
      agent_(AgentId::kCentralized, make_centralized_ocp(horizon, model, weights, limits),
             solvers) {}

void CentralizedController::reset() noexcept {
  agent_.reset();
  prepared_ = false;
}

namespace {
/// Estimate and references of one sample into the centralized agent's data.
void fill_sample(const ControllerInput& in, OcpData& d) noexcept {
  d.x0.head<kStateDim>() = in.estimate;
  detail::fill_body_reference(*in.tractor_reference, d.state_ref, kXt);
  detail::fill_body_reference(*in.trailer_reference, d.state_ref, kXi);
  detail::fill_lag_states(d, kStateDim,
                          {in.measured_steer_rad(kDeltaT), in.measured_steer_rad(kDeltaI)});
  detail::fill_input_reference(in.measured_steer_rad(kDeltaT), d.input_ref, 0);
  detail::fill_input_reference(in.measured_steer_rad(kDeltaI), d.input_ref, 1);
}
}  // namespace

void CentralizedController::prepare(const ControllerInput& in) noexcept {
  prepared_ = detail::references_ok(in, horizon_.horizon_steps);
  if (!prepared_) return;
  agent_.shift_plan();
  OcpData& d = agent_.data();
  d.model.slip = in.slip;
  fill_sample(in, d);
  const double t0 = clock_ != nullptr ? clock_->now_s() : 0.0;
  agent_.prepare(clock_);
  preparation_wall_s_ = clock_ != nullptr ? clock_->now_s() - t0 : 0.0;
}

void CentralizedController::feedback(const ControllerInput& in, ControllerOutput& out) noexcept {
  if (!prepared_ || !detail::references_ok(in, horizon_.horizon_steps)) {
    detail::hold_measured(in, limits_, out);
    return;
  }
  prepared_ = false;
  fill_sample(in, agent_.data());
  const double t0 = clock_ != nullptr ? clock_->now_s() : 0.0;
  const AgentReport report = agent_.feedback(clock_);
  out.feedback_wall_s = clock_ != nullptr ? clock_->now_s() - t0 : 0.0;
  out.preparation_wall_s = preparation_wall_s_;
  out.agents.items[0] = report;
  out.agents.count = 1;
  out.all_converged = !report.used_fallback;
  out.command.tractor_rad = agent_.first_input(0);
  out.command.trailer_rad = agent_.first_input(1);
  detail::copy_prediction(agent_, kXt, *in.tractor_reference, out.predicted_tractor_m);
  detail::copy_prediction(agent_, kXi, *in.trailer_reference, out.predicted_trailer_m);
}

bool CentralizedController::planned_inputs(
    Eigen::Matrix<double, 2, Eigen::Dynamic>& out) const noexcept {
  if (!agent_.plan().valid || out.cols() != agent_.plan().u.cols()) return false;
  out = agent_.plan().u;
  return true;
}

bool CentralizedController::warm_start(
    const Eigen::Matrix<double, 2, Eigen::Dynamic>& inputs) noexcept {
  if (!detail::seed_ok(inputs, horizon_.horizon_steps)) return false;
  agent_.reset();
  agent_.seed_inputs(0, inputs.row(0));
  agent_.seed_inputs(1, inputs.row(1));
  prepared_ = false;
  return true;
}

}  // namespace hitch::control

#include "controllers/coordination.hpp"
#include "hitch/control/controllers/nmpc_controllers.hpp"

namespace hitch::control {

DistributedController::DistributedController(const HorizonOptions& horizon,
                                             const PredictionModelOptions& model,
                                             const NmpcWeights& weights,
                                             const SteeringLimits& limits,
                                             const SolverFactory& solvers, const Clock* clock,
                                             TaskRunner* runner)
    : horizon_(horizon),
      limits_(limits),
      clock_(clock),
      runner_(runner),
      tractor_(AgentId::kDistributedTractor,
               make_distributed_tractor_ocp(horizon, model, weights, limits), solvers),
      trailer_(AgentId::kDistributedTrailer,
               make_distributed_trailer_ocp(horizon, model, weights, limits), solvers) {}

void DistributedController::reset() noexcept {
  tractor_.reset();
  trailer_.reset();
  prepared_ = false;
}

namespace {
/// Estimates and references of one sample into the two agents' data: the cooperative tractor
/// (eq. 29) sees the full state, the independent trailer (eq. 31) (x_i, y_i, psi_i, psi_t).
void fill_sample(const ControllerInput& in, OcpData& t, OcpData& i) noexcept {
  const double delta_t = in.measured_steer_rad(kDeltaT), delta_i = in.measured_steer_rad(kDeltaI);
  t.x0.head<kStateDim>() = in.estimate;
  detail::fill_body_reference(*in.tractor_reference, t.state_ref, kXt);
  detail::fill_body_reference(*in.trailer_reference, t.state_ref, kXi);
  detail::fill_lag_states(t, kStateDim, {delta_t, delta_i});
  detail::fill_input_reference(in.measured_steer_rad(kDeltaT), t.input_ref, 0);
  i.x0.head<4>() << in.estimate.segment<3>(kXi), in.estimate(kPsiT);
  detail::fill_body_reference(*in.trailer_reference, i.state_ref, 0);
  i.state_ref.row(3) = in.tractor_reference->pose.row(2);  // zero weight; kept meaningful
  detail::fill_lag_states(i, 4, {delta_i, delta_t});
  detail::fill_input_reference(in.measured_steer_rad(kDeltaI), i.input_ref, 0);
}
}  // namespace

void DistributedController::prepare(const ControllerInput& in) noexcept {
  // Each agent takes the other's previous-sample input plan, already shifted to this sample
  // (u*_k = u_{k+1} of the previous sample, last one repeated), or the measured angle.
  preparation_wall_s_ = detail::prepare_pair(
      prepared_, horizon_.horizon_steps, tractor_, trailer_, runner_, clock_, in,
      [this](const ControllerInput& input, OcpData& tractor, OcpData& trailer) noexcept {
        detail::fill_from_plan(trailer_, 0, input.measured_steer_rad(kDeltaI), tractor.stage_params,
                               0);
        detail::fill_from_plan(tractor_, 0, input.measured_steer_rad(kDeltaT), trailer.stage_params,
                               0);
      },
      fill_sample);
}

void DistributedController::feedback(const ControllerInput& in, ControllerOutput& out) noexcept {
  detail::feedback_pair(prepared_, horizon_.horizon_steps, limits_, tractor_, kXt, trailer_,
                        runner_, clock_, preparation_wall_s_, in, out, fill_sample);
}

bool DistributedController::planned_inputs(
    Eigen::Matrix<double, 2, Eigen::Dynamic>& out) const noexcept {
  return detail::planned_inputs_pair(tractor_, trailer_, out);
}

bool DistributedController::warm_start(
    const Eigen::Matrix<double, 2, Eigen::Dynamic>& inputs) noexcept {
  return detail::warm_start_pair(tractor_, trailer_, horizon_.horizon_steps, prepared_, inputs);
}

}  // namespace hitch::control

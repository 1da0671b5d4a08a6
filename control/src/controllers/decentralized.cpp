#include "controllers/coordination.hpp"
#include "hitch/control/controllers/nmpc_controllers.hpp"

namespace hitch::control {

DecentralizedController::DecentralizedController(const HorizonOptions& horizon,
                                                 const PredictionModelOptions& model,
                                                 const NmpcWeights& weights,
                                                 const SteeringLimits& limits,
                                                 const SolverFactory& solvers, const Clock* clock,
                                                 TaskRunner* runner)
    : horizon_(horizon),
      limits_(limits),
      clock_(clock),
      runner_(runner),
      tractor_(AgentId::kDecentralizedTractor,
               make_decentralized_tractor_ocp(horizon, model, weights, limits), solvers),
      trailer_(AgentId::kDecentralizedTrailer,
               make_decentralized_trailer_ocp(horizon, model, weights, limits), solvers) {}

void DecentralizedController::reset() noexcept {
  tractor_.reset();
  trailer_.reset();
  prepared_ = false;
}

namespace {
/// Estimates and references of one sample into the two agents' data.
void fill_sample(const ControllerInput& in, OcpData& t, OcpData& i) noexcept {
  t.x0.head<3>() = in.estimate.segment<3>(kXt);
  detail::fill_body_reference(*in.tractor_reference, t.state_ref, 0);
  detail::fill_lag_states(t, 3, {in.measured_steer_rad(kDeltaT)});
  detail::fill_input_reference(in.measured_steer_rad(kDeltaT), t.input_ref, 0);
  i.x0.head<3>() = in.estimate.segment<3>(kXi);
  detail::fill_body_reference(*in.trailer_reference, i.state_ref, 0);
  detail::fill_lag_states(i, 3, {in.measured_steer_rad(kDeltaI)});
  detail::fill_input_reference(in.measured_steer_rad(kDeltaI), i.input_ref, 0);
}
}  // namespace

void DecentralizedController::prepare(const ControllerInput& in) noexcept {
  preparation_wall_s_ = detail::prepare_pair(
      prepared_, horizon_.horizon_steps, tractor_, trailer_, runner_, clock_, in,
      [](const ControllerInput& input, OcpData& /*tractor*/, OcpData& trailer) noexcept {
        // beta uses the current tractor yaw estimate, held over the horizon
        trailer.stage_params.row(0).setConstant(input.estimate(kPsiT));
      },
      fill_sample);
}

void DecentralizedController::feedback(const ControllerInput& in, ControllerOutput& out) noexcept {
  detail::feedback_pair(prepared_, horizon_.horizon_steps, limits_, tractor_, 0, trailer_, runner_,
                        clock_, preparation_wall_s_, in, out, fill_sample);
}

bool DecentralizedController::planned_inputs(
    Eigen::Matrix<double, 2, Eigen::Dynamic>& out) const noexcept {
  return detail::planned_inputs_pair(tractor_, trailer_, out);
}

bool DecentralizedController::warm_start(
    const Eigen::Matrix<double, 2, Eigen::Dynamic>& inputs) noexcept {
  return detail::warm_start_pair(tractor_, trailer_, horizon_.horizon_steps, prepared_, inputs);
}

}  // namespace hitch::control

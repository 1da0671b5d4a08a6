#include "controllers/coordination.hpp"
#include "hitch/control/controllers/nmpc_controllers.hpp"

namespace hitch::control {

DistributedController::DistributedController(const HorizonOptions& horizon,
                                             const NmpcWeights& weights,
                                             const SteeringLimits& limits,
                                             const SolverFactory& solvers, const Clock* clock)
    : horizon_(horizon),
      limits_(limits),
      clock_(clock),
      tractor_(AgentId::kDistributedTractor, make_distributed_tractor_ocp(horizon, weights, limits),
               solvers),
      trailer_(AgentId::kDistributedTrailer, make_distributed_trailer_ocp(horizon, weights, limits),
               solvers) {}

void DistributedController::reset() noexcept {
  tractor_.reset();
  trailer_.reset();
}

void DistributedController::step(const ControllerInput& in, ControllerOutput& out) noexcept {
  if (!detail::references_ok(in, horizon_.horizon_steps)) {
    detail::hold_measured(in, limits_, out);
    return;
  }
  // Shift both plans first: each agent then reads the other's previous-sample plan aligned to
  // this sample (u*_k = u_{k+1} of the previous sample, last one repeated).
  tractor_.shift_plan();
  trailer_.shift_plan();

  // Cooperative tractor (eq. 29): full state, decision delta_t, trailer input fixed to u2*.
  OcpData& t = tractor_.data();
  t.x0 = in.estimate;
  t.model.slip = in.slip;
  detail::fill_body_reference(*in.tractor_reference, t.state_ref, kXt);
  detail::fill_body_reference(*in.trailer_reference, t.state_ref, kXi);
  detail::fill_input_reference(in.measured_steer_rad(kDeltaT), t.input_ref, 0);
  detail::fill_from_plan(trailer_, 0, in.measured_steer_rad(kDeltaI), t.stage_params, 0);

  // Independent trailer (eq. 31): (x_i, y_i, psi_i, psi_t), decision delta_i, u1* fixed.
  OcpData& i = trailer_.data();
  i.x0 << in.estimate.segment<3>(kXi), in.estimate(kPsiT);
  i.model.slip = in.slip;
  detail::fill_body_reference(*in.trailer_reference, i.state_ref, 0);
  i.state_ref.row(3) = in.tractor_reference->pose.row(2);  // zero weight; kept meaningful
  detail::fill_input_reference(in.measured_steer_rad(kDeltaI), i.input_ref, 0);
  detail::fill_from_plan(tractor_, 0, in.measured_steer_rad(kDeltaT), i.stage_params, 0);

  out.agents.items[0] = tractor_.solve(clock_);
  out.agents.items[1] = trailer_.solve(clock_);
  out.agents.count = 2;
  out.all_converged = !out.agents.items[0].used_fallback && !out.agents.items[1].used_fallback;
  out.command.tractor_rad = tractor_.first_input(0);
  out.command.trailer_rad = trailer_.first_input(0);
  detail::copy_prediction(tractor_, kXt, *in.tractor_reference, out.predicted_tractor_m);
  detail::copy_prediction(trailer_, 0, *in.trailer_reference, out.predicted_trailer_m);
}

}  // namespace hitch::control

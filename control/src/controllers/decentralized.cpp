#include "controllers/coordination.hpp"
#include "hitch/control/controllers/nmpc_controllers.hpp"

namespace hitch::control {

DecentralizedController::DecentralizedController(const HorizonOptions& horizon,
                                                 const NmpcWeights& weights,
                                                 const SteeringLimits& limits,
                                                 const SolverFactory& solvers, const Clock* clock)
    : horizon_(horizon),
      limits_(limits),
      clock_(clock),
      tractor_(AgentId::kDecentralizedTractor,
               make_decentralized_tractor_ocp(horizon, weights, limits), solvers),
      trailer_(AgentId::kDecentralizedTrailer,
               make_decentralized_trailer_ocp(horizon, weights, limits), solvers) {}

void DecentralizedController::reset() noexcept {
  tractor_.reset();
  trailer_.reset();
}

void DecentralizedController::step(const ControllerInput& in, ControllerOutput& out) noexcept {
  if (!detail::references_ok(in, horizon_.horizon_steps)) {
    detail::hold_measured(in, limits_, out);
    return;
  }
  tractor_.shift_plan();
  trailer_.shift_plan();

  OcpData& t = tractor_.data();
  t.x0 = in.estimate.segment<3>(kXt);
  t.model.slip = in.slip;
  detail::fill_body_reference(*in.tractor_reference, t.state_ref, 0);
  detail::fill_input_reference(in.measured_steer_rad(kDeltaT), t.input_ref, 0);

  OcpData& i = trailer_.data();
  i.x0 = in.estimate.segment<3>(kXi);
  i.model.slip = in.slip;
  i.stage_params.row(0).setConstant(in.estimate(kPsiT));  // beta with psi_t held (SPEC 4)
  detail::fill_body_reference(*in.trailer_reference, i.state_ref, 0);
  detail::fill_input_reference(in.measured_steer_rad(kDeltaI), i.input_ref, 0);

  out.agents.items[0] = tractor_.solve(clock_);
  out.agents.items[1] = trailer_.solve(clock_);
  out.agents.count = 2;
  out.all_converged = !out.agents.items[0].used_fallback && !out.agents.items[1].used_fallback;
  out.command.tractor_rad = tractor_.first_input(0);
  out.command.trailer_rad = trailer_.first_input(0);
  detail::copy_prediction(tractor_, 0, *in.tractor_reference, out.predicted_tractor_m);
  detail::copy_prediction(trailer_, 0, *in.trailer_reference, out.predicted_trailer_m);
}

}  // namespace hitch::control

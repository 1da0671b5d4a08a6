#pragma once
// Helpers shared by the three coordinators: copying references and estimates into agent data,
// collecting commands and predictions. Private to hitch::control.

#include <initializer_list>

#include "hitch/control/controllers/agent.hpp"
#include "hitch/control/controllers/controller.hpp"
#include "hitch/control/controllers/task_runner.hpp"

namespace hitch::control::detail {

/// Writes the reference poses of one body into rows [row, row+3) of state_ref (x, y, yaw).
inline void fill_body_reference(const HorizonReference& ref, Eigen::MatrixXd& state_ref,
                                int row) noexcept {
  state_ref.middleRows(row, 3) = ref.pose;
}

/// The agent's actuator lag states (model/actuator_lag.hpp), if its model has them: rows
/// `first`, `first` + 1, ... of x0 and of every state_ref column take `measured` (the
/// measured angles, in the order of the model's lag states). No-op for a model without them.
inline void fill_lag_states(OcpData& d, int first,
                            std::initializer_list<double> measured) noexcept {
  if (d.x0.size() <= first) return;
  int row = first;
  for (double angle : measured) {
    d.x0(row) = angle;
    d.state_ref.row(row).setConstant(angle);
    ++row;
  }
}

/// u_ref over the horizon = the last measured steering angle(s) (paper, eq. 10).
inline void fill_input_reference(double value, Eigen::MatrixXd& input_ref, int row) noexcept {
  input_ref.row(row).setConstant(value);
}

/// Stage parameter row from the other agent's plan (already shifted to this sample), or the
/// measured angle while the other agent has no plan yet.
inline void fill_from_plan(const Agent& other, int input_row, double measured,
                           Eigen::MatrixXd& params, int param_row) noexcept {
  if (other.has_input_plan()) {
    params.row(param_row) = other.plan().u.row(input_row);
  } else {
    params.row(param_row).setConstant(measured);
  }
}

/// Predicted (x, y) of a body from rows [row, row+2) of an agent's plan, or the reference when
/// there is no plan.
inline void copy_prediction(const Agent& agent, int row, const HorizonReference& fallback,
                            Eigen::Matrix<double, 2, Eigen::Dynamic>& out) noexcept {
  if (agent.plan().valid) {
    out = agent.plan().x.middleRows(row, 2);
  } else {
    out = fallback.pose.topRows(2);
  }
}

inline bool references_ok(const ControllerInput& in, int horizon_steps) noexcept {
  return in.tractor_reference != nullptr && in.trailer_reference != nullptr &&
         in.tractor_reference->pose.cols() == horizon_steps + 1 &&
         in.trailer_reference->pose.cols() == horizon_steps + 1;
}

/// Runs `phase` on both agents: on two threads through `runner` when it is given and both
/// solvers are concurrent(), else one after the other. Returns the wall time (0 without clock).
template <class Phase>
double run_on_both(Agent& first, Agent& second, TaskRunner* runner, const Clock* clock,
                   Phase&& phase) noexcept {
  const double t0 = clock != nullptr ? clock->now_s() : 0.0;
  auto a = [&]() noexcept { phase(first); };
  auto b = [&]() noexcept { phase(second); };
  if (runner != nullptr && first.concurrent() && second.concurrent()) {
    runner->run_both(TaskRef(a), TaskRef(b));
  } else {
    a();
    b();
  }
  return clock != nullptr ? clock->now_s() - t0 : 0.0;
}

/// Feedback of both agents into out.agents, wall times and the convergence flag.
inline void feedback_both(Agent& first, Agent& second, TaskRunner* runner, const Clock* clock,
                          double preparation_wall_s, ControllerOutput& out) noexcept {
  out.feedback_wall_s = run_on_both(first, second, runner, clock, [&](Agent& agent) noexcept {
    out.agents.items[&agent == &first ? 0 : 1] = agent.feedback(clock);
  });
  out.agents.count = 2;
  out.preparation_wall_s = preparation_wall_s;
  out.all_converged = !out.agents.items[0].used_fallback && !out.agents.items[1].used_fallback;
}

/// Controller::planned_inputs of a two-agent structure: row 0 from the tractor agent's input
/// 0, row 1 from the trailer agent's input 0.
inline bool planned_inputs_pair(const Agent& tractor, const Agent& trailer,
                                Eigen::Matrix<double, 2, Eigen::Dynamic>& out) noexcept {
  if (!tractor.plan().valid || !trailer.plan().valid || out.cols() != tractor.plan().u.cols() ||
      out.cols() != trailer.plan().u.cols()) {
    return false;
  }
  out.row(0) = tractor.plan().u.row(0);
  out.row(1) = trailer.plan().u.row(0);
  return true;
}

/// True when `inputs` can seed agents of horizon N.
inline bool seed_ok(const Eigen::Matrix<double, 2, Eigen::Dynamic>& inputs, int n) noexcept {
  return inputs.cols() == n && inputs.allFinite();
}

/// Controller::warm_start of a two-agent structure.
inline bool warm_start_pair(Agent& tractor, Agent& trailer, int horizon_steps, bool& prepared,
                            const Eigen::Matrix<double, 2, Eigen::Dynamic>& inputs) noexcept {
  if (!seed_ok(inputs, horizon_steps)) return false;
  tractor.reset();
  trailer.reset();
  tractor.seed_inputs(0, inputs.row(0));
  trailer.seed_inputs(0, inputs.row(1));
  prepared = false;
  return true;
}

/// When the inputs are unusable: hold the measured angles (clamped, finite) and report it.
void hold_measured(const ControllerInput& in, const SteeringLimits& limits,
                   ControllerOutput& out) noexcept;

/// The preparation phase of a two-agent structure: checks the references (`prepared` says
/// whether the feedback may run), shifts both plans first (so that each agent reads the other's
/// previous-sample plan aligned to this sample), sets the slip estimate, lets
/// `stage_params(input, tractor_data, trailer_data)` set what the agents take from each other,
/// refreshes the data with `fill` and prepares both agents. Returns the phase's wall time.
template <class StageParams, class Fill>
double prepare_pair(bool& prepared, int horizon_steps, Agent& tractor, Agent& trailer,
                    TaskRunner* runner, const Clock* clock, const ControllerInput& in,
                    StageParams&& stage_params, Fill&& fill) noexcept {
  prepared = references_ok(in, horizon_steps);
  if (!prepared) return 0.0;
  tractor.shift_plan();
  trailer.shift_plan();
  OcpData& t = tractor.data();
  OcpData& i = trailer.data();
  t.model.slip = in.slip;
  i.model.slip = in.slip;
  stage_params(in, t, i);
  fill(in, t, i);
  return run_on_both(tractor, trailer, runner, clock,
                     [clock](Agent& a) noexcept { a.prepare(clock); });
}

/// The feedback phase of a two-agent structure: checks that it was prepared, refreshes the
/// agents' data with `fill(input, tractor_data, trailer_data)`, runs both feedbacks and writes
/// the commands (each agent's first input) and the predictions (the tractor's body from row
/// `tractor_row` of its plan, the trailer's from row 0 of the trailer agent's plan).
template <class Fill>
void feedback_pair(bool& prepared, int horizon_steps, const SteeringLimits& limits, Agent& tractor,
                   int tractor_row, Agent& trailer, TaskRunner* runner, const Clock* clock,
                   double preparation_wall_s, const ControllerInput& in, ControllerOutput& out,
                   Fill&& fill) noexcept {
  if (!prepared || !references_ok(in, horizon_steps)) {
    hold_measured(in, limits, out);
    return;
  }
  prepared = false;
  fill(in, tractor.data(), trailer.data());
  feedback_both(tractor, trailer, runner, clock, preparation_wall_s, out);
  out.command.tractor_rad = tractor.first_input(0);
  out.command.trailer_rad = trailer.first_input(0);
  copy_prediction(tractor, tractor_row, *in.tractor_reference, out.predicted_tractor_m);
  copy_prediction(trailer, 0, *in.trailer_reference, out.predicted_trailer_m);
}

}  // namespace hitch::control::detail

#pragma once
// Helpers shared by the three coordinators: copying references and estimates into agent data,
// collecting commands and predictions. Private to hitch::control.

#include "hitch/control/controllers/agent.hpp"
#include "hitch/control/controllers/controller.hpp"

namespace hitch::control::detail {

/// Writes the reference poses of one body into rows [row, row+3) of state_ref (x, y, yaw).
inline void fill_body_reference(const HorizonReference& ref, Eigen::MatrixXd& state_ref,
                                int row) noexcept {
  state_ref.middleRows(row, 3) = ref.pose;
}

/// u_ref over the horizon = the last measured steering angle(s) (paper, eq. 10).
inline void fill_input_reference(double value, Eigen::MatrixXd& input_ref, int row) noexcept {
  input_ref.row(row).setConstant(value);
}

/// Stage parameter row from the other agent's plan (already shifted to this sample), or the
/// measured angle while the other agent has no plan yet.
inline void fill_from_plan(const Agent& other, int input_row, double measured,
                           Eigen::MatrixXd& params, int param_row) noexcept {
  if (other.plan().valid) {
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

/// When the inputs are unusable: hold the measured angles (clamped, finite) and report it.
void hold_measured(const ControllerInput& in, const SteeringLimits& limits,
                   ControllerOutput& out) noexcept;

}  // namespace hitch::control::detail

#include "hitch/control/controllers/agent.hpp"

#include <cmath>

namespace hitch::control {

Agent::Agent(AgentId id, OcpDefinition definition, const SolverFactory& solvers)
    : id_(id),
      definition_(std::move(definition)),
      solver_(solvers(definition_)),
      data_(OcpData::allocate(definition_)),
      plan_(OcpSolution::allocate(definition_)) {}

void Agent::shift_plan() noexcept {
  if (plan_.valid) plan_.shift(definition_, data_);
}

AgentReport Agent::solve(const Clock* clock) noexcept {
  AgentReport report;
  report.agent = id_;
  const double t0 = clock != nullptr ? clock->now_s() : 0.0;
  const SolveResult r = solver_->solve(data_, plan_);
  const double t1 = clock != nullptr ? clock->now_s() : 0.0;
  report.status = r.status;
  report.iterations = r.iterations;
  // A one-shot backend does all its work once the estimate is known: it is all feedback.
  report.preparation_s = 0.0;
  report.feedback_s = t1 - t0;
  report.overall_s = report.preparation_s + report.feedback_s;
  report.used_fallback = !solve_succeeded(r.status);
  return report;
}

double Agent::first_input(int index) const noexcept {
  double u = plan_.valid ? plan_.u(index, 0) : data_.input_ref(index, 0);
  if (!std::isfinite(u)) u = data_.input_ref(index, 0);  // hold the measured angle
  if (!std::isfinite(u)) u = 0.0;
  const double lo = definition_.input_min(index), hi = definition_.input_max(index);
  return u < lo ? lo : (u > hi ? hi : u);
}

void Agent::reset() noexcept { plan_.valid = false; }

}  // namespace hitch::control

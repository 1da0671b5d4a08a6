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
  if (plan_.valid) {
    plan_.shift(definition_, data_);
  } else if (seeded_) {  // inputs only: the states are rolled out in prepare()
    const int n = definition_.horizon_steps;
    for (int k = 0; k + 1 < n; ++k) plan_.u.col(k) = plan_.u.col(k + 1);
  }
}

void Agent::seed_inputs(
    int index,
    const Eigen::Ref<const Eigen::RowVectorXd, 0, Eigen::InnerStride<>>& inputs) noexcept {
  if (index < 0 || index >= definition_.nu() || inputs.size() != definition_.horizon_steps ||
      !inputs.allFinite()) {
    return;
  }
  if (!seeded_) plan_.u = data_.input_ref;  // rows not seeded keep the measured angle
  plan_.u.row(index) = inputs;
  plan_.valid = false;
  seeded_ = true;
}

namespace {
double now_s(const Clock* clock) noexcept { return clock != nullptr ? clock->now_s() : 0.0; }
}  // namespace

void Agent::prepare(const Clock* clock) noexcept {
  if (!solver_->splits_phases()) clock = nullptr;  // nothing to time
  if (seeded_) {
    plan_.rollout_inputs(definition_, data_);
    seeded_ = false;
  }
  const double t0 = now_s(clock);
  prepared_ = solver_->prepare(data_, plan_);
  preparation_s_ = now_s(clock) - t0;
}

AgentReport Agent::feedback(const Clock* clock) noexcept {
  AgentReport report;
  report.agent = id_;
  report.preparation_s = preparation_s_;
  SolveResult r = prepared_;
  if (solve_succeeded(prepared_.status)) {
    // A one-shot backend (Ipopt) does all its work here: it is all feedback.
    const double t0 = now_s(clock);
    r = solver_->feedback(data_, plan_);
    report.feedback_s = now_s(clock) - t0;
  }
  prepared_ = SolveResult{};
  preparation_s_ = 0.0;
  report.status = r.status;
  report.iterations = r.iterations;
  report.overall_s = report.preparation_s + report.feedback_s;
  report.used_fallback = !solve_succeeded(r.status);
  return report;
}

AgentReport Agent::solve(const Clock* clock) noexcept {
  prepare(clock);
  return feedback(clock);
}

double Agent::first_input(int index) const noexcept {
  double u = plan_.valid ? plan_.u(index, 0) : data_.input_ref(index, 0);
  if (!std::isfinite(u)) u = data_.input_ref(index, 0);  // hold the measured angle
  if (!std::isfinite(u)) u = 0.0;
  const double lo = definition_.input_min(index), hi = definition_.input_max(index);
  return u < lo ? lo : (u > hi ? hi : u);
}

void Agent::reset() noexcept {
  plan_.valid = false;
  seeded_ = false;
}

}  // namespace hitch::control

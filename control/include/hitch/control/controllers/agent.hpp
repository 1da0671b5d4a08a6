#pragma once
/// \file
/// One NMPC agent: an OCP definition, a solver backend, its per-sample data and its plan.
/// The three structures are coordinators that compose agents (not subclasses of each other).

#include <functional>
#include <memory>

#include "hitch/control/controllers/agent_report.hpp"
#include "hitch/control/controllers/clock.hpp"
#include "hitch/control/solvers/ocp_solver.hpp"

namespace hitch::control {

/// Builds the solver backend of one agent from its OCP definition.
using SolverFactory = std::function<std::unique_ptr<OcpSolver>(const OcpDefinition&)>;

class Agent {
 public:
  /// Builds the agent's solver with `solvers` for `definition`.
  Agent(AgentId id, OcpDefinition definition, const SolverFactory& solvers);

  AgentId id() const noexcept { return id_; }
  const OcpDefinition& definition() const noexcept { return definition_; }
  /// The data the coordinator fills before solve().
  OcpData& data() noexcept { return data_; }
  const OcpData& data() const noexcept { return data_; }
  /// The current plan: after solve() the new solution, or the shifted previous plan when the
  /// solve failed. plan().valid is false until a first solve succeeds.
  const OcpSolution& plan() const noexcept { return plan_; }

  /// Moves the plan one sample forward (done once per sample, before solve() and before the
  /// other agent reads this plan). No-op without a valid plan or a seed.
  void shift_plan() noexcept;
  /// Seeds input `index` of the plan with `inputs` (N values, rad), e.g. another structure's
  /// plan on a mode switch. The next shift_plan() shifts the seed like a plan, and the next
  /// prepare() rolls the states out from data().x0 with it, so that the first solve starts from
  /// the steering the vehicle was following instead of a cold start. Until then plan().valid
  /// is false and has_input_plan() is true. Ignored unless inputs.size() == N. Allocation-free.
  void seed_inputs(
      int index,
      const Eigen::Ref<const Eigen::RowVectorXd, 0, Eigen::InnerStride<>>& inputs) noexcept;
  /// True with a valid plan or a pending seed: plan().u holds the inputs to hand over.
  bool has_input_plan() const noexcept { return plan_.valid || seeded_; }
  /// Preparation phase of the solver (RTI: linearise and factorise around the shifted plan) on
  /// the data filled so far; timed with `clock` (may be null). Safe to run concurrently with
  /// the other agent's phases when the solver is concurrent().
  void prepare(const Clock* clock) noexcept;
  /// Feedback phase once data().x0 holds the estimate. The report covers both phases of this
  /// sample; without a successful prepare() since the last feedback, the solver is not called
  /// and the report says why (the plan then stays the shifted one: a fallback).
  AgentReport feedback(const Clock* clock) noexcept;
  /// prepare() then feedback().
  AgentReport solve(const Clock* clock) noexcept;
  /// True when the solver may run concurrently with another agent's solver.
  bool concurrent() const noexcept { return solver_->concurrent(); }
  /// First input of the plan, or the first input reference without a valid plan.
  double first_input(int index) const noexcept;
  void reset() noexcept;

 private:
  AgentId id_;
  OcpDefinition definition_;
  std::unique_ptr<OcpSolver> solver_;
  OcpData data_;
  OcpSolution plan_;
  SolveResult prepared_;  ///< Outcome of the last prepare(); kNotRun once consumed.
  bool seeded_ = false;   ///< plan_.u holds a seed (seed_inputs()) not yet rolled out.
  double preparation_s_ = 0.0;
};

}  // namespace hitch::control

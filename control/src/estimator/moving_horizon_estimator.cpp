// Moving horizon estimator: real-time Gauss-Newton iteration on MheProblem with BoxQp, or the
// Ipopt reference. Equations and the prepare/feedback split: moving_horizon_estimator.hpp.
#include "hitch/control/estimator/moving_horizon_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "estimator/mhe_ipopt.hpp"
#include "estimator/mhe_problem.hpp"
#include "hitch/control/solvers/box_qp.hpp"

namespace hitch::control {
namespace {

using detail::kMheBlockDim;
using detail::MheProblem;
using detail::SlipVec;

double now_s(const Clock* clock) noexcept { return clock != nullptr ? clock->now_s() : 0.0; }

SlipParameters to_slip(const SlipVec& p) { return SlipParameters{p(0), p(1), p(2)}; }

void validate_model(const ModelParameters& m) {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(m.geometry.tractor_wheelbase_m) || !positive(m.geometry.trailer_drawbar_m) ||
      !positive(m.geometry.hitch_offset_m)) {
    throw std::invalid_argument("mhe.model.geometry lengths must be finite and > 0");
  }
  if (!positive(m.speed_mps)) {
    throw std::invalid_argument("mhe.model.speed_mps must be finite and > 0");
  }
}

/// The straight pose at the origin: tractor heading east, trailer axle behind the hitch.
State straight_pose(const ModelParameters& m) {
  State x = State::Zero();
  x(kXi) = -(m.geometry.hitch_offset_m + m.geometry.trailer_drawbar_m);
  return x;
}

}  // namespace

struct MovingHorizonEstimator::Impl {
  Impl(const ModelParameters& nominal, const MheOptions& o)
      : model(nominal),
        options(o),
        problem(nominal, o),
        qp(MheProblem::size_for(o.horizon_samples + 1), o.qp),
        g_partial(qp.capacity()),
        g(qp.capacity()),
        dz(qp.capacity()),
        z_backup(qp.capacity()) {
    if (o.solver == MheSolverKind::kIpopt) ipopt = std::make_unique<detail::MheIpopt>(o);
  }

  /// Linearise at the iterate, fill and factorise the QP; gradient without the newest GNSS.
  void build_qp(bool include_newest_gnss) noexcept {
    const double* z = problem.iterate().data();
    const int n = problem.size();
    problem.linearize(z);
    auto h = qp.hessian();
    problem.hessian(h);
    problem.step_bounds(z, qp.lower(), qp.upper());
    qp_status = qp.prepare();
    problem.gradient(z, include_newest_gnss, g_partial.head(n));
  }

  /// One QP solve from g; steps the iterate on success. Returns the QP status.
  SolveStatus step(bool& small_step) noexcept {
    const int n = problem.size();
    if (qp_status != SolveStatus::kConverged) return qp_status;
    const BoxQpSummary s = qp.solve(g.head(n), dz.head(n));
    if (s.status != SolveStatus::kConverged) return s.status;
    if (!dz.head(n).allFinite()) return SolveStatus::kNumericalFailure;
    problem.iterate().head(n) += dz.head(n);
    problem.clamp_slip(problem.iterate().data());
    small_step = dz.head(n).lpNorm<Eigen::Infinity>() <= options.gn_step_tolerance;
    return SolveStatus::kConverged;
  }

  SolveStatus run_rti(int& iterations) noexcept {
    const int n = problem.size();
    // The steering of the newest interval is final now: re-simulate only the newest node
    // (its sensitivities stay those of prepare(), as in the RTI of Kuehl et al. 2011).
    problem.simulate_newest(problem.iterate().data());
    g.head(n) = g_partial.head(n);
    problem.add_newest_gnss_gradient(g.head(n));
    bool small_step = false;
    SolveStatus st = step(small_step);
    if (st != SolveStatus::kConverged) return st;
    iterations = 1;
    while (iterations < options.gn_iterations && !small_step) {
      build_qp(true);
      g.head(n) = g_partial.head(n);
      if (step(small_step) != SolveStatus::kConverged) break;  // keep the improved iterate
      ++iterations;
    }
    if (options.gn_iterations > 1 && !small_step) return SolveStatus::kAcceptable;
    return SolveStatus::kConverged;
  }

  void publish(SolveStatus status, int iterations) noexcept {
    const int last = problem.nodes() - 1;
    problem.simulate(problem.iterate().data());
    State x = problem.state(last);
    SlipVec p = problem.slip(problem.iterate().data(), last);
    if (!x.allFinite() || !p.allFinite()) {  // cannot happen from a checked step; guard anyway
      problem.iterate() = z_backup;
      problem.simulate(problem.iterate().data());
      x = problem.state(last);
      p = problem.slip(problem.iterate().data(), last);
      status = SolveStatus::kNumericalFailure;
    }
    if (!x.allFinite() || !p.allFinite()) {  // still non-finite: fall back to the last estimate
      x = estimate.state;
      p << estimate.slip.mu, estimate.slip.kappa, estimate.slip.eta;
    }
    estimate.state = x;
    estimate.slip = to_slip(p.cwiseMax(options.slip_min).cwiseMin(options.slip_max));
    estimate.status = status;
    estimate.iterations = iterations;
    estimate.window_nodes = problem.nodes();
    estimate.ready = problem.full() && solve_succeeded(status);
  }

  ModelParameters model;
  MheOptions options;
  MheProblem problem;
  BoxQp qp;
  std::unique_ptr<detail::MheIpopt> ipopt;
  Eigen::VectorXd g_partial, g, dz, z_backup;
  SolveStatus qp_status = SolveStatus::kNotRun;
  bool prepared = false;
  MheEstimate estimate;
};

MovingHorizonEstimator::MovingHorizonEstimator(const ModelParameters& nominal,
                                               const MheOptions& options) {
  options.validate();
  validate_model(nominal);
  impl_ = std::make_unique<Impl>(nominal, options);
  reset(straight_pose(nominal), SlipParameters{});
}

MovingHorizonEstimator::~MovingHorizonEstimator() = default;

void MovingHorizonEstimator::reset(const State& prior_state,
                                   const SlipParameters& prior_slip) noexcept {
  Impl& im = *impl_;
  State x = prior_state.allFinite() ? prior_state : straight_pose(im.model);
  SlipVec p(prior_slip.mu, prior_slip.kappa, prior_slip.eta);
  for (int j = 0; j < 3; ++j) {
    const double v = std::isfinite(p(j)) ? p(j) : 1.0;
    p(j) = std::clamp(v, im.options.slip_min, im.options.slip_max);
  }
  im.problem.reset(x, p);
  im.prepared = false;
  im.qp_status = SolveStatus::kNotRun;
  im.estimate = MheEstimate{};
  im.estimate.state = x;
  im.estimate.slip = to_slip(p);
}

void MovingHorizonEstimator::prepare(const Clock* clock) noexcept {
  Impl& im = *impl_;
  const double t0 = now_s(clock);
  const bool shifted = im.problem.add_node();
  if (im.options.solver == MheSolverKind::kRti) {
    if (shifted) {
      im.qp.shift_working_set(kMheBlockDim);
    } else {
      im.qp.resize(im.problem.size());
    }
    im.build_qp(false);
  }
  im.prepared = true;
  im.estimate.preparation_s = now_s(clock) - t0;
}

const MheEstimate& MovingHorizonEstimator::feedback(const MheMeasurement& measurement,
                                                    const Clock* clock) noexcept {
  Impl& im = *impl_;
  if (!im.prepared) prepare(clock);
  const double t0 = now_s(clock);
  im.prepared = false;
  im.z_backup = im.problem.iterate();
  int iterations = 0;
  SolveStatus status = SolveStatus::kInvalidInput;
  if (im.problem.set_newest_measurement(measurement)) {
    if (im.options.solver == MheSolverKind::kRti) {
      status = im.run_rti(iterations);
    } else {
      status = im.ipopt->solve(im.problem, iterations);
    }
  }
  // On failure the iterate is untouched: the shifted window with the newest node predicted.
  if (!solve_succeeded(status)) im.problem.iterate() = im.z_backup;
  im.publish(status, iterations);
  im.estimate.feedback_s = now_s(clock) - t0;
  return im.estimate;
}

const MheEstimate& MovingHorizonEstimator::update(const MheMeasurement& measurement,
                                                  const Clock* clock) noexcept {
  prepare(clock);
  return feedback(measurement, clock);
}

const MheEstimate& MovingHorizonEstimator::estimate() const noexcept { return impl_->estimate; }
const MheOptions& MovingHorizonEstimator::options() const noexcept { return impl_->options; }

double MovingHorizonEstimator::window_cost() const noexcept {
  Impl& im = *impl_;
  if (im.problem.nodes() == 0) return 0.0;
  return im.problem.cost(im.problem.iterate().data());
}

State MovingHorizonEstimator::window_state(int k) const noexcept {
  Impl& im = *impl_;
  if (im.problem.nodes() == 0) return im.estimate.state;
  im.problem.simulate(im.problem.iterate().data());
  return im.problem.state(std::clamp(k, 0, im.problem.nodes() - 1));
}

SlipParameters MovingHorizonEstimator::window_slip(int k) const noexcept {
  const Impl& im = *impl_;
  if (im.problem.nodes() == 0) return im.estimate.slip;
  return to_slip(
      im.problem.slip(im.problem.iterate().data(), std::clamp(k, 0, im.problem.nodes() - 1)));
}

}  // namespace hitch::control

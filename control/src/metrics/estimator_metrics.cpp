// The estimator's statistics (metrics.hpp).
#include <cmath>
#include <limits>

#include "hitch/control/metrics/metrics.hpp"

namespace hitch::control {

void EstimatorMetricsAccumulator::Abs::add(double error) noexcept {
  const double a = std::abs(error);
  sum += a;
  if (std::isnan(a)) {
    max = std::numeric_limits<double>::quiet_NaN();  // sticky, as the tracking errors
  } else if (!std::isnan(max) && a > max) {
    max = a;
  }
}

AbsErrorStats EstimatorMetricsAccumulator::Abs::stats(int samples) const noexcept {
  AbsErrorStats s;
  if (samples > 0) {
    s.mean = sum / static_cast<double>(samples);
    s.max = max;
  }
  return s;
}

EstimatorMetricsAccumulator::EstimatorMetricsAccumulator(std::size_t expected_samples) {
  preparation_s_.reserve(expected_samples);
  feedback_s_.reserve(expected_samples);
  overall_s_.reserve(expected_samples);
}

void EstimatorMetricsAccumulator::add(const EstimatorSample& s) {
  ++samples_;
  if (!solve_succeeded(s.status) && !(s.predicted && s.status == SolveStatus::kInvalidInput)) {
    ++failures_;
  }
  preparation_s_.push_back(s.preparation_s);
  feedback_s_.push_back(s.feedback_s);
  overall_s_.push_back(s.preparation_s + s.feedback_s);
  sum_estimate_.mu += s.estimate.mu;
  sum_estimate_.kappa += s.estimate.kappa;
  sum_estimate_.eta += s.estimate.eta;
  sum_truth_.mu += s.truth.mu;
  sum_truth_.kappa += s.truth.kappa;
  sum_truth_.eta += s.truth.eta;
  last_estimate_ = s.estimate;
  last_truth_ = s.truth;
  tractor_yaw_.add(s.tractor_yaw_error_rad);
  trailer_yaw_.add(s.trailer_yaw_error_rad);
  tractor_position_.add(s.tractor_position_error_m);
  trailer_position_.add(s.trailer_position_error_m);
}

EstimatorSummary EstimatorMetricsAccumulator::summarize(const std::string& solver) const {
  EstimatorSummary out;
  out.solver = solver;
  out.samples = samples_;
  out.failures = failures_;
  out.preparation = timing_stats(preparation_s_);
  out.feedback = timing_stats(feedback_s_);
  out.overall = timing_stats(overall_s_);
  if (samples_ > 0) {
    const double n = static_cast<double>(samples_);
    out.mean_estimate = {sum_estimate_.mu / n, sum_estimate_.kappa / n, sum_estimate_.eta / n};
    out.mean_truth = {sum_truth_.mu / n, sum_truth_.kappa / n, sum_truth_.eta / n};
    out.final_estimate = last_estimate_;
    out.final_truth = last_truth_;
  }
  out.tractor_yaw_rad = tractor_yaw_.stats(samples_);
  out.trailer_yaw_rad = trailer_yaw_.stats(samples_);
  out.tractor_position_m = tractor_position_.stats(samples_);
  out.trailer_position_m = trailer_position_.stats(samples_);
  return out;
}

}  // namespace hitch::control

#include "hitch/control/estimator/mhe_options.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace hitch::control {
namespace {

void require(bool ok, const char* field, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("mhe.") + field + " must be " + what);
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

void MheOptions::validate() const {
  require(horizon_samples >= 2, "horizon_samples", ">= 2");
  require(horizon_samples <= 200, "horizon_samples", "<= 200");
  require(positive(sample_time_s), "sample_time_s", "finite and > 0");
  require(positive(tractor_gnss_sigma_m), "tractor_gnss_sigma_m", "finite and > 0");
  require(positive(trailer_gnss_sigma_m), "trailer_gnss_sigma_m", "finite and > 0");
  require(positive(yaw_noise_sigma_rad), "yaw_noise_sigma_rad", "finite and > 0");
  require(positive(slip_walk_sigma.mu), "slip_walk_sigma.mu", "finite and > 0");
  require(positive(slip_walk_sigma.kappa), "slip_walk_sigma.kappa", "finite and > 0");
  require(positive(slip_walk_sigma.eta), "slip_walk_sigma.eta", "finite and > 0");
  require(positive(slip_min), "slip_min", "finite and > 0");
  require(std::isfinite(slip_max) && slip_max > slip_min, "slip_max", "finite and > slip_min");
  require(positive(prior_position_sigma_m), "prior_position_sigma_m", "finite and > 0");
  require(positive(prior_yaw_sigma_rad), "prior_yaw_sigma_rad", "finite and > 0");
  require(positive(prior_slip_sigma), "prior_slip_sigma", "finite and > 0");
  require(steer_hold == MheSteerHold::kTrapezoidal || steer_hold == MheSteerHold::kZeroOrder,
          "steer_hold", "kTrapezoidal or kZeroOrder");
  require(model == PredictionKinematics::kSteeredAxle || model == PredictionKinematics::kPaper,
          "model", "kSteeredAxle or kPaper");
  require(solver == MheSolverKind::kRti || solver == MheSolverKind::kIpopt, "solver",
          "kRti or kIpopt");
  require(gn_iterations >= 1, "gn_iterations", ">= 1");
  require(std::isfinite(gn_step_tolerance) && gn_step_tolerance >= 0.0, "gn_step_tolerance",
          "finite and >= 0");
  require(ipopt_max_iterations >= 1, "ipopt_max_iterations", ">= 1");
  require(positive(ipopt_tolerance), "ipopt_tolerance", "finite and > 0");
  try {
    qp.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("mhe.") + e.what());
  }
}

}  // namespace hitch::control

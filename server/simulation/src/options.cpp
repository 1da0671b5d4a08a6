#include "hitch/simulation/options.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "hitch/control/path/figure_eight.hpp"

namespace hitch::simulation {

namespace {

/// Samples reserved for the estimator's warm-up (12 by default) and the engagement in the
/// automatic cap.
constexpr std::int64_t kWarmupMarginSamples = 100;
/// Slip can slow the vehicle to half its nominal speed: a margin of 2.5 on the distance.
constexpr double kDistanceMargin = 2.5;
constexpr std::int64_t kMaxSamplesLimit = 100'000'000;

}  // namespace

void SimulationOptions::validate() const {
  runtime.validate();
  vehicle.validate();
  if (!std::isfinite(laps) || laps <= 0.0 || laps > 1000.0) {
    throw std::invalid_argument("simulation.laps must be finite and in (0, 1000]");
  }
  if (max_samples < 0 || max_samples > kMaxSamplesLimit) {
    throw std::invalid_argument("simulation.max_samples must be in [0, 100000000] (0: automatic)");
  }
  if (!std::isfinite(command_delay_s) || command_delay_s < 0.0 ||
      command_delay_s >= runtime.loop.period_s - runtime.loop.gnss_phase_s) {
    throw std::invalid_argument(
        "simulation.command_delay_s must be in [0, loop.period_s - loop.gnss_phase_s)");
  }
}

SimulationOptions options_for(const control::ScenarioOptions& scenario) {
  SimulationOptions o;
  o.vehicle.scenario = scenario;
  o.runtime.speed_mps = scenario.speed_mps;
  // The controllers and the estimator know the simulated vehicle: its kinematics (eq. 1 only for
  // a plant that follows it), geometry and actuators (ControlLoop gives the estimator the same
  // kinematics).
  o.runtime.controller.model = control::prediction_model_for(scenario);
  return o;
}

std::int64_t sample_cap(const SimulationOptions& options) {
  options.validate();
  if (options.max_samples > 0) return options.max_samples;
  std::shared_ptr<const control::Path> path = options.path ? options.path : options.vehicle.path;
  if (!path) path = std::make_shared<const control::Path>(control::make_figure_eight());
  // An open path is driven from the start point to its end; at least one metre.
  const double distance_m = path->closed()
                                ? options.laps * path->length_m()
                                : std::max(1.0, path->length_m() - options.vehicle.start_s_m);
  const double samples =
      kDistanceMargin * distance_m / (options.runtime.speed_mps * options.runtime.loop.period_s);
  return static_cast<std::int64_t>(std::ceil(std::min(samples, 1e8))) + kWarmupMarginSamples;
}

}  // namespace hitch::simulation

#include "hitch/runtime/supervisor.hpp"

#include <cmath>

namespace hitch::runtime {

std::string_view to_string(SupervisorState state) noexcept {
  switch (state) {
    case SupervisorState::kInitialising: return "initialising";
    case SupervisorState::kStandby: return "standby";
    case SupervisorState::kEngaged: return "engaged";
    case SupervisorState::kSafeState: return "safe_state";
  }
  return "unknown";
}

std::string_view to_string(Refusal refusal) noexcept {
  switch (refusal) {
    case Refusal::kNone: return "none";
    case Refusal::kModeOff: return "mode_off";
    case Refusal::kFaultActive: return "fault_active";
    case Refusal::kInitialising: return "initialising";
    case Refusal::kAlreadyEngaged: return "already_engaged";
    case Refusal::kNotEngaged: return "not_engaged";
    case Refusal::kQueueFull: return "queue_full";
    case Refusal::kTimeout: return "timeout";
    case Refusal::kStopped: return "stopped";
    case Refusal::kEngaged: return "engaged";
    case Refusal::kNotOnPath: return "not_on_path";
    case Refusal::kPathComplete: return "path_complete";
  }
  return "unknown";
}

namespace fault {
std::string_view name(std::uint32_t bit) noexcept {
  switch (bit) {
    case kTractorGnssStale: return "tractor_gnss_stale";
    case kTrailerGnssStale: return "trailer_gnss_stale";
    case kTractorSteerStale: return "tractor_steer_stale";
    case kTrailerFeedbackStale: return "trailer_feedback_stale";
    case kE2eErrors: return "e2e_errors";
    case kBusOff: return "bus_off";
    case kOperatorLockout: return "operator_lockout";
    case kSteeringNotReady: return "steering_not_ready";
    case kTrailerActuatorFault: return "trailer_actuator_fault";
    case kSolverFailure: return "solver_failure";
    case kEstimatorFailure: return "estimator_failure";
    case kWatchdog: return "watchdog";
    case kSendFailure: return "send_failure";
    case kOffPath: return "off_path";
    default: return "";
  }
}

std::string names(std::uint32_t faults) {
  std::string out;
  for (int bit = 0; bit < kCount; ++bit) {
    const std::uint32_t b = 1u << bit;
    if ((faults & b) == 0) continue;
    if (!out.empty()) out += ",";
    out += name(b);
  }
  return out.empty() ? "none" : out;
}
}  // namespace fault

Supervisor::Supervisor(const SupervisorOptions& options) : options_(options) {
  options_.validate();
}

namespace {
/// Not younger than the limit (a NaN age counts as stale).
bool stale(double age_s, double limit_s) noexcept { return !(age_s <= limit_s); }

/// Why an engage request cannot be granted now (kNone: it can).
Refusal engage_refusal(const SupervisorInput& in, std::uint32_t blocking_faults) noexcept {
  if (in.mode == Mode::kOff) return Refusal::kModeOff;
  if (blocking_faults != 0) return Refusal::kFaultActive;
  // The estimator started again (the vehicle was moved) and is still warming up.
  if (!in.estimator_warmed_up) return Refusal::kInitialising;
  if (in.at_path_end) return Refusal::kPathComplete;
  return in.on_path ? Refusal::kNone : Refusal::kNotOnPath;
}
}  // namespace

std::uint32_t Supervisor::evaluate(const SupervisorInput& in) const noexcept {
  std::uint32_t f = 0;
  if (stale(in.tractor_gnss_age_s, options_.max_gnss_age_s)) f |= fault::kTractorGnssStale;
  if (stale(in.trailer_gnss_age_s, options_.max_gnss_age_s)) f |= fault::kTrailerGnssStale;
  if (stale(in.tractor_steer_age_s, options_.max_feedback_age_s)) f |= fault::kTractorSteerStale;
  if (stale(in.trailer_feedback_age_s, options_.max_feedback_age_s)) {
    f |= fault::kTrailerFeedbackStale;
  }
  if (in.e2e_errors_in_window > options_.max_e2e_errors) f |= fault::kE2eErrors;
  if (in.bus_state == vio::BusState::kBusOff || in.bus_state == vio::BusState::kDown) {
    f |= fault::kBusOff;
  }
  if (in.operator_lockout) f |= fault::kOperatorLockout;
  if (!in.steering_ready) f |= fault::kSteeringNotReady;
  if (in.trailer_actuator_fault) f |= fault::kTrailerActuatorFault;
  if (in.consecutive_fallbacks > options_.max_fallback_samples) f |= fault::kSolverFailure;
  if (!in.estimator_ok) f |= fault::kEstimatorFailure;
  if (in.watchdog_tripped) f |= fault::kWatchdog;
  if (in.send_failed) f |= fault::kSendFailure;
  if (in.off_path) f |= fault::kOffPath;
  return f;
}

SupervisorDecision Supervisor::update(const SupervisorInput& in, Request request) noexcept {
  SupervisorDecision d;
  d.previous = state_;
  d.faults = evaluate(in);
  // A solver that keeps failing while not engaged is not a reason to refuse: its plan is not
  // sent, and engaging cold-starts it. Only count it while steering.
  const std::uint32_t blocking =
      d.faults & ~(state_ == SupervisorState::kEngaged ? 0u : fault::kSolverFailure);
  switch (state_) {
    case SupervisorState::kInitialising:
      if (in.estimator_warmed_up && blocking == 0) state_ = SupervisorState::kStandby;
      if (request == Request::kEngage) {
        d.refusal = Refusal::kInitialising;
      } else if (request == Request::kDisengage) {
        d.refusal = Refusal::kNotEngaged;
      }
      break;
    case SupervisorState::kStandby:
      if (request == Request::kEngage) {
        d.refusal = engage_refusal(in, blocking);
        if (d.refusal == Refusal::kNone) state_ = SupervisorState::kEngaged;
      } else if (request == Request::kDisengage) {
        d.refusal = Refusal::kNotEngaged;
      }
      break;
    case SupervisorState::kEngaged:
      if (blocking != 0) {
        state_ = SupervisorState::kSafeState;
        trip_faults_ = blocking;
        if (request == Request::kEngage) d.refusal = Refusal::kFaultActive;
      } else if (in.at_path_end) {
        state_ = SupervisorState::kStandby;  // guidance hands the steering back: not a fault
        d.completed = true;
        if (request == Request::kEngage) d.refusal = Refusal::kPathComplete;
      } else if (request == Request::kDisengage || in.mode == Mode::kOff) {
        state_ = SupervisorState::kStandby;
      } else if (request == Request::kEngage) {
        d.refusal = Refusal::kAlreadyEngaged;
      }
      break;
    case SupervisorState::kSafeState:
      trip_faults_ |= blocking;  // everything seen since the trip, for the operator
      if (request == Request::kEngage) {
        d.refusal = engage_refusal(in, blocking);
        if (d.refusal == Refusal::kNone) {
          state_ = SupervisorState::kEngaged;
          trip_faults_ = 0;
        }
      } else if (request == Request::kDisengage) {
        state_ = SupervisorState::kStandby;
        trip_faults_ = 0;
      }
      break;
  }
  d.state = state_;
  d.trip_faults = trip_faults_;
  d.steer = state_ == SupervisorState::kEngaged;
  return d;
}

}  // namespace hitch::runtime

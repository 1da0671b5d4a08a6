#pragma once
/// \file
/// The safety supervisor: a pure state machine evaluated once per control sample (and so
/// testable in plain calls). It decides whether the controller's commands may reach the
/// actuators. docs/safety.md lists every fault, its detection and its reaction.
///
///   kInitialising --(estimator warmed up, no fault)--> kStandby
///   kStandby  --engage request, no fault, mode != off, on the path, not at its end--> kEngaged
///                                                                      (else refused, reason)
///   kEngaged  --disengage request or mode off--> kStandby
///   kEngaged  --the tractor at the end of an open path--> kStandby     (path complete)
///   kEngaged  --any fault (solver: after max_fallback_samples)--> kSafeState (latched)
///   kSafeState --engage request, all faults cleared--> kEngaged       (explicit re-engage)
///   kSafeState --disengage request--> kStandby                         (acknowledge)
///
/// Only kEngaged steers. Every other state sends the safe commands: the tractor's guidance
/// command with status "not intended to steer" and the trailer axle told to hold its angle.

#include <cstdint>
#include <string>
#include <string_view>

#include "hitch/runtime/options.hpp"
#include "hitch/vio/transport.hpp"

namespace hitch::runtime {

enum class SupervisorState : std::uint8_t { kInitialising, kStandby, kEngaged, kSafeState };
[[nodiscard]] std::string_view to_string(SupervisorState state) noexcept;

/// Fault bits. A fault is a condition of this sample; the supervisor latches the ones that
/// tripped the safe state (SupervisorDecision::trip_faults) until a re-engage.
namespace fault {
inline constexpr std::uint32_t kTractorGnssStale = 1u << 0;  ///< Fix older than the limit.
inline constexpr std::uint32_t kTrailerGnssStale = 1u << 1;
inline constexpr std::uint32_t kTractorSteerStale = 1u << 2;  ///< Machine info / angle sensor.
inline constexpr std::uint32_t kTrailerFeedbackStale = 1u << 3;
inline constexpr std::uint32_t kE2eErrors = 1u << 4;             ///< Too many rejected frames.
inline constexpr std::uint32_t kBusOff = 1u << 5;                ///< Bus-off or transport down.
inline constexpr std::uint32_t kOperatorLockout = 1u << 6;       ///< Mechanical lockout active.
inline constexpr std::uint32_t kSteeringNotReady = 1u << 7;      ///< Tractor steering not ready.
inline constexpr std::uint32_t kTrailerActuatorFault = 1u << 8;  ///< Fault or manual override.
inline constexpr std::uint32_t kSolverFailure = 1u << 9;         ///< Fallbacks beyond the limit.
inline constexpr std::uint32_t kEstimatorFailure = 1u << 10;     ///< Estimator failed/non-finite.
inline constexpr std::uint32_t kWatchdog = 1u << 11;             ///< The loop stalled.
inline constexpr std::uint32_t kSendFailure = 1u << 12;          ///< Command frames not sent.
inline constexpr std::uint32_t kOffPath = 1u << 13;  ///< Engaged and off the path (confirmed).
inline constexpr int kCount = 14;
/// The faults of a measurement that arrived too long ago (the age limits).
inline constexpr std::uint32_t kAgeFaults =
    kTractorGnssStale | kTrailerGnssStale | kTractorSteerStale | kTrailerFeedbackStale;
/// Stable snake_case name of one bit ("tractor_gnss_stale"), "" for an unknown bit.
[[nodiscard]] std::string_view name(std::uint32_t bit) noexcept;
/// The names of the set bits, comma-separated in bit order ("tractor_gnss_stale,off_path"),
/// or "none". Allocates: for logs, events and reports, not the control step.
[[nodiscard]] std::string names(std::uint32_t faults);
}  // namespace fault

/// What the loop observed this sample.
struct SupervisorInput {
  double tractor_gnss_age_s = 1e9;  ///< Age of the newest fix, s (large when never seen).
  double trailer_gnss_age_s = 1e9;
  double tractor_steer_age_s = 1e9;
  double trailer_feedback_age_s = 1e9;
  int e2e_errors_in_window = 0;  ///< Rejected protected frames within e2e_window_s.
  vio::BusState bus_state = vio::BusState::kErrorActive;
  bool operator_lockout = false;
  bool steering_ready = true;
  bool trailer_actuator_fault = false;
  bool estimator_ok = true;  ///< Finite estimate from a successful (or GNSS-less) update.
  bool estimator_warmed_up = false;
  int consecutive_fallbacks = 0;  ///< Samples in a row with a solver fallback (0: none).
  bool watchdog_tripped = false;  ///< The watchdog fired since the last sample.
  bool send_failed = false;       ///< The previous sample's command frames were not all sent.
  Mode mode = Mode::kOff;         ///< The active mode.
  /// Both bodies are within the acquisition window of the path (PathMonitor): an engagement
  /// needs it.
  bool on_path = true;
  /// The tractor is at (or past) the end of an open path: an engagement ends (path complete)
  /// and none is granted.
  bool at_path_end = false;
  /// Engaged and off the path beyond the limits for the confirmation time (PathMonitor).
  bool off_path = false;
};

enum class Request : std::uint8_t { kNone, kEngage, kDisengage };

/// Why a request was refused.
enum class Refusal : std::uint8_t {
  kNone = 0,
  kModeOff,       ///< Engage with mode off: choose a structure first.
  kFaultActive,   ///< Engage while a fault is active (SupervisorDecision::faults says which).
  kInitialising,  ///< Engage before the estimator has warmed up.
  kAlreadyEngaged,
  kNotEngaged,    ///< Disengage while not engaged or in the safe state.
  kQueueFull,     ///< The loop's request mailbox is full (retry).
  kTimeout,       ///< The loop did not answer in time (it is stalled or stopped).
  kStopped,       ///< The runtime is not running.
  kEngaged,       ///< Not while guidance is engaged (e.g. changing the path): disengage first.
  kNotOnPath,     ///< Engage outside the acquisition window (the request's figures say where).
  kPathComplete,  ///< Engage with the tractor at the end of an open path: nothing left to drive.
};
[[nodiscard]] std::string_view to_string(Refusal refusal) noexcept;

struct SupervisorDecision {
  SupervisorState state = SupervisorState::kInitialising;
  SupervisorState previous = SupervisorState::kInitialising;
  std::uint32_t faults = 0;          ///< Active this sample.
  std::uint32_t trip_faults = 0;     ///< Latched: what caused the current safe state.
  bool steer = false;                ///< Send the controller's commands (state == kEngaged).
  Refusal refusal = Refusal::kNone;  ///< For the request of this sample.
  /// This sample ended the engagement at the end of the path (kEngaged -> kStandby).
  bool completed = false;
  [[nodiscard]] bool changed() const noexcept { return state != previous; }
};

class Supervisor {
 public:
  /// Validates `options` (std::invalid_argument).
  explicit Supervisor(const SupervisorOptions& options);
  /// One sample: evaluates the faults of `input`, applies `request`, returns the decision.
  SupervisorDecision update(const SupervisorInput& input, Request request) noexcept;
  /// Active faults of `input` under the options (without state).
  [[nodiscard]] std::uint32_t evaluate(const SupervisorInput& input) const noexcept;
  [[nodiscard]] SupervisorState state() const noexcept { return state_; }
  [[nodiscard]] std::uint32_t trip_faults() const noexcept { return trip_faults_; }
  [[nodiscard]] const SupervisorOptions& options() const noexcept { return options_; }

 private:
  SupervisorOptions options_;
  SupervisorState state_ = SupervisorState::kInitialising;
  std::uint32_t trip_faults_ = 0;
};

}  // namespace hitch::runtime

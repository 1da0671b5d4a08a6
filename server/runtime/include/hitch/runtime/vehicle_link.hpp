#pragma once
/// \file
/// The control loop's view of the bus: received frames (stamped by the transport) decoded into
/// the latest measurements, and the loop's decisions encoded into command frames. Pure and
/// allocation-free after construction: no transport, clock or thread inside (the loop passes
/// frames in and takes frames out), so it is tested in plain calls.
///
/// Accepted frames (everything else is counted and ignored):
///   PGN 129025 from tractor_gnss / trailer_gnss            -> GNSS fixes (field east/north)
///   PGN 0xAC00 from tractor_steering                       -> machine info; delta_t when the
///                                                             angle source is kMachineInfo
///   PGN 0xFF52 from steering_angle_sensor (E2E-checked)    -> delta_t when kAngleSensor
///   PGN 0xFF51 from trailer_steering (E2E-checked)         -> delta_i and actuator status
/// Protected frames rejected by the E2eChecker (bad CRC, repeated or stale counter) count as
/// E2E errors with their receive time, for the supervisor's windowed limit.

#include <array>
#include <atomic>
#include <cstdint>

#include "hitch/runtime/options.hpp"
#include "hitch/runtime/supervisor.hpp"
#include "hitch/vio/e2e.hpp"
#include "hitch/vio/geodesy.hpp"
#include "hitch/vio/guidance.hpp"
#include "hitch/vio/proprietary.hpp"

namespace hitch::runtime {

/// A timestamped value; `received_ns` is 0 until the first one.
struct GnssFix {
  double east_m = 0.0;
  double north_m = 0.0;
  std::int64_t received_ns = 0;
};
struct SteerAngle {
  double angle_rad = 0.0;
  std::int64_t received_ns = 0;
};

/// The newest value of every measurement.
struct LinkMeasurements {
  GnssFix tractor_gnss;
  GnssFix trailer_gnss;
  SteerAngle tractor_steer;  ///< delta_t from the configured source.
  SteerAngle trailer_steer;  ///< delta_i from the trailer feedback.
  vio::GuidanceMachineInfo machine_info;
  std::int64_t machine_info_ns = 0;
  vio::TrailerSteeringFeedback trailer_feedback;
  std::int64_t trailer_feedback_ns = 0;
};

/// Frame counters since construction.
struct LinkCounters {
  std::uint64_t received = 0;       ///< Every frame passed to on_frame().
  std::uint64_t accepted = 0;       ///< Used to update a measurement.
  std::uint64_t decode_errors = 0;  ///< A known PGN from a known sender that failed to decode.
  std::uint64_t e2e_checksum = 0;   ///< Rejected: CRC mismatch.
  std::uint64_t e2e_repeated = 0;   ///< Rejected: duplicate counter.
  std::uint64_t e2e_stale = 0;      ///< Rejected: counter behind (reordered / replayed).
  std::uint64_t e2e_lost = 0;       ///< Frames missing by counter gaps (not rejections).
  std::uint64_t ignored = 0;        ///< Other PGNs or senders (not ours), error frames.
  [[nodiscard]] std::uint64_t e2e_rejected() const noexcept {
    return e2e_checksum + e2e_repeated + e2e_stale;
  }
};

/// What the loop sends this sample.
struct CommandRequest {
  bool steer = false;              ///< Engaged: the actuators follow the angles below.
  bool hold = false;               ///< Safe state: trailer told to hold (else disengaged).
  double tractor_steer_rad = 0.0;  ///< Finite and within the limits (clamped again here).
  double trailer_steer_rad = 0.0;
  vio::ControllerState state = vio::ControllerState::kInitialising;
  vio::ControlMode mode = vio::ControlMode::kOff;
  std::uint16_t cycle = 0;
  std::uint8_t e2e_errors = 0;
  std::uint8_t safe_state_reason = 0;  ///< 1 + the index of the lowest trip fault bit, 0 none.
};

/// The three frames of a sample: guidance command (tractor), trailer command, heartbeat.
struct CommandFrames {
  std::array<vio::CanFrame, 3> frames{};
  int count = 0;  ///< Frames that encoded (3 unless an input was unusable: never send garbage).
};

class VehicleLink {
 public:
  /// `frame`: the field frame (copied by reference: must outlive the link).
  VehicleLink(const RuntimeOptions& options, const vio::FieldFrame& frame);

  /// Decodes one received frame (its timestamp_ns is the arrival time).
  void on_frame(const vio::CanFrame& frame) noexcept;
  [[nodiscard]] const LinkMeasurements& measurements() const noexcept { return m_; }
  [[nodiscard]] const LinkCounters& counters() const noexcept { return counters_; }
  /// E2E rejections received at or after `since_ns`, up to the last kErrorHistory.
  [[nodiscard]] int e2e_errors_since(std::int64_t since_ns) const noexcept;

  /// Encodes a sample's commands. Every angle is clamped to the steering limits; a non-finite
  /// angle turns the request into the safe one (not steering, trailer hold, angle 0), so no NaN
  /// or out-of-range value can reach the bus. Thread-safe (the watchdog sends through it too):
  /// it reads only `request`, the constant options and atomic rolling counters.
  [[nodiscard]] CommandFrames encode(const CommandRequest& request) const noexcept;

  static constexpr int kErrorHistory = 64;

 private:
  void note_e2e(const vio::E2eResult& r, std::int64_t t_ns) noexcept;
  bool check_e2e(const vio::CanFrame& f) noexcept;

  vio::BusAddresses addresses_;
  const vio::FieldFrame& field_;
  TractorAngleSource angle_source_;
  double wheelbase_m_;
  control::SteeringLimits limits_;
  LinkMeasurements m_;
  LinkCounters counters_;
  vio::E2eChecker e2e_;
  std::array<std::int64_t, kErrorHistory> error_ns_{};
  int error_next_ = 0;
  // Shared by the loop and the watchdog, so that the receivers see one counter sequence.
  mutable std::atomic<std::uint8_t> trailer_counter_{0};
  mutable std::atomic<std::uint8_t> heartbeat_counter_{0};
};

}  // namespace hitch::runtime

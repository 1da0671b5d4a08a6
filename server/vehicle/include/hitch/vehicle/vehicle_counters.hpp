#pragma once
/// \file
/// What the virtual vehicle counts about the frames it receives and sends.

#include <cstdint>

namespace hitch::vehicle {

/// Cumulative counts since construction. Every received frame lands in exactly one of
/// `accepted`, the `ignored_*` and the `rejected_*` fields, so they sum to `frames_received`.
struct VehicleCounters {
  std::uint64_t frames_received = 0;  ///< Every frame passed to on_frame().
  /// Valid frames from the controller: a guidance command for the tractor, a trailer command or
  /// a heartbeat that decoded and (proprietary ones) passed the E2E check. They refresh
  /// "controller alive", even under the operator lockout.
  std::uint64_t frames_accepted = 0;

  std::uint64_t ignored_foreign_source = 0;  ///< Not from the controller's address (or 11-bit).
  std::uint64_t ignored_unknown_pgn = 0;     ///< From the controller, a PGN the vehicle ignores.
  /// A guidance command addressed to another node than the tractor steering ECU.
  std::uint64_t ignored_wrong_destination = 0;

  std::uint64_t rejected_checksum = 0;   ///< E2E: CRC mismatch (corrupted or forged).
  std::uint64_t rejected_repeated = 0;   ///< E2E: rolling counter repeated (duplicate).
  std::uint64_t rejected_stale = 0;      ///< E2E: counter behind the last one (late, replayed).
  std::uint64_t rejected_e2e_other = 0;  ///< E2E: not an 8-byte data frame, or stream table full.
  /// The decoder refused the frame: format, length, out-of-range value or undefined enumerator.
  std::uint64_t rejected_malformed = 0;

  /// Accepted proprietary frames whose rolling counter jumped (E2E kSkipped), and the number of
  /// frames missing in those jumps.
  std::uint64_t e2e_counter_gaps = 0;
  std::uint64_t e2e_lost_frames = 0;

  std::uint64_t guidance_commands_applied = 0;  ///< Guidance commands taken into effect.
  std::uint64_t trailer_commands_applied = 0;   ///< Trailer commands taken into effect.
  std::uint64_t heartbeats = 0;                 ///< Accepted controller heartbeats.
  /// Accepted guidance/trailer commands not applied because the operator lockout was on.
  std::uint64_t commands_ignored_lockout = 0;
  /// Times the controller fell silent for longer than command_timeout_s (the vehicle then
  /// holds the steering and stops).
  std::uint64_t command_timeouts = 0;

  std::uint64_t frames_emitted = 0;  ///< Frames returned by poll_frames().
  /// Frames not emitted because the encoder (or the WGS84 conversion) refused the value; never
  /// expected, but such a frame is dropped rather than sent.
  std::uint64_t encode_errors = 0;
  /// Tracking samples lost because the metrics storage could not grow (out of memory).
  std::uint64_t metrics_dropped = 0;

  /// Sum of the ignored_* fields.
  [[nodiscard]] std::uint64_t frames_ignored() const noexcept {
    return ignored_foreign_source + ignored_unknown_pgn + ignored_wrong_destination;
  }
  /// Sum of the rejected_* fields.
  [[nodiscard]] std::uint64_t frames_rejected() const noexcept {
    return rejected_checksum + rejected_repeated + rejected_stale + rejected_e2e_other +
           rejected_malformed;
  }
};

}  // namespace hitch::vehicle

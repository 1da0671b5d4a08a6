#pragma once
/// \file
/// The virtual vehicle in real time: one loop that moves frames between a VirtualVehicle and a
/// CAN transport, driven by std::chrono::steady_clock. Used by `hitch vehicle` (a process of its
/// own, UDP) and by `hitch serve` (a thread with one end of a socketpair).

#include <atomic>
#include <cstdint>
#include <functional>
#include <string_view>

#include "hitch/vehicle/virtual_vehicle.hpp"
#include "hitch/vio/transport.hpp"

namespace hitch::vehicle {

/// Why run_virtual_vehicle() returned.
enum class VehicleStopReason : std::uint8_t {
  kStopRequested,  ///< The `stop` flag was set.
  kLapsReached,    ///< The true progress reached VehicleLoopOptions::max_laps.
  kTransportDown,  ///< The transport is BusState::kDown (the peer is gone).
};

/// "stop requested", "laps reached", "transport down".
[[nodiscard]] std::string_view to_string(VehicleStopReason reason) noexcept;

struct VehicleLoopOptions {
  /// Stop once VirtualVehicle::laps() reaches this; 0 (or less) = no limit.
  double max_laps = 0.0;
  /// Called on the loop's thread after every tick, once the due frames were sent, with the
  /// vehicle and its time in s. May be empty. Keep it short: the loop waits for it (e.g. apply a
  /// signal's flag, print progress now and then).
  std::function<void(VirtualVehicle& vehicle, double now_s)> on_tick;
};

/// What the loop did.
struct VehicleLoopResult {
  VehicleStopReason reason = VehicleStopReason::kStopRequested;
  double duration_s = 0.0;          ///< Wall time in the loop, s.
  std::uint64_t ticks = 0;          ///< Loop iterations (one per vehicle tick_s, if on time).
  std::uint64_t late_ticks = 0;     ///< Ticks started more than one tick_s late (re-anchored).
  std::uint64_t frames_sent = 0;    ///< Frames the transport accepted.
  std::uint64_t send_failures = 0;  ///< Frames the transport refused (full buffer, no peer yet).
  /// Failed receives (malformed input, system errors, error frames); the loop carries on.
  std::uint64_t receive_errors = 0;
};

/// Runs `vehicle` on `transport` in real time until `stop` is set, max_laps is reached or the
/// transport goes down. Each iteration waits in transport.receive() (never busy) until the next
/// tick (vehicle.options().tick_s), handing each frame to on_frame() with its arrival time; then
/// poll_frames() (which advances the plant) and send() of every due frame. The vehicle's time
/// continues from vehicle.time_s(). The stop flag is read at least once per tick. A loop that
/// falls more than one tick behind re-anchors its schedule instead of bursting. Does not throw
/// (except from on_tick); blocks the calling thread.
VehicleLoopResult run_virtual_vehicle(VirtualVehicle& vehicle, vio::CanTransport& transport,
                                      const std::atomic<bool>& stop,
                                      const VehicleLoopOptions& options = {});

}  // namespace hitch::vehicle

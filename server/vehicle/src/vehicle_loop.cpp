#include "hitch/vehicle/vehicle_loop.hpp"

#include <array>
#include <chrono>
#include <thread>

namespace hitch::vehicle {
namespace {

using Clock = std::chrono::steady_clock;

/// The vehicle's time: its time at the start plus the steady clock's elapsed time, s.
struct VehicleTime {
  Clock::time_point start;
  double start_s = 0.0;
  [[nodiscard]] double now_s() const noexcept {
    return start_s + std::chrono::duration<double>(Clock::now() - start).count();
  }
};

/// Receives until `deadline`, handing frames to the vehicle. False when the transport is down.
bool receive_until(VirtualVehicle& vehicle, vio::CanTransport& transport,
                   const std::atomic<bool>& stop, Clock::time_point deadline,
                   const VehicleTime& time, VehicleLoopResult& result) {
  vio::CanFrame frame;
  while (!stop.load(std::memory_order_relaxed)) {
    const auto remaining = deadline - Clock::now();
    if (remaining <= Clock::duration::zero()) return true;
    const vio::ReceiveResult r =
        transport.receive(frame, std::chrono::duration_cast<std::chrono::nanoseconds>(remaining));
    switch (r.status) {
      case vio::IoStatus::kOk: vehicle.on_frame(frame, time.now_s()); break;
      case vio::IoStatus::kTimeout: return true;
      case vio::IoStatus::kPeerClosed: return false;
      case vio::IoStatus::kMalformed:
      case vio::IoStatus::kErrorFrame: ++result.receive_errors; break;  // one input consumed
      default:
        // A failing system call returns at once: wait for the tick rather than spin.
        ++result.receive_errors;
        std::this_thread::sleep_until(deadline);
        return transport.state() != vio::BusState::kDown;
    }
    if (transport.state() == vio::BusState::kDown) return false;
  }
  return true;
}

}  // namespace

std::string_view to_string(VehicleStopReason reason) noexcept {
  switch (reason) {
    case VehicleStopReason::kStopRequested: return "stop requested";
    case VehicleStopReason::kLapsReached: return "laps reached";
    case VehicleStopReason::kTransportDown: return "transport down";
  }
  return "unknown";
}

VehicleLoopResult run_virtual_vehicle(VirtualVehicle& vehicle, vio::CanTransport& transport,
                                      const std::atomic<bool>& stop,
                                      const VehicleLoopOptions& options) {
  VehicleLoopResult result;
  const auto tick = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(vehicle.options().tick_s));
  const Clock::time_point start = Clock::now();
  const VehicleTime time{start, vehicle.time_s()};
  std::array<vio::CanFrame, VirtualVehicle::kMaxFramesPerPoll> frames{};
  Clock::time_point next_tick = start;  // frames due at the start go out at once

  while (true) {
    if (stop.load(std::memory_order_relaxed)) {
      result.reason = VehicleStopReason::kStopRequested;
      break;
    }
    if (transport.state() == vio::BusState::kDown ||
        !receive_until(vehicle, transport, stop, next_tick, time, result)) {
      result.reason = VehicleStopReason::kTransportDown;
      break;
    }
    if (stop.load(std::memory_order_relaxed)) continue;  // reported at the top

    const double t_s = time.now_s();
    const std::size_t n = vehicle.poll_frames(t_s, frames);
    for (std::size_t i = 0; i < n; ++i) {
      const vio::SendResult r = transport.send(frames[i]);
      if (r.ok()) {
        ++result.frames_sent;
      } else {
        ++result.send_failures;
      }
    }
    ++result.ticks;
    if (options.on_tick) options.on_tick(vehicle, t_s);
    if (options.max_laps > 0.0 && vehicle.laps() >= options.max_laps) {
      result.reason = VehicleStopReason::kLapsReached;
      break;
    }
    next_tick += tick;
    const Clock::time_point now = Clock::now();
    if (now - next_tick > tick) {  // more than a tick behind: do not burst to catch up
      ++result.late_ticks;
      next_tick = now + tick;
    }
  }
  result.duration_s = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

}  // namespace hitch::vehicle

#pragma once
// Test helper: the frames a controller sends to the virtual vehicle, and decoding of what the
// vehicle sends back.

#include <gtest/gtest.h>

#include <cstdint>
#include <optional>
#include <vector>

#include "hitch/vio/codec.hpp"
#include "hitch/vio/e2e.hpp"
#include "hitch/vio/guidance.hpp"
#include "hitch/vio/j1939.hpp"
#include "hitch/vio/proprietary.hpp"

namespace hitch::testing {

/// Encodes the controller's frames with the default addresses and its own rolling counters.
class FakeController {
 public:
  explicit FakeController(vio::BusAddresses addresses = {}) : addresses_(addresses) {}

  /// Guidance System Command to the tractor steering ECU.
  vio::CanFrame guidance(std::optional<double> curvature_per_m,
                         vio::CurvatureCommandStatus status) const {
    const vio::EncodeResult r = vio::encode(vio::GuidanceSystemCommand{curvature_per_m, status},
                                            addresses_.controller, addresses_.tractor_steering);
    EXPECT_TRUE(r.ok()) << vio::to_string(r.error);
    return r.frame;
  }
  vio::CanFrame steer(double curvature_per_m) const {
    return guidance(curvature_per_m, vio::CurvatureCommandStatus::kIntendedToSteer);
  }

  /// Trailer Steering Command with the next counter (or `counter` when given).
  vio::CanFrame trailer(double angle_rad, vio::TrailerSteerMode mode,
                        std::optional<std::uint8_t> counter = std::nullopt) {
    const std::uint8_t c = counter ? *counter : trailer_counter_.next();
    const vio::EncodeResult r =
        vio::encode(vio::TrailerSteeringCommand{angle_rad, mode, c}, addresses_.controller);
    EXPECT_TRUE(r.ok()) << vio::to_string(r.error);
    return r.frame;
  }

  /// Controller Heartbeat with the next counter; engaged unless told otherwise.
  vio::CanFrame heartbeat(vio::ControllerState state = vio::ControllerState::kEngaged,
                          std::uint8_t reason = 0) {
    vio::ControllerHeartbeat hb;
    hb.state = state;
    hb.safe_state_reason = reason;
    hb.mode = vio::ControlMode::kCentralized;
    hb.cycle_count = cycles_++;
    hb.counter = heartbeat_counter_.next();
    const vio::EncodeResult r = vio::encode(hb, addresses_.controller);
    EXPECT_TRUE(r.ok()) << vio::to_string(r.error);
    return r.frame;
  }

  const vio::BusAddresses& addresses() const noexcept { return addresses_; }

 private:
  vio::BusAddresses addresses_;
  vio::RollingCounter trailer_counter_;
  vio::RollingCounter heartbeat_counter_;
  std::uint16_t cycles_ = 0;
};

/// PGN and source address of a frame.
inline std::uint32_t pgn_of(const vio::CanFrame& f) { return vio::decode_id(f.id).pgn; }
inline std::uint8_t source_of(const vio::CanFrame& f) {
  return vio::decode_id(f.id).source_address;
}

/// The frames of `frames` with this PGN (and source, unless 0xFF).
inline std::vector<vio::CanFrame> select(const std::vector<vio::CanFrame>& frames,
                                         std::uint32_t pgn, std::uint8_t source = 0xFF) {
  std::vector<vio::CanFrame> out;
  for (const auto& f : frames) {
    if (pgn_of(f) == pgn && (source == 0xFF || source_of(f) == source)) out.push_back(f);
  }
  return out;
}

}  // namespace hitch::testing

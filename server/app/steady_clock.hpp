#pragma once
/// \file
/// The application's monotonic clock, injected into the controllers (control/ reads no clock).

#include <chrono>

#include "hitch/control/controllers/clock.hpp"

namespace hitch::app {

/// hitch::control::Clock over std::chrono::steady_clock: seconds since an unspecified epoch,
/// monotonic, allocation-free and thread-safe.
class SteadyClock final : public control::Clock {
 public:
  /// Seconds since the steady clock's epoch (only differences are meaningful).
  double now_s() const noexcept override {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
};

}  // namespace hitch::app

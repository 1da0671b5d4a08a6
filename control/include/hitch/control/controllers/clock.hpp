#pragma once
/// \file
/// A monotonic clock injected into the controllers, so that control/ reads no clock itself and
/// tests can use a fake one.

namespace hitch::control {

/// Monotonic time source in seconds. Implementations must be cheap, allocation-free and
/// thread-safe (the application wraps std::chrono::steady_clock).
class Clock {
 public:
  virtual ~Clock() = default;
  virtual double now_s() const noexcept = 0;
};

}  // namespace hitch::control

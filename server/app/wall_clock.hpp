#pragma once
/// \file
/// The runtime stamps everything with CLOCK_MONOTONIC (runtime::monotonic_now_ns); records for
/// people and for the store carry wall-clock (Unix) times. The offset between the two is taken
/// once: a wall clock that steps later (NTP, GNSS time) does not make a run's times jump.

#include <chrono>
#include <cstdint>

#include "hitch/runtime/runtime.hpp"

namespace hitch::app {

[[nodiscard]] inline std::int64_t unix_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// Add to a CLOCK_MONOTONIC time to get Unix time, ns.
[[nodiscard]] inline std::int64_t monotonic_to_unix_offset_ns() {
  return unix_now_ns() - runtime::monotonic_now_ns();
}

}  // namespace hitch::app

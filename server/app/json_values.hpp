#pragma once
/// \file
/// JSON values shared by the API's answers and the live stream, so that both spell a fault set
/// and a missing number the same way.

#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>

#include "hitch/runtime/supervisor.hpp"

namespace hitch::app {

/// The number, or null when it is not finite (JSON has no NaN or infinity).
[[nodiscard]] inline nlohmann::json finite_or_null(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

/// The names of the fault bits set in `faults` ("tractor_gnss_stale", ...), lowest bit first.
[[nodiscard]] inline nlohmann::json fault_array(std::uint32_t faults) {
  nlohmann::json names = nlohmann::json::array();
  for (int b = 0; b < runtime::fault::kCount; ++b) {
    const std::uint32_t bit = 1u << b;
    if ((faults & bit) != 0) names.push_back(runtime::fault::name(bit));
  }
  return names;
}

}  // namespace hitch::app

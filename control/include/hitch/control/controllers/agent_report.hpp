#pragma once
/// \file
/// Per-agent outcome of one control sample: timing and solver status. Plain values, so that
/// metrics, telemetry and storage can use them without knowing the controllers.

#include <array>
#include <cstdint>
#include <string_view>

#include "hitch/control/solvers/solve_status.hpp"

namespace hitch::control {

/// The five NMPC agents of the three structures (paper, Table II).
enum class AgentId : std::uint8_t {
  kCentralized,
  kDecentralizedTractor,
  kDecentralizedTrailer,
  kDistributedTractor,  ///< cooperative (cDiNMPC, eq. 29)
  kDistributedTrailer,  ///< independent (iDiNMPC, eq. 31)
};
inline constexpr int kAgentCount = 5;

/// Stable names used in JSON, CSV and the API.
constexpr std::string_view to_string(AgentId id) noexcept {
  switch (id) {
    case AgentId::kCentralized: return "centralized";
    case AgentId::kDecentralizedTractor: return "decentralized-tractor";
    case AgentId::kDecentralizedTrailer: return "decentralized-trailer";
    case AgentId::kDistributedTractor: return "distributed-tractor";
    case AgentId::kDistributedTrailer: return "distributed-trailer";
  }
  return "unknown";
}

/// Timing and status of one agent in one sample. Times in seconds, measured with the clock the
/// caller injected into the controller (zero where none was given). With Ipopt the whole solve
/// counts as feedback; with real-time iterations preparation happens before the estimate arrives.
struct AgentReport {
  AgentId agent = AgentId::kCentralized;
  SolveStatus status = SolveStatus::kNotRun;
  int iterations = 0;
  double preparation_s = 0.0;
  double feedback_s = 0.0;
  double overall_s = 0.0;
  bool used_fallback = false;  ///< The command came from the shifted previous plan.
};

/// At most two agents act in one sample.
inline constexpr int kMaxAgentsPerController = 2;

/// The reports of the agents of one sample; only the first `count` entries are meaningful.
struct AgentReports {
  std::array<AgentReport, kMaxAgentsPerController> items{};
  int count = 0;
};

}  // namespace hitch::control

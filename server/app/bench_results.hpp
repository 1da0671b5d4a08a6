#pragma once
// Private to the app: what `hitch bench` measures (bench.cpp) and how it is reported
// (bench_report.cpp).

#include <array>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "bench.hpp"
#include "hitch/control/metrics/metrics.hpp"

namespace hitch::app::bench_detail {

using control::AgentId;
using control::AgentTimingSummary;
using control::ControllerStructure;
using control::RtiQpMethod;
using control::TimingStats;
using nlohmann::json;

inline constexpr double kUsPerS = 1e6;
inline constexpr double kSPerMs = 1e-3;

/// The structures in the paper's table order.
inline constexpr std::array<ControllerStructure, 3> kStructures{
    ControllerStructure::kCentralized, ControllerStructure::kDistributed,
    ControllerStructure::kDecentralized};

/// Horizon scaling: N values, the horizon length of the first series and the Ts of the second.
inline constexpr std::array<int, 4> kScalingHorizons{15, 30, 60, 120};
inline constexpr double kScalingHorizonLength_s = 3.0;
inline constexpr double kScalingFixedDt_s = 0.1;
/// Laps per scaling row (at most): 16 runs, some at Ts = 25 ms, would otherwise take minutes.
inline constexpr double kScalingMaxLaps = 0.25;
inline constexpr std::array<RtiQpMethod, 2> kQpMethods{RtiQpMethod::kRiccati,
                                                       RtiQpMethod::kCondensed};

/// The timing goals of the real-time iteration.
inline constexpr double kGoalCentralizedStep_us = 60.0;
inline constexpr double kGoalCentralizedFeedback_us = 15.0;
inline constexpr double kGoalDecentralizedAgent_us = 15.0;
inline constexpr double kGoalIpoptOverRti = 40.0;
inline constexpr double kGoalPaperOverRti = 100.0;
inline constexpr double kGoalLongHorizon_us = 1000.0;
inline constexpr int kGoalLongHorizonSteps = 120;

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// What one simulated run of the bench gives (over its engaged samples).
struct LapTimes {
  int samples = 0;
  int solver_failures = 0;
  std::vector<AgentTimingSummary> agents;  ///< In order of first appearance.
  TimingStats sample_wall;                 ///< s
};

/// The runs of one structure: rti with --agent-threads, rti with the other thread count (two
/// agents only), ipopt (unless --skip-ipopt).
struct StructureTimes {
  ControllerStructure structure = ControllerStructure::kCentralized;
  LapTimes rti;
  int rti_threads = 1;
  std::optional<LapTimes> rti_other;
  std::optional<LapTimes> ipopt;
};

/// One row of the horizon scaling table (centralized, rti).
struct ScalingRow {
  std::string series;
  RtiQpMethod qp = RtiQpMethod::kRiccati;
  int horizon_steps = 0;
  double dt_s = 0.0;
  int samples = 0;
  int solver_failures = 0;
  AgentTimingSummary times;
};

/// One timing goal; `value` is empty when it was not measured.
struct Goal {
  std::string text;
  std::optional<double> value;
  double limit = 0.0;
  enum class Kind { kAtMost, kAtLeast, kGreater } kind = Kind::kAtMost;
  std::optional<bool> met() const {
    if (!value) return std::nullopt;
    switch (kind) {
      case Kind::kAtMost: return *value <= limit;
      case Kind::kAtLeast: return *value >= limit;
      case Kind::kGreater: return *value > limit;
    }
    return std::nullopt;
  }
};

/// The summary of agent `id` in `lap`, or nullptr.
inline const AgentTimingSummary* find_agent(const LapTimes& lap, AgentId id) {
  for (const auto& a : lap.agents) {
    if (a.agent == id) return &a;
  }
  return nullptr;
}

/// Laps of every scaling row: min(kScalingMaxLaps, --laps).
double scaling_laps(const BenchArgs& args);

std::vector<Goal> evaluate_goals(const std::vector<StructureTimes>& all,
                                 const std::vector<ScalingRow>& scaling);
std::string format_agents(const std::vector<StructureTimes>& all, const BenchArgs& args);
std::string format_walls(const std::vector<StructureTimes>& all);
std::string format_scaling(const std::vector<ScalingRow>& rows, const BenchArgs& args);
std::string format_goals(const std::vector<Goal>& goals);
json bench_json(const BenchArgs& args, const std::vector<StructureTimes>& all,
                const std::optional<std::vector<ScalingRow>>& scaling,
                const std::vector<Goal>& goals, double load_before, double load_after);

}  // namespace hitch::app::bench_detail

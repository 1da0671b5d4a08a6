#pragma once
/// \file
/// The rows of the run store: plain values with the units in their names. hitch::db knows
/// nothing of the runtime or the controllers; server/app maps telemetry and events to these.
/// Times: `*_unix_ms` / `*_unix_ns` are wall-clock (UTC) epoch times; `t_s` is since run start.

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hitch::db {

/// How a run ended. kAborted also marks runs that were still running when the process died.
enum class RunOutcome : std::uint8_t { kCompleted, kStopped, kAborted, kSafeState };
/// Stable names stored in the database and used by the API: "completed", "stopped", "aborted",
/// "safe_state".
[[nodiscard]] std::string_view to_string(RunOutcome outcome) noexcept;
/// The inverse of to_string(); nullopt for an unknown name.
[[nodiscard]] std::optional<RunOutcome> run_outcome_from_string(std::string_view name) noexcept;

/// kRunning: begun, not ended. kEnded: end_run() was called. kAborted: found running when the
/// store was opened again (the process was killed): see Store::runs_aborted_at_open().
enum class RunState : std::uint8_t { kRunning, kEnded, kAborted };
/// "running", "ended", "aborted".
[[nodiscard]] std::string_view to_string(RunState state) noexcept;

/// What is known when a run begins.
struct RunStart {
  std::string controller;             ///< "centralized", "decentralized", "distributed".
  std::string trajectory_id;          ///< TrajectoryRecord::id (or a built-in path's name).
  std::string scenario_or_transport;  ///< Simulated scenario or vehicle transport URI.
  std::int64_t started_unix_ms = 0;
  std::string config_json = "{}";  ///< The effective configuration, as JSON text.
};

/// What is known when a run ends.
struct RunEnd {
  std::int64_t ended_unix_ms = 0;
  RunOutcome outcome = RunOutcome::kCompleted;
  std::string reason;               ///< Free text: "operator stop", the safe-state faults, ...
  std::string summary_json = "{}";  ///< The run's summary (the `hitch sim --json` shape).
};

/// A stored run.
struct RunInfo {
  std::int64_t id = 0;
  RunStart start;
  RunState state = RunState::kRunning;
  /// Present unless running. For an aborted run: the last sample's wall time (or the start),
  /// outcome kAborted and a reason saying it was recovered at open.
  std::optional<RunEnd> end;
  std::int64_t sample_count = 0;
  std::optional<double> first_sample_t_s;  ///< Empty without samples.
  std::optional<double> last_sample_t_s;
  std::optional<std::int64_t> last_sample_wall_unix_ns;
};

/// One control sample (fixed size: no allocation to copy it). Poses in the field frame (m,
/// rad), the estimate unless named true_*. Enumerations are stored as their numeric codes (the
/// application defines them): mode, state, statuses, agent ids.
struct SampleRow {
  std::int64_t run_id = 0;
  std::int64_t index = 0;  ///< Sample number within the run (decimation counts on it).
  double t_s = 0.0;        ///< Since run start.
  std::int64_t wall_unix_ns = 0;
  std::uint8_t mode = 0;
  std::uint8_t state = 0;
  std::uint32_t faults = 0;                          ///< Fault bits active in this sample.
  bool steering = false;                             ///< The commands asked the actuators to steer.
  double x_t_m = 0.0, y_t_m = 0.0, psi_t_rad = 0.0;  ///< Estimated tractor pose.
  double x_i_m = 0.0, y_i_m = 0.0, psi_i_rad = 0.0;  ///< Estimated trailer pose.
  double mu = 0.0, kappa = 0.0, eta = 0.0;           ///< Estimated slip parameters.
  double ref_tractor_x_m = 0.0, ref_tractor_y_m = 0.0;
  double ref_trailer_x_m = 0.0, ref_trailer_y_m = 0.0;
  double tractor_error_m = 0.0, trailer_error_m = 0.0;  ///< Distance to the path.
  bool tractor_on_curve = false, trailer_on_curve = false;
  double cmd_tractor_rad = 0.0, cmd_trailer_rad = 0.0;    ///< Steering sent.
  double meas_tractor_rad = 0.0, meas_trailer_rad = 0.0;  ///< Steering measured.
  double lateness_s = 0.0;
  double gnss_to_command_s = 0.0;  ///< GNSS fix -> command sent (negative: no fix yet).
  double progress_m = 0.0;         ///< Arc length travelled along the path.
  /// Agents that acted in this sample (0..2); agents[k] for k >= agent_count mean nothing.
  std::uint8_t agent_count = 0;
  struct Agent {
    std::uint8_t agent_id = 0;
    std::uint8_t status = 0;
    bool fallback = false;
    double preparation_s = 0.0, feedback_s = 0.0;
  } agents[2] = {};
  double estimator_preparation_s = 0.0, estimator_feedback_s = 0.0;
  std::uint8_t estimator_status = 0;
  /// Simulated runs: the plant's true poses (meaningless unless has_truth).
  bool has_truth = false;
  double true_x_t_m = 0.0, true_y_t_m = 0.0, true_x_i_m = 0.0, true_y_i_m = 0.0;
  /// Progress along the path (schema version 2): the tractor's arc length from the path's
  /// start, what is left to its end, and the time that takes at the estimated speed. NaN: not
  /// known (a closed path has no end; samples stored before version 2 have none of them).
  double path_done_m = std::numeric_limits<double>::quiet_NaN();
  double path_remaining_m = std::numeric_limits<double>::quiet_NaN();
  double time_to_go_s = std::numeric_limits<double>::quiet_NaN();
};
// Every field round-trips exactly, NaN and infinities included, with two exceptions from
// SQLite's REAL columns (t_s, tractor_error_m, trailer_error_m, lateness_s, path_done_m,
// path_remaining_m, time_to_go_s): -0.0 reads back as +0.0, and t_s must not be NaN (the row is
// refused: StoreError kConstraint).

/// A runtime event (mode switch, fault raised/cleared, supervisor action, ...).
struct EventRow {
  std::int64_t run_id = 0;  ///< 0: not in a run.
  std::int64_t wall_unix_ns = 0;
  std::int64_t sample_index = 0;
  std::string kind;                ///< "mode_changed", "fault_raised", ...
  std::string detail_json = "{}";  ///< Kind-specific details, as JSON text.
};

/// One version of an uploaded trajectory.
struct TrajectoryRecord {
  std::string id;  ///< "traj-<n>": one id per name; its versions are 1, 2, ...
  int version = 0;
  std::string name;
  std::string content_hash;    ///< SHA-256 (lower-case hex) of canonical_json.
  std::string format;          ///< The upload's format: "json", "csv", "geojson".
  std::string canonical_json;  ///< Empty in Store::list_trajectories().
  std::int64_t created_unix_ms = 0;
  bool active = false;  ///< This version is the active trajectory.
};

/// Filter and page of Store::list_runs(). Runs are listed newest first (start time, then id).
struct RunFilter {
  std::optional<std::int64_t> from_unix_ms;  ///< started_unix_ms >= from.
  std::optional<std::int64_t> to_unix_ms;    ///< started_unix_ms < to.
  std::optional<std::string> controller;
  std::optional<std::string> trajectory_id;
  int limit = 100;  ///< 1..kMaxRunPageSize.
  std::int64_t offset = 0;
};
inline constexpr int kMaxRunPageSize = 1000;

struct RunPage {
  std::vector<RunInfo> runs;
  std::int64_t total = 0;                   ///< Runs matching the filter (all pages).
  std::optional<std::int64_t> next_offset;  ///< Offset of the next page; empty on the last.
};

}  // namespace hitch::db

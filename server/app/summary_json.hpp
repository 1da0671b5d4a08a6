#pragma once
/// \file
/// Run summaries as JSON (what `hitch sim --json` prints and GET /api/v1/runs/{id}/summary
/// serves unchanged) and as fixed-width terminal tables next to the paper's field figures
/// (Tables I and II).
///
/// JSON shape (errors in metres, times in MILLISECONDS):
/// ```
/// {"controller": "centralized", "solver": "ipopt", "scenario": "wet-grass", "seed": 1,
///  "samples": 1600,
///  "errors_m": {"tractor": {"straight": {"mean": 0.0, "max": 0.0, "samples": 0},
///                           "curved": {...}},
///               "trailer": {"straight": {...}, "curved": {...}}},
///  "timing_ms": [{"agent": "centralized", "samples": 1600,
///                 "preparation": {"median": 0, "p95": 0, "max": 0},
///                 "feedback": {...}, "overall": {...}}],
///  "solver_failures": 0, "fallback_commands": 0, "bound_violations": 0,
///  "sample_wall_ms": {"preparation": {...}, "feedback": {...}, "overall": {...}},
///  "estimator": {"solver": "rti", "samples": 1600, "failures": 0,
///                "timing_ms": {"preparation": {...}, "feedback": {...}, "overall": {...}},
///                "slip": {"mu": {"final": 0.9, "mean": 0.9, "true_final": 0.9,
///                                "true_mean": 0.9}, "kappa": {...}, "eta": {...}},
///                "yaw_error_deg": {"tractor": {"mean": 0, "max": 0}, "trailer": {...}},
///                "position_error_m": {"tractor": {"mean": 0, "max": 0}, "trailer": {...}}}}
/// ```
/// "sample_wall_ms" and "estimator" are optional when reading (a run without an estimator).
/// The "samples" inside errors_m and timing_ms and "fallback_commands" are additions to the
/// original shape; summary_from_json() treats them as optional (0 when absent). Non-finite numbers
/// are written as null and read back as NaN.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hitch/control/metrics/metrics.hpp"

namespace hitch::app {

/// The summary object of one run. Times are converted from seconds to milliseconds.
[[nodiscard]] nlohmann::json to_json(const control::RunSummary& summary);

/// Inverse of to_json(). Throws std::invalid_argument naming the JSON path (e.g.
/// "errors_m.tractor.curved.mean", "timing_ms[1].agent") of a missing or mistyped field or an
/// unknown agent name. Times are converted from milliseconds back to seconds.
[[nodiscard]] control::RunSummary summary_from_json(const nlohmann::json& json);

/// {"runs": [to_json(run), ...]} in the given order (the `compare --json` output).
[[nodiscard]] nlohmann::json compare_to_json(const std::vector<control::RunSummary>& runs);

/// Inverse of compare_to_json(); throws std::invalid_argument naming the path (e.g.
/// "runs[2].seed") of a missing or mistyped field.
[[nodiscard]] std::vector<control::RunSummary> compare_from_json(const nlohmann::json& json);

/// Table I as fixed-width text: one "simulated" row per run (mean / max Euclidean error in m,
/// 3 decimals, straight and curved, tractor and trailer) and, when `with_paper`, the paper's
/// "paper (field)" row (mean only) after the run of the same controller. Ends with a newline.
[[nodiscard]] std::string format_table_i(const std::vector<control::RunSummary>& runs,
                                         bool with_paper);

/// Table I of runs on several seeds, one row per run: controller, seed, mean / max errors as in
/// format_table_i(), no paper rows. Ends with a newline.
[[nodiscard]] std::string format_table_i_seeds(const std::vector<control::RunSummary>& runs);

/// Table I of per-structure means over `seeds` seeds (sim_report.hpp, mean_over_seeds()): one
/// row per structure labelled "mean of N seeds", each followed by the paper's row. Ends with a
/// newline.
[[nodiscard]] std::string format_table_i_mean(const std::vector<control::RunSummary>& means,
                                              int seeds);

/// Table II as fixed-width text: per agent of each run, "simulated" rows for median, p95 and max
/// of preparation, feedback and overall times in ms and, when `with_paper`, the paper's single
/// reported value labelled "paper (field)". Ends with a newline.
[[nodiscard]] std::string format_table_ii(const std::vector<control::RunSummary>& runs,
                                          bool with_paper);

/// The estimator of each run: timing, failures, final and mean slip estimates beside the
/// plant's true values, yaw and position errors. Ends with a newline.
[[nodiscard]] std::string format_estimator(const std::vector<control::RunSummary>& runs);

}  // namespace hitch::app

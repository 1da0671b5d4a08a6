#pragma once
/// \file
/// A run's stored samples as the API writes them: one fixed list of columns, written as compact
/// JSON (`{"run_id", "columns": [...], "rows": [[...], ...]}`) or CSV with the same header.
/// Written by hand rather than through a JSON DOM: a one-hour run is 36,000 rows of 51 columns,
/// and building 1.7 million DOM values (or printing each double in its shortest round-trip form)
/// would cost several times the query itself. Numbers are rounded to a fixed resolution per
/// kind: t_s 0.1 ms, positions and distances 0.1 mm, angles and slip factors 1e-6, durations
/// 0.1 us (the store keeps full double precision; the API's history is for plots and tables).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "hitch/control/metrics/metrics.hpp"
#include "hitch/db/rows.hpp"

namespace hitch::app::api {

/// Most rows one samples request returns (a ten-hour run at 10 Hz).
inline constexpr std::int64_t kMaxSampleRows = 360'000;

/// The column names, in order (mode, state and statuses as names; NaN and infinities as null in
/// JSON and empty in CSV; true_* null unless the run was simulated; path_remaining_m and
/// time_to_go_s null on a closed path, and the three path_* / time_to_go_s null in samples
/// stored before schema version 2).
[[nodiscard]] const std::vector<std::string_view>& sample_columns();

[[nodiscard]] std::string samples_json(std::int64_t run_id, const std::vector<db::SampleRow>& rows);
[[nodiscard]] std::string samples_csv(const std::vector<db::SampleRow>& rows);

/// Tables I and II of stored samples (for a run that has no stored summary: running, or
/// aborted). The sample wall times are the sum of the agents' times (the stored rows keep the
/// agents' times, not the phase's wall time).
[[nodiscard]] control::RunSummary summary_of_rows(const std::vector<db::SampleRow>& rows,
                                                  const std::string& controller,
                                                  const std::string& scenario,
                                                  const control::SteeringLimits& limits);

}  // namespace hitch::app::api

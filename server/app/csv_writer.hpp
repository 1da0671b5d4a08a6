#pragma once
/// \file
/// Per-sample CSV output of a simulated run (`hitch sim --csv`): one header line, then one row
/// per sample of the control loop (warm-up included) with the vehicle's truth at that sample,
/// written as the samples arrive.

#include <ostream>
#include <span>
#include <string>
#include <string_view>

#include "hitch/simulation/run.hpp"

namespace hitch::app {

/// The CSV columns in order. States and references in the local east/north frame (m, rad),
/// steering angles in rad, times in ms for the agents. `index` is the loop's sample number,
/// `time_s` the vehicle's time at the sample; the plain state, steering, slip and error columns
/// are the vehicle's TRUE values at the sample, `est_*` and `meas_*` what the loop saw, `cmd_*`
/// the angles sent (the measured angles held while not steering). `state` is the supervisor's
/// state, `faults` and `trip_faults` runtime::fault bit masks, `est_*_error_m` the loop's
/// distances of the estimated body points to the path. `*_on_curve`, `agentK_fallback` and
/// `steering` are 0/1; the seven `agentK_*` columns of an unused agent slot are empty (both
/// before the estimator has started).
[[nodiscard]] std::span<const std::string_view> csv_columns() noexcept;

/// Writes samples to a stream the caller owns (typically a buffered std::ofstream) as CSV rows.
/// Floating-point values are written with %.9g. Not thread-safe; called on the loop's thread.
class CsvSampleWriter final : public simulation::SampleObserver {
 public:
  /// Writes the header line. `out` must outlive the writer.
  explicit CsvSampleWriter(std::ostream& out);

  /// Appends one row (no flush; the stream buffers).
  void on_sample(const runtime::SampleTelemetry& telemetry,
                 const simulation::VehicleTruth& truth) override;

  /// Number of data rows written so far.
  [[nodiscard]] int rows() const noexcept { return rows_; }

 private:
  std::ostream& out_;
  std::string line_;  ///< Reused row buffer.
  int rows_ = 0;
};

}  // namespace hitch::app

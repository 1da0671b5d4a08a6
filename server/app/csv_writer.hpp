#pragma once
/// \file
/// Per-sample CSV output of a closed-loop run (`hitch sim --csv`): one header line, then one row
/// per SampleRecord, written as the samples arrive.

#include <ostream>
#include <span>
#include <string>
#include <string_view>

#include "hitch/control/sim/closed_loop.hpp"

namespace hitch::app {

/// The CSV columns in order. States and references in the local east/north frame (m, rad),
/// steering angles in rad, times in ms for the agents. `*_on_curve` and `agentK_fallback` are
/// 0/1; the six `agentK_*` columns of an unused agent slot are empty.
[[nodiscard]] std::span<const std::string_view> csv_columns() noexcept;

/// Writes samples to a stream the caller owns (typically a buffered std::ofstream) as CSV rows.
/// Floating-point values are written with %.9g. Not thread-safe; called on the loop's thread.
class CsvSampleWriter final : public control::SampleObserver {
 public:
  /// Writes the header line. `out` must outlive the writer.
  explicit CsvSampleWriter(std::ostream& out);

  /// Appends one row (no flush; the stream buffers).
  void on_sample(const control::SampleRecord& record) override;

  /// Number of data rows written so far.
  [[nodiscard]] int rows() const noexcept { return rows_; }

 private:
  std::ostream& out_;
  std::string line_;  ///< Reused row buffer.
  int rows_ = 0;
};

}  // namespace hitch::app

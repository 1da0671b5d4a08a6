#pragma once
/// \file
/// A small writer of the Prometheus text exposition format, version 0.0.4
/// (https://prometheus.io/docs/instrumenting/exposition_formats/), served with the content type
/// `text/plain; version=0.0.4; charset=utf-8`. Every family is written as
///
///   # HELP <name> <help, with `\` and newline escaped>
///   # TYPE <name> counter|gauge|histogram
///   <name>{<label>="<value, with `\`, `"` and newline escaped>",...} <number>
///
/// and a histogram as its cumulative `<name>_bucket{...,le="<bound>"}` lines up to `le="+Inf"`,
/// then `<name>_sum` and `<name>_count`. The writer only formats: the caller writes each family's
/// samples right after its family() call, and no family twice. Not thread-safe (one per render).

#include <cstdint>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>

namespace hitch::app {

enum class MetricType : std::uint8_t { kCounter, kGauge, kHistogram };

/// "counter", "gauge", "histogram".
[[nodiscard]] std::string_view to_string(MetricType type) noexcept;

/// One label of a sample; the value is escaped when written.
struct PromLabel {
  std::string_view name;
  std::string_view value;
};
using PromLabels = std::initializer_list<PromLabel>;

/// Appends a sample value as Prometheus parses it: `+Inf`, `-Inf`, `NaN`, otherwise the
/// shortest decimal that reads back to the same double, in fixed notation for magnitudes in
/// [1e-4, 1e15) and zero ("0.0005", "100", "0"), else in scientific notation ("1e-05",
/// "1.5e+20"). Also used for the `le` bounds, so that `le="0.0005"` reads as written.
void append_number(std::string& out, double value);
[[nodiscard]] std::string format_number(double value);

/// A label value escaped for the text format: `\` -> `\\`, `"` -> `\"`, newline -> `\n`.
[[nodiscard]] std::string escape_label_value(std::string_view value);
/// A HELP text escaped for the text format: `\` -> `\\`, newline -> `\n`.
[[nodiscard]] std::string escape_help(std::string_view help);

/// [a-zA-Z_:][a-zA-Z0-9_:]*.
[[nodiscard]] bool is_valid_metric_name(std::string_view name) noexcept;
/// [a-zA-Z_][a-zA-Z0-9_]* and not starting with "__" (reserved).
[[nodiscard]] bool is_valid_label_name(std::string_view name) noexcept;

class PrometheusText {
 public:
  /// Starts a family: its `# HELP` and `# TYPE` lines. `name` is the family's name (a counter's
  /// ends in `_total`; a histogram's without the `_bucket`/`_sum`/`_count` suffixes).
  void family(std::string_view name, std::string_view help, MetricType type);

  /// One sample line `name{labels} value` (no braces without labels).
  void sample(std::string_view name, PromLabels labels, double value);
  /// The same with an exact integer value (counters, sizes).
  void sample(std::string_view name, PromLabels labels, std::uint64_t value);

  /// The lines of one histogram (of the current family `name`). `upper_bounds_s` are the finite
  /// bucket bounds in increasing order; `counts` holds upper_bounds_s.size() + 1 NON-cumulative
  /// counts: counts[i] of the observations in (bound[i-1], bound[i]], the last one of those above
  /// the top bound. Writes the cumulative buckets, `le="+Inf"` (equal to `_count`), `_sum` and
  /// `_count`; `le` comes after the other labels.
  void histogram(std::string_view name, PromLabels labels, std::span<const double> upper_bounds_s,
                 std::span<const std::uint64_t> counts, double sum);

  [[nodiscard]] const std::string& text() const noexcept { return out_; }
  /// Moves the text out (the writer is empty afterwards).
  [[nodiscard]] std::string take() noexcept;
  void reserve(std::size_t bytes) { out_.reserve(bytes); }

 private:
  void begin_sample(std::string_view name, std::string_view suffix, PromLabels labels,
                    std::string_view le = {});

  std::string out_;
};

}  // namespace hitch::app

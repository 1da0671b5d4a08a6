// The fixed-width terminal tables of summary_json.hpp: Table I, Table II and the estimator.
#include <array>
#include <cstdio>
#include <initializer_list>
#include <string>
#include <string_view>

#include "summary_json.hpp"

namespace hitch::app {
namespace {

using control::ErrorStats;
using control::RunSummary;
using control::TimingStats;

constexpr double kMsPerS = 1000.0;
constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

std::string fixed(double value, int decimals) {
  std::array<char, 64> buffer{};
  std::snprintf(buffer.data(), buffer.size(), "%.*f", decimals, value);
  return buffer.data();
}

std::string pad_right(std::string_view text, std::size_t width) {
  std::string out(text);
  if (out.size() < width) out.append(width - out.size(), ' ');
  return out;
}

std::string pad_left(std::string_view text, std::size_t width) {
  std::string out;
  if (text.size() < width) out.append(width - text.size(), ' ');
  out.append(text);
  return out;
}

// Appends one line made of cells; the last cell's trailing spaces are dropped.
void append_line(std::string& out, std::initializer_list<std::string> cells) {
  std::string line;
  for (const auto& cell : cells) {
    if (!line.empty()) line += "  ";
    line += cell;
  }
  while (!line.empty() && line.back() == ' ') line.pop_back();
  out += line;
  out += '\n';
}

constexpr std::string_view kSimulated = "simulated";
constexpr std::string_view kPaper = "paper (field)";

// Table I column widths.
constexpr std::size_t kControllerW = 13;  // "decentralized"
constexpr std::size_t kSourceW = 13;      // "paper (field)"
constexpr std::size_t kNumberW = 6;       // "12.345"
constexpr std::size_t kErrorW = 16;       // "tractor straight"; holds " 0.123 /  0.456"

std::string error_cell(const ErrorStats& e) {
  return pad_left(
      pad_left(fixed(e.mean_m, 3), kNumberW) + " / " + pad_left(fixed(e.max_m, 3), kNumberW),
      kErrorW);
}

std::string paper_error_cell(double mean_m) {
  const std::size_t indent = kErrorW - (2 * kNumberW + 3);  // align with the simulated mean
  std::string cell(indent, ' ');
  cell += pad_left(fixed(mean_m, 3), kNumberW);
  return pad_right(cell, kErrorW);
}

/// The header and rule of a Table I; `second_column` names the column after the controller.
void append_table_i_header(std::string& out, const char* second_column) {
  append_line(out, {pad_right("controller", kControllerW), pad_right(second_column, kSourceW),
                    pad_right("tractor straight", kErrorW), pad_right("tractor curved", kErrorW),
                    pad_right("trailer straight", kErrorW), pad_right("trailer curved", kErrorW)});
  append_line(
      out, {std::string(kControllerW, '-'), std::string(kSourceW, '-'), std::string(kErrorW, '-'),
            std::string(kErrorW, '-'), std::string(kErrorW, '-'), std::string(kErrorW, '-')});
}

// Table II column widths.
constexpr std::size_t kAgentW = 21;  // "decentralized-trailer"
constexpr std::size_t kStatW = 6;    // "median"
constexpr std::size_t kTimeW = 11;   // "preparation"

std::string time_cell(double value_ms) { return pad_left(fixed(value_ms, 4), kTimeW); }

void append_run_notes(std::string& out, const std::vector<RunSummary>& runs) {
  for (const auto& run : runs) {
    const control::RunMetrics& m = run.metrics;
    out += "  simulated " + run.controller + ": solver " + run.solver + ", scenario " +
           run.scenario + ", seed " + std::to_string(run.seed) + ", " + std::to_string(m.samples) +
           " samples\n";
    out += "    solver failures " + std::to_string(m.solver_failures) + ", fallback commands " +
           std::to_string(m.fallback_commands) + ", bound violations " +
           std::to_string(m.bound_violations) + "\n";
  }
}

}  // namespace

std::string format_table_i(const std::vector<RunSummary>& runs, bool with_paper) {
  std::string out = with_paper
                        ? "Table I: Euclidean tracking error, m (simulated: mean / max; paper "
                          "(field): mean)\n"
                        : "Table I: Euclidean tracking error, m (simulated: mean / max)\n";
  append_table_i_header(out, "source");
  for (const auto& run : runs) {
    const control::TrackingErrors& e = run.metrics.errors;
    append_line(out, {pad_right(run.controller, kControllerW), pad_right(kSimulated, kSourceW),
                      error_cell(e.tractor_straight), error_cell(e.tractor_curved),
                      error_cell(e.trailer_straight), error_cell(e.trailer_curved)});
    const control::PaperTableIRow* paper =
        with_paper ? control::find_paper_table_i(run.controller) : nullptr;
    if (paper != nullptr) {
      append_line(
          out,
          {pad_right(run.controller, kControllerW), pad_right(kPaper, kSourceW),
           paper_error_cell(paper->tractor_straight_m), paper_error_cell(paper->tractor_curved_m),
           paper_error_cell(paper->trailer_straight_m), paper_error_cell(paper->trailer_curved_m)});
    }
  }
  if (runs.empty()) out += "  (no runs)\n";
  append_run_notes(out, runs);
  if (with_paper) out += "  paper (field): real tractor-trailer on bumpy wet grass (Table I)\n";
  return out;
}

std::string format_table_i_seeds(const std::vector<RunSummary>& runs) {
  std::string out = "Table I per seed: Euclidean tracking error, m (simulated: mean / max)\n";
  append_table_i_header(out, "seed");
  for (const auto& run : runs) {
    const control::TrackingErrors& e = run.metrics.errors;
    append_line(out, {pad_right(run.controller, kControllerW),
                      pad_right(std::to_string(run.seed), kSourceW), error_cell(e.tractor_straight),
                      error_cell(e.tractor_curved), error_cell(e.trailer_straight),
                      error_cell(e.trailer_curved)});
  }
  if (runs.empty()) out += "  (no runs)\n";
  return out;
}

std::string format_table_i_mean(const std::vector<RunSummary>& means, int seeds) {
  const std::string source = "mean of " + std::to_string(seeds);
  std::string out = "Table I: Euclidean tracking error, m, over " + std::to_string(seeds) +
                    " seeds (" + source +
                    ": the seeds' mean / max averaged; paper (field): "
                    "mean)\n";
  append_table_i_header(out, "source");
  for (const auto& run : means) {
    const control::TrackingErrors& e = run.metrics.errors;
    append_line(out, {pad_right(run.controller, kControllerW), pad_right(source, kSourceW),
                      error_cell(e.tractor_straight), error_cell(e.tractor_curved),
                      error_cell(e.trailer_straight), error_cell(e.trailer_curved)});
    const control::PaperTableIRow* paper = control::find_paper_table_i(run.controller);
    if (paper != nullptr) {
      append_line(
          out,
          {pad_right(run.controller, kControllerW), pad_right(kPaper, kSourceW),
           paper_error_cell(paper->tractor_straight_m), paper_error_cell(paper->tractor_curved_m),
           paper_error_cell(paper->trailer_straight_m), paper_error_cell(paper->trailer_curved_m)});
    }
  }
  for (const auto& run : means) {
    const control::RunMetrics& m = run.metrics;
    out += "  " + run.controller + ": " + std::to_string(m.samples) +
           " samples in all; solver failures " + std::to_string(m.solver_failures) +
           ", fallback commands " + std::to_string(m.fallback_commands) + ", bound violations " +
           std::to_string(m.bound_violations) + "\n";
  }
  out += "  paper (field): real tractor-trailer on bumpy wet grass (Table I)\n";
  return out;
}

std::string format_table_ii(const std::vector<RunSummary>& runs, bool with_paper) {
  std::string out = with_paper
                        ? "Table II: execution time per sample, ms (simulated: median / p95 / "
                          "max; paper (field): as reported)\n"
                        : "Table II: execution time per sample, ms (simulated: median / p95 / "
                          "max)\n";
  append_line(out, {pad_right("agent", kAgentW), pad_right("source", kSourceW),
                    pad_right("stat", kStatW), pad_left("preparation", kTimeW),
                    pad_left("feedback", kTimeW), pad_left("overall", kTimeW)});
  append_line(out, {std::string(kAgentW, '-'), std::string(kSourceW, '-'), std::string(kStatW, '-'),
                    std::string(kTimeW, '-'), std::string(kTimeW, '-'), std::string(kTimeW, '-')});
  bool any_agent = false;
  for (const auto& run : runs) {
    for (const auto& a : run.metrics.timing) {
      any_agent = true;
      const std::string agent = pad_right(control::to_string(a.agent), kAgentW);
      const std::string source = pad_right(kSimulated, kSourceW);
      append_line(
          out,
          {agent, source, pad_right("median", kStatW), time_cell(a.preparation.median_s * kMsPerS),
           time_cell(a.feedback.median_s * kMsPerS), time_cell(a.overall.median_s * kMsPerS)});
      append_line(
          out, {agent, source, pad_right("p95", kStatW), time_cell(a.preparation.p95_s * kMsPerS),
                time_cell(a.feedback.p95_s * kMsPerS), time_cell(a.overall.p95_s * kMsPerS)});
      append_line(
          out, {agent, source, pad_right("max", kStatW), time_cell(a.preparation.max_s * kMsPerS),
                time_cell(a.feedback.max_s * kMsPerS), time_cell(a.overall.max_s * kMsPerS)});
      const control::PaperTableIIRow* paper =
          with_paper ? control::find_paper_table_ii(a.agent) : nullptr;
      if (paper != nullptr) {
        append_line(out, {agent, pad_right(kPaper, kSourceW), pad_right("value", kStatW),
                          time_cell(paper->preparation_ms), time_cell(paper->feedback_ms),
                          time_cell(paper->overall_ms)});
      }
    }
  }
  if (!any_agent) out += "  (no agent timings)\n";
  for (const auto& run : runs) {
    const control::RunMetrics& m = run.metrics;
    if (m.samples == 0) continue;
    out += "  sample wall time, " + run.controller + " (all agents, median / p95 / max): overall " +
           fixed(m.overall_wall.median_s * kMsPerS, 4) + " / " +
           fixed(m.overall_wall.p95_s * kMsPerS, 4) + " / " +
           fixed(m.overall_wall.max_s * kMsPerS, 4) + "\n";
  }
  if (with_paper) out += "  paper (field): on the real vehicle's computer (Table II)\n";
  return out;
}

std::string format_estimator(const std::vector<RunSummary>& runs) {
  std::string out =
      "Estimator (moving horizon): times in ms (median / p95 / max), slip estimates next to\n"
      "the plant's true values, yaw and position errors of the estimate (mean / max)\n";
  bool any = false;
  for (const auto& run : runs) {
    const control::EstimatorSummary& e = run.estimator;
    if (e.solver.empty()) continue;
    any = true;
    const auto t = [](const TimingStats& s) {
      return fixed(s.median_s * kMsPerS, 4) + " / " + fixed(s.p95_s * kMsPerS, 4) + " / " +
             fixed(s.max_s * kMsPerS, 4);
    };
    const auto slip = [](std::string_view name, double fe, double me, double ft, double mt) {
      return "    " + std::string(name) + ": final " + fixed(fe, 3) + " (true " + fixed(ft, 3) +
             "), mean " + fixed(me, 3) + " (true " + fixed(mt, 3) + ")\n";
    };
    out += "  " + run.controller + ": solver " + e.solver + ", " + std::to_string(e.samples) +
           " samples, failures " + std::to_string(e.failures) + "\n";
    out += "    preparation " + t(e.preparation) + ", feedback " + t(e.feedback) + "\n";
    out += "    overall " + t(e.overall) + "\n";
    out += slip("mu", e.final_estimate.mu, e.mean_estimate.mu, e.final_truth.mu, e.mean_truth.mu);
    out += slip("kappa", e.final_estimate.kappa, e.mean_estimate.kappa, e.final_truth.kappa,
                e.mean_truth.kappa);
    out +=
        slip("eta", e.final_estimate.eta, e.mean_estimate.eta, e.final_truth.eta, e.mean_truth.eta);
    out += "    yaw error, deg: tractor " + fixed(e.tractor_yaw_rad.mean * kDegPerRad, 2) + " / " +
           fixed(e.tractor_yaw_rad.max * kDegPerRad, 2) + ", trailer " +
           fixed(e.trailer_yaw_rad.mean * kDegPerRad, 2) + " / " +
           fixed(e.trailer_yaw_rad.max * kDegPerRad, 2) + "\n";
    out += "    position error, m: tractor " + fixed(e.tractor_position_m.mean, 3) + " / " +
           fixed(e.tractor_position_m.max, 3) + ", trailer " + fixed(e.trailer_position_m.mean, 3) +
           " / " + fixed(e.trailer_position_m.max, 3) + "\n";
  }
  if (!any) out += "  (no estimator)\n";
  return out;
}

}  // namespace hitch::app

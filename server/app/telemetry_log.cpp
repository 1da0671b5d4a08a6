#include "telemetry_log.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <stdexcept>
#include <system_error>

#include "path_figures.hpp"

namespace hitch::app {

TelemetryLog::TelemetryLog(const std::string& csv_path) {
  if (csv_path.empty()) return;
  csv_.open(csv_path, std::ios::out | std::ios::trunc);
  if (!csv_) {
    throw std::system_error(errno, std::generic_category(),
                            "--telemetry-csv: cannot open '" + csv_path + "'");
  }
  csv_ << "index,scheduled_ns,lateness_ms,loop_duration_ms,gnss_to_command_ms,"
          "tractor_gnss_age_ms,trailer_gnss_age_ms,mode,state,faults,steering,"
          "x_t,y_t,psi_t,x_i,y_i,psi_i,mu,kappa,eta,cmd_tractor_rad,cmd_trailer_rad,"
          "tractor_error_m,trailer_error_m,progress_m,prep_wall_ms,feedback_wall_ms\n";
}

void TelemetryLog::on_event(const runtime::RuntimeEvent& e) {
  using runtime::EventKind;
  switch (e.kind) {
    case EventKind::kStarted:
      spdlog::info("control loop started (sample {})", e.sample_index);
      break;
    case EventKind::kModeChanged:
      spdlog::info("mode {} -> {}", runtime::to_string(e.from_mode), runtime::to_string(e.to_mode));
      break;
    case EventKind::kStateChanged:
      if (e.to_state == runtime::SupervisorState::kSafeState) {
        spdlog::warn("SAFE STATE: steering held, guidance not active (faults: {}{})",
                     runtime::fault::names(e.faults),
                     (e.faults & runtime::fault::kOffPath) != 0
                         ? "; " + describe_off_path(e.figures)
                         : std::string());
      } else {
        spdlog::info("supervisor {} -> {}", runtime::to_string(e.from_state),
                     runtime::to_string(e.to_state));
      }
      break;
    case EventKind::kFaultRaised:
      spdlog::warn("fault raised: {}", runtime::fault::names(e.faults));
      break;
    case EventKind::kFaultCleared:
      spdlog::info("fault cleared: {}", runtime::fault::names(e.faults));
      break;
    case EventKind::kRequestRefused:
      if (e.refusal == runtime::Refusal::kNotOnPath) {
        spdlog::warn("request refused: not_on_path: {}", describe_acquisition(e.figures));
      } else if (e.refusal == runtime::Refusal::kPathComplete) {
        spdlog::warn("request refused: path_complete: {}", describe_path_end(e.figures));
      } else {
        spdlog::warn("request refused: {} (faults: {})", runtime::to_string(e.refusal),
                     runtime::fault::names(e.faults));
      }
      break;
    case EventKind::kPathChanged: spdlog::info("path changed (sample {})", e.sample_index); break;
    case EventKind::kWatchdogTripped: spdlog::error("watchdog tripped"); break;
    case EventKind::kStopped:
      spdlog::info("control loop stopped after {} samples", e.sample_index);
      break;
    case EventKind::kPathComplete:
      spdlog::info("path complete: {}; guidance hands the steering back",
                   describe_path_end(e.figures));
      break;
    case EventKind::kEstimatorRestarted:
      spdlog::warn(
          "estimator restarted: a GNSS fix was {:.1f} m from the estimate while not steering "
          "(the vehicle was moved?); guidance may engage after the warm-up",
          e.distance_m);
      break;
  }
}

void TelemetryLog::on_sample(const runtime::SampleTelemetry& t) {
  lateness_.add(t.lateness_s);
  window_lateness_.add(t.lateness_s);
  if (t.gnss_to_command_s >= 0.0) {
    latency_.add(t.gnss_to_command_s);
    window_latency_.add(t.gnss_to_command_s);
  }
  last_ = t;
  if (!csv_.is_open()) return;
  csv_ << t.index << ',' << t.scheduled_ns << ',' << t.lateness_s * 1e3 << ','
       << t.loop_duration_s * 1e3 << ',' << t.gnss_to_command_s * 1e3 << ','
       << std::min(t.tractor_gnss_age_s, 1e6) * 1e3 << ','
       << std::min(t.trailer_gnss_age_s, 1e6) * 1e3 << ',' << runtime::to_string(t.mode) << ','
       << runtime::to_string(t.state) << ',' << t.faults << ',' << (t.steering ? 1 : 0);
  for (int i = 0; i < 6; ++i) csv_ << ',' << t.estimate(i);
  csv_ << ',' << t.slip.mu << ',' << t.slip.kappa << ',' << t.slip.eta << ','
       << t.command.tractor_rad << ',' << t.command.trailer_rad << ',' << t.tractor_error_m << ','
       << t.trailer_error_m << ',' << t.progress_m << ',' << t.preparation_wall_s * 1e3 << ','
       << t.feedback_wall_s * 1e3 << '\n';
}

void TelemetryLog::on_tick(const runtime::RuntimeCounters& c) {
  if (++ticks_ % 10 != 0) return;  // one status line per 10 s
  spdlog::info(
      "sample {}: {} {}, errors {:.3f}/{:.3f} m (estimated), progress {:.1f} m, lateness "
      "p50/p99 {:.3f}/{:.3f} ms, GNSS->command p50/p99 {:.3f}/{:.3f} ms, dropped {}",
      last_.index, runtime::to_string(last_.mode), runtime::to_string(last_.state),
      last_.tractor_error_m, last_.trailer_error_m, last_.progress_m,
      window_lateness_.quantile(0.5) * 1e3, window_lateness_.quantile(0.99) * 1e3,
      window_latency_.quantile(0.5) * 1e3, window_latency_.quantile(0.99) * 1e3,
      c.telemetry_dropped);
  window_lateness_.clear();
  window_latency_.clear();
}

void TelemetryLog::finish(const runtime::RuntimeCounters& c) {
  spdlog::info(
      "loop statistics: {} samples, lateness p50 {:.3f} ms p99 {:.3f} ms max {:.3f} ms; "
      "GNSS frame -> steering frame p50 {:.3f} ms p99 {:.3f} ms ({} fixes); overruns {}, "
      "telemetry dropped {}, watchdog trips {}, send failures {}",
      c.samples, lateness_.quantile(0.5) * 1e3, lateness_.quantile(0.99) * 1e3,
      lateness_.max_s() * 1e3, latency_.quantile(0.5) * 1e3, latency_.quantile(0.99) * 1e3,
      latency_.count(), c.overruns, c.telemetry_dropped, c.watchdog_trips, c.send_failures);
  if (csv_.is_open()) {
    csv_.flush();
    if (!csv_) throw std::runtime_error("--telemetry-csv: write failed");
  }
}

}  // namespace hitch::app

#include "hitch/runtime/options.hpp"

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hitch::runtime {

namespace {
constexpr std::array<Mode, 4> kModes{Mode::kOff, Mode::kCentralized, Mode::kDecentralized,
                                     Mode::kDistributed};

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}
bool finite_in(double v, double lo, double hi) { return std::isfinite(v) && v > lo && v <= hi; }
}  // namespace

std::string_view to_string(Mode mode) noexcept {
  switch (mode) {
    case Mode::kOff: return "off";
    case Mode::kCentralized: return "centralized";
    case Mode::kDecentralized: return "decentralized";
    case Mode::kDistributed: return "distributed";
  }
  return "unknown";
}

std::optional<Mode> parse_mode(std::string_view name) noexcept {
  for (Mode m : kModes) {
    if (name == to_string(m)) return m;
  }
  return std::nullopt;
}

std::optional<control::ControllerStructure> structure_of(Mode mode) noexcept {
  switch (mode) {
    case Mode::kCentralized: return control::ControllerStructure::kCentralized;
    case Mode::kDecentralized: return control::ControllerStructure::kDecentralized;
    case Mode::kDistributed: return control::ControllerStructure::kDistributed;
    case Mode::kOff: break;
  }
  return std::nullopt;
}

Mode mode_of(control::ControllerStructure structure) noexcept {
  switch (structure) {
    case control::ControllerStructure::kCentralized: return Mode::kCentralized;
    case control::ControllerStructure::kDecentralized: return Mode::kDecentralized;
    case control::ControllerStructure::kDistributed: return Mode::kDistributed;
  }
  return Mode::kOff;
}

std::string_view to_string(TractorAngleSource source) noexcept {
  return source == TractorAngleSource::kAngleSensor ? "angle-sensor" : "machine-info";
}

std::optional<TractorAngleSource> parse_tractor_angle_source(std::string_view name) noexcept {
  if (name == "machine-info") return TractorAngleSource::kMachineInfo;
  if (name == "angle-sensor") return TractorAngleSource::kAngleSensor;
  return std::nullopt;
}

void LoopOptions::validate() const {
  require(finite_in(period_s, 0.01, 1.0), "loop.period_s must be in (0.01, 1] s");
  require(std::isfinite(gnss_phase_s) && gnss_phase_s >= 0.0 && gnss_phase_s < period_s,
          "loop.gnss_phase_s must be in [0, loop.period_s)");
  require(std::isfinite(phase_step_s) && phase_step_s >= 0.0 && phase_step_s <= period_s / 10.0,
          "loop.phase_step_s must be in [0, loop.period_s / 10]");
  require(estimator_warmup_samples >= 1 && estimator_warmup_samples <= 1000,
          "loop.estimator_warmup_samples must be in [1, 1000]");
  require(std::isfinite(estimator_restart_distance_m) && estimator_restart_distance_m > 0.5 &&
              estimator_restart_distance_m <= 1000.0,
          "loop.estimator_restart_distance_m must be finite and in (0.5, 1000]");
  require(telemetry_capacity >= 16 && telemetry_capacity <= (1u << 20),
          "loop.telemetry_capacity must be in [16, 1048576]");
  require(realtime_priority >= 0 && realtime_priority <= 98,
          "loop.realtime_priority must be in [0, 98] (0: normal scheduling)");
  require(event_capacity >= 16 && event_capacity <= (1u << 20),
          "loop.event_capacity must be in [16, 1048576]");
}

void SupervisorOptions::validate() const {
  require(finite_in(max_gnss_age_s, 0.0, 10.0), "supervisor.max_gnss_age_s must be in (0, 10] s");
  require(finite_in(max_feedback_age_s, 0.0, 10.0),
          "supervisor.max_feedback_age_s must be in (0, 10] s");
  require(max_fallback_samples >= 0 && max_fallback_samples <= 100,
          "supervisor.max_fallback_samples must be in [0, 100]");
  require(finite_in(watchdog_timeout_s, 0.0, 10.0),
          "supervisor.watchdog_timeout_s must be in (0, 10] s");
  require(max_e2e_errors >= 0 && max_e2e_errors <= 10000,
          "supervisor.max_e2e_errors must be in [0, 10000]");
  require(finite_in(e2e_window_s, 0.0, 60.0), "supervisor.e2e_window_s must be in (0, 60] s");
  require(finite_in(max_cross_track_m, 0.0, 100.0),
          "supervisor.max_cross_track_m must be in (0, 100] m");
  require(finite_in(max_heading_error_rad, 0.0, control::kPi),
          "supervisor.max_heading_error_deg must be in (0, 180] deg");
  require(
      std::isfinite(off_path_confirm_s) && off_path_confirm_s >= 0.0 && off_path_confirm_s <= 10.0,
      "supervisor.off_path_confirm_s must be in [0, 10] s");
}

void RuntimeOptions::validate() const {
  loop.validate();
  supervisor.validate();
  control::ControllerOptions c = controller;
  c.horizon.dt_s = loop.period_s;
  c.validate();
  control::MheOptions e = estimator;
  e.sample_time_s = loop.period_s;
  e.validate();
  require(parse_mode(to_string(initial_mode)).has_value(), "guidance.initial_mode is unknown");
  require(finite_in(speed_mps, 0.0, 10.0), "guidance.speed_mps must be in (0, 10] m/s");
  require(std::isfinite(acquisition_max_cross_track_m) && acquisition_max_cross_track_m > 0.0 &&
              acquisition_max_cross_track_m < supervisor.max_cross_track_m,
          "guidance.acquisition_max_cross_track_m must be in (0, supervisor.max_cross_track_m) m "
          "(an engagement at the window's edge must not be off the path already)");
  require(std::isfinite(acquisition_max_heading_rad) && acquisition_max_heading_rad > 0.0 &&
              acquisition_max_heading_rad < supervisor.max_heading_error_rad,
          "guidance.acquisition_max_heading_deg must be in (0, supervisor.max_heading_error_deg) "
          "deg (an engagement at the window's edge must not be off the path already)");
  require(std::isfinite(path_end_tolerance_m) && path_end_tolerance_m >= 0.0 &&
              path_end_tolerance_m <= 10.0,
          "guidance.path_end_tolerance_m must be in [0, 10] m");
  require(supervisor.watchdog_timeout_s > loop.period_s,
          "supervisor.watchdog_timeout_s must exceed loop.period_s");
  require(std::isfinite(field_origin.latitude_deg) && std::abs(field_origin.latitude_deg) < 89.9 &&
              std::isfinite(field_origin.longitude_deg) &&
              std::abs(field_origin.longitude_deg) <= 180.0 && std::isfinite(field_origin.height_m),
          "vehicle.field_origin must be a finite WGS84 point with |latitude| < 89.9 deg");
  const std::array<std::uint8_t, 6> a{addresses.controller,       addresses.tractor_steering,
                                      addresses.trailer_steering, addresses.steering_angle_sensor,
                                      addresses.tractor_gnss,     addresses.trailer_gnss};
  for (std::size_t i = 0; i < a.size(); ++i) {
    require(a[i] <= 253, "vehicle.addresses: J1939 source addresses are 0..253");
    for (std::size_t j = i + 1; j < a.size(); ++j) {
      require(a[i] != a[j], "vehicle.addresses must be distinct");
    }
  }
}

}  // namespace hitch::runtime

#pragma once
/// \file
/// Configuration of the virtual vehicle (virtual_vehicle.hpp): which plant it simulates, where it
/// starts, its bus addresses, and the rates and timeouts of its CAN node.

#include <cstdint>
#include <memory>

#include "hitch/control/path/path.hpp"
#include "hitch/control/sim/scenario.hpp"
#include "hitch/vio/codec.hpp"
#include "hitch/vio/geodesy.hpp"

namespace hitch::vehicle {

/// Everything that defines one virtual vehicle. Times in s, speeds in m/s. The defaults: GNSS at
/// 10 Hz, machine info and steering feedback at 10 Hz.
struct VirtualVehicleOptions {
  /// The simulated plant: kinematics, actuators, slip, bumps, sensor noise. Its speed_mps is the
  /// speed the operator drives at while the controller is alive.
  control::ScenarioOptions scenario = control::scenario_by_name("wet-grass");
  std::uint64_t seed = 1;  ///< Seed of every random process of the plant.
  /// The path the TRUE tracking errors and progress are measured against, in the field's east/north
  /// frame, m. Null: the default figure-8. The vehicle does not steer itself along it; it only
  /// starts on it and measures.
  std::shared_ptr<const control::Path> path;
  /// The tractor starts at this arc length of the path, m, aligned with the path's tangent, the
  /// trailer straight behind it. Finite.
  double start_s_m = 5.0;
  /// Origin of the east/north frame; the GNSS positions are sent in WGS84 about it. It must be
  /// the one the controller uses (both default to vio::kDefaultFieldOrigin).
  vio::GeodeticPoint field_origin = vio::kDefaultFieldOrigin;
  /// Source addresses: the vehicle sends as tractor_steering (machine info), trailer_steering
  /// (feedback), steering_angle_sensor, tractor_gnss and trailer_gnss, and accepts commands only
  /// from `controller`.
  vio::BusAddresses addresses;
  double tick_s = 0.01;                ///< Plant integration step, s; in (0, 1].
  double gnss_period_s = 0.1;          ///< Both Position Rapid Update frames, s; >= tick_s.
  double machine_info_period_s = 0.1;  ///< Guidance Machine Info, s; >= tick_s.
  /// Trailer steering feedback and (if enabled) the tractor steering-angle sensor frame, s;
  /// >= tick_s.
  double feedback_period_s = 0.1;
  /// Also send TractorSteeringAngle (0xFF52) from addresses.steering_angle_sensor, for
  /// controllers that read the front-wheel angle from the add-on sensor.
  bool publish_tractor_angle_sensor = true;
  /// The controller counts as alive while its latest valid frame (guidance command, trailer
  /// command or heartbeat) is at most this old, s; > 0.
  double command_timeout_s = 0.5;
  /// Deceleration to standstill once the controller is silent, and acceleration back to the
  /// scenario speed when it returns, m/s^2; > 0.
  double stop_deceleration_mps2 = 1.0;

  /// Throws std::invalid_argument naming the first bad field, e.g. "vehicle.tick_s must be
  /// finite and in (0, 1]" or "scenario.gnss_sigma_m must be finite and >= 0"
  /// (control::ScenarioOptions::validate). The addresses must be unicast (0..253), the
  /// controller's must differ from the vehicle's, and the two GNSS receivers must differ.
  void validate() const;
};

}  // namespace hitch::vehicle

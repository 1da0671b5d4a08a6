#include "hitch/vehicle/virtual_vehicle_options.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace hitch::vehicle {
namespace {

[[noreturn]] void fail(const std::string& field, const std::string& requirement) {
  throw std::invalid_argument("vehicle." + field + " must be " + requirement);
}

void require_period(double value_s, const char* field, double tick_s) {
  if (!std::isfinite(value_s) || value_s < tick_s) fail(field, "finite and >= tick_s");
}

void require_unicast(std::uint8_t address, const char* field) {
  if (address > 0xFD) fail(std::string("addresses.") + field, "a unicast address 0..253");
}

}  // namespace

void VirtualVehicleOptions::validate() const {
  scenario.validate();
  if (!std::isfinite(start_s_m)) fail("start_s_m", "finite");
  try {
    const vio::FieldFrame frame(field_origin);  // checks the origin's ranges
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("vehicle.field_origin: ") + e.what());
  }

  const vio::BusAddresses& a = addresses;
  require_unicast(a.controller, "controller");
  require_unicast(a.tractor_steering, "tractor_steering");
  require_unicast(a.trailer_steering, "trailer_steering");
  require_unicast(a.steering_angle_sensor, "steering_angle_sensor");
  require_unicast(a.tractor_gnss, "tractor_gnss");
  require_unicast(a.trailer_gnss, "trailer_gnss");
  for (const std::uint8_t own : {a.tractor_steering, a.trailer_steering, a.steering_angle_sensor,
                                 a.tractor_gnss, a.trailer_gnss}) {
    if (own == a.controller) fail("addresses.controller", "different from the vehicle's addresses");
  }
  if (a.tractor_gnss == a.trailer_gnss) {
    fail("addresses.trailer_gnss", "different from addresses.tractor_gnss");
  }

  if (!std::isfinite(tick_s) || tick_s <= 0.0 || tick_s > 1.0)
    fail("tick_s", "finite and in (0, 1]");
  require_period(gnss_period_s, "gnss_period_s", tick_s);
  require_period(machine_info_period_s, "machine_info_period_s", tick_s);
  require_period(feedback_period_s, "feedback_period_s", tick_s);
  if (!std::isfinite(command_timeout_s) || command_timeout_s <= 0.0) {
    fail("command_timeout_s", "finite and > 0");
  }
  if (!std::isfinite(stop_deceleration_mps2) || stop_deceleration_mps2 <= 0.0) {
    fail("stop_deceleration_mps2", "finite and > 0");
  }
}

}  // namespace hitch::vehicle

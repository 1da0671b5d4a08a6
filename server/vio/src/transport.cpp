#include "hitch/vio/transport.hpp"

namespace hitch::vio {

std::string_view to_string(IoStatus status) noexcept {
  switch (status) {
    case IoStatus::kOk: return "ok";
    case IoStatus::kTimeout: return "timeout";
    case IoStatus::kBufferFull: return "buffer full";
    case IoStatus::kPeerClosed: return "peer closed";
    case IoStatus::kNotConnected: return "not connected";
    case IoStatus::kMalformed: return "malformed";
    case IoStatus::kErrorFrame: return "error frame";
    case IoStatus::kBusOff: return "bus-off";
    case IoStatus::kError: return "error";
  }
  return "unknown";
}

std::string_view to_string(BusState state) noexcept {
  switch (state) {
    case BusState::kErrorActive: return "error-active";
    case BusState::kErrorWarning: return "error-warning";
    case BusState::kErrorPassive: return "error-passive";
    case BusState::kBusOff: return "bus-off";
    case BusState::kDown: return "down";
  }
  return "unknown";
}

}  // namespace hitch::vio

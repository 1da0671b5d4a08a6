#pragma once
// Hand-off of an upgrade request from an HTTP session to a WebSocket session of a StreamHub.

#include <chrono>
#include <cstddef>
#include <memory>

#include "beast.hpp"
#include "hitch/http/message.hpp"
#include "server_state.hpp"
#include "stream_client.hpp"

namespace hitch::http::detail {

struct StreamLimits {
  std::size_t max_message_bytes = 4096;   ///< Bigger client messages close with 1009.
  std::chrono::seconds idle_timeout{30};  ///< Ping after half of it; closed after all of it.
};

/// Takes over the connection (its strand, its admission ticket): completes the handshake, then
/// registers a client with the hub and streams its queue until either side closes.
void start_stream_session(std::shared_ptr<HubImpl> hub, beast::tcp_stream stream,
                          BeastRequest upgrade, Request request, StreamLimits limits,
                          std::shared_ptr<ConnectionGuard> guard);

}  // namespace hitch::http::detail

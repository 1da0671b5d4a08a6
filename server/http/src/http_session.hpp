#pragma once
// One accepted HTTP connection: reads requests within the limits, applies the Host and Origin
// policies, serves static files, calls the handler, and hands WebSocket upgrades to the hub.

#include <memory>

#include "asio.hpp"
#include "server_state.hpp"

namespace hitch::http::detail {

/// Serves the connection on its socket's executor (a strand) until it closes.
void start_http_session(tcp::socket socket, std::shared_ptr<ServerState> state,
                        std::shared_ptr<ConnectionGuard> guard);

/// Answers 503 too_many_connections and closes (the connection is over max_connections).
void refuse_connection(tcp::socket socket, const std::shared_ptr<ServerState>& state);

}  // namespace hitch::http::detail

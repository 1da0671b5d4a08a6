#pragma once
// The Boost.Beast headers of the server, for its two Beast translation units only
// (http_session.cpp, ws_session.cpp): each takes 15-25 s to compile.

// clang-format off
#include "asio.hpp"  // first: it includes <utility> before Asio
// clang-format on

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

namespace hitch::http::detail {
namespace beast = boost::beast;
namespace bhttp = boost::beast::http;
namespace websocket = boost::beast::websocket;
using BeastRequest = bhttp::request<bhttp::string_body>;
}  // namespace hitch::http::detail

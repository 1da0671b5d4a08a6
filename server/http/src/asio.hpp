#pragma once
// The Asio headers of the server (no Beast), for http_server.cpp and the Beast sessions.

// clang-format off
#include <utility>  // first: Boost 1.74's Asio uses std::exchange without including it (C++20)
// clang-format on

#include <boost/asio/dispatch.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>

namespace hitch::http::detail {
namespace asio = boost::asio;
using tcp = boost::asio::ip::tcp;
using error_code = boost::system::error_code;

/// IPv4-mapped IPv6 addresses (::ffff:10.0.0.2) as plain IPv4, others unchanged.
inline asio::ip::address plain_address(const asio::ip::address& address) {
  if (address.is_v6() && address.to_v6().is_v4_mapped()) {
    return asio::ip::make_address_v4(asio::ip::v4_mapped, address.to_v6());
  }
  return address;
}
}  // namespace hitch::http::detail

#include "hitch/http/server_options.hpp"

#include <arpa/inet.h>

#include <array>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "policy.hpp"

namespace hitch::http {

namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("http server: " + message);
}

bool ip_literal(const std::string& address) {
  std::array<unsigned char, 16> buffer{};
  return inet_pton(AF_INET, address.c_str(), buffer.data()) == 1 ||
         inet_pton(AF_INET6, address.c_str(), buffer.data()) == 1;
}

}  // namespace

void ServerOptions::validate() const {
  require(ip_literal(address),
          "address must be an IPv4 or IPv6 literal (127.0.0.1, ::1, "
          "0.0.0.0), got '" +
              address + "'");
  require(threads >= 1 && threads <= 64, "threads must be in [1, 64]");
  require(max_header_bytes >= 1024 && max_header_bytes <= (1u << 20),
          "max_header_bytes must be in [1024, 1048576]");
  require(max_body_bytes <= (std::size_t{1} << 30), "max_body_bytes must be at most 1 GiB");
  require(read_timeout.count() >= 1 && read_timeout.count() <= 3600,
          "read_timeout must be in [1 s, 3600 s]");
  require(idle_timeout.count() >= 1 && idle_timeout.count() <= 86400,
          "idle_timeout must be in [1 s, 86400 s]");
  require(max_connections >= 1 && max_connections <= 100000,
          "max_connections must be in [1, 100000]");
  require(max_ws_message_bytes >= 16 && max_ws_message_bytes <= (std::size_t{16} << 20),
          "max_ws_message_bytes must be in [16, 16 MiB]");
  for (const std::string& origin : allowed_origins) {
    require(detail::valid_origin(origin),
            "allowed_origins entries look like http://host[:port], got '" + origin + "'");
  }
  for (const std::string& host : allowed_hosts) {
    require(host == "*" || detail::parse_authority(host).has_value(),
            "allowed_hosts entries look like host[:port] or *, got '" + host + "'");
  }
  if (!static_dir.empty()) {
    std::error_code ec;
    require(std::filesystem::is_directory(static_dir, ec),
            "static_dir '" + static_dir + "' is not a directory");
  }
  require(ws_path.size() >= 2 && ws_path.front() == '/' &&
              ws_path.find_first_of("?#%") == std::string::npos,
          "ws_path must be an absolute path without query, got '" + ws_path + "'");
}

}  // namespace hitch::http

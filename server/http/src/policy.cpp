#include "policy.hpp"

#include <array>
#include <cctype>
#include <cstddef>

#include "text.hpp"

namespace hitch::http::detail {

namespace {

bool name_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '.' || c == '-' || c == '_';
}
bool ipv6_char(char c) {
  return std::isxdigit(static_cast<unsigned char>(c)) != 0 || c == ':' || c == '.';
}

std::optional<unsigned> parse_port(std::string_view digits) {
  if (digits.empty() || digits.size() > 5) return std::nullopt;
  unsigned value = 0;
  for (char c : digits) {
    if (c < '0' || c > '9') return std::nullopt;
    value = value * 10 + static_cast<unsigned>(c - '0');
  }
  if (value == 0 || value > 65535) return std::nullopt;
  return value;
}

std::string_view strip_slash(std::string_view text) {
  if (!text.empty() && text.back() == '/') text.remove_suffix(1);
  return text;
}

struct Origin {
  unsigned default_port = 80;
  Authority authority;
};

std::optional<Origin> parse_origin(std::string_view origin) {
  const std::size_t sep = origin.find("://");
  if (sep == std::string_view::npos) return std::nullopt;
  const std::string_view scheme = origin.substr(0, sep);
  Origin result;
  if (iequals(scheme, "https")) {
    result.default_port = 443;
  } else if (!iequals(scheme, "http")) {
    return std::nullopt;
  }
  auto authority = parse_authority(strip_slash(origin.substr(sep + 3)));
  if (!authority) return std::nullopt;
  result.authority = std::move(*authority);
  return result;
}

bool unspecified(std::string_view address) {
  return address.empty() || address == "0.0.0.0" || address == "::";
}

}  // namespace

std::optional<Authority> parse_authority(std::string_view text) {
  Authority result;
  std::string_view host;
  std::string_view rest;
  if (!text.empty() && text.front() == '[') {
    const std::size_t close = text.find(']');
    if (close == std::string_view::npos) return std::nullopt;
    host = text.substr(1, close - 1);
    rest = text.substr(close + 1);
    for (char c : host) {
      if (!ipv6_char(c)) return std::nullopt;
    }
  } else {
    const std::size_t colon = text.find(':');
    host = text.substr(0, colon);
    rest = colon == std::string_view::npos ? std::string_view{} : text.substr(colon);
    for (char c : host) {
      if (!name_char(c)) return std::nullopt;
    }
  }
  if (host.empty()) return std::nullopt;
  if (!rest.empty()) {
    if (rest.front() != ':') return std::nullopt;
    result.port = parse_port(rest.substr(1));
    if (!result.port) return std::nullopt;
  }
  result.host = to_lower(host);
  return result;
}

bool host_allowed(std::string_view host_header, const HostPolicy& policy,
                  std::string_view local_address) {
  const auto host = parse_authority(host_header);
  if (!host) return false;
  const unsigned port = host->port.value_or(80);
  if (!policy.allowed_hosts.empty()) {
    for (const std::string& entry : policy.allowed_hosts) {
      if (entry == "*") return true;
      const auto allowed = parse_authority(entry);
      if (allowed && allowed->host == host->host && (!allowed->port || *allowed->port == port)) {
        return true;
      }
    }
    return false;
  }
  if (port != policy.port) return false;
  const std::array<std::string_view, 3> names{"localhost", "127.0.0.1", "::1"};
  for (std::string_view name : names) {
    if (host->host == name) return true;
  }
  if (!unspecified(policy.bound_address) && host->host == to_lower(policy.bound_address)) {
    return true;
  }
  return !unspecified(local_address) && host->host == to_lower(local_address);
}

bool origin_allowed(std::string_view origin, std::string_view host_header,
                    const std::vector<std::string>& allowed_origins) {
  for (const std::string& entry : allowed_origins) {
    if (iequals(strip_slash(origin), strip_slash(entry))) return true;
  }
  const auto parsed = parse_origin(origin);
  const auto host = parse_authority(host_header);
  if (!parsed || !host) return false;
  const unsigned port = parsed->default_port;
  return parsed->authority.host == host->host &&
         parsed->authority.port.value_or(port) == host->port.value_or(port);
}

bool valid_origin(std::string_view origin) { return parse_origin(origin).has_value(); }

}  // namespace hitch::http::detail

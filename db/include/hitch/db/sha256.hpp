#pragma once
/// \file
/// SHA-256 (FIPS 180-4) through OpenSSL's libcrypto, for the content hash of trajectories.

#include <string>
#include <string_view>

namespace hitch::db {

/// The SHA-256 digest of `data` as 64 lower-case hex digits.
[[nodiscard]] std::string sha256_hex(std::string_view data);

}  // namespace hitch::db

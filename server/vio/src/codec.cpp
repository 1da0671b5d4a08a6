#include "hitch/vio/codec.hpp"

namespace hitch::vio {

std::string_view to_string(CodecError error) noexcept {
  switch (error) {
    case CodecError::kNone: return "none";
    case CodecError::kNotFinite: return "not finite";
    case CodecError::kOutOfRange: return "out of range";
    case CodecError::kInvalidEnum: return "invalid enumerator";
    case CodecError::kInvalidAddress: return "invalid identifier";
    case CodecError::kNotExtended: return "not an extended frame";
    case CodecError::kRemoteFrame: return "remote frame";
    case CodecError::kWrongPgn: return "wrong PGN";
    case CodecError::kWrongLength: return "wrong length";
    case CodecError::kNotAvailable: return "not available";
    case CodecError::kChecksumMismatch: return "checksum mismatch";
  }
  return "unknown";
}

}  // namespace hitch::vio

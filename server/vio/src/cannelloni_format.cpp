#include "hitch/vio/cannelloni_format.hpp"

#include <cstring>

#include "hitch/vio/linux_can_frame.hpp"
#include "hitch/vio/transport.hpp"

namespace hitch::vio {

std::size_t encode_cannelloni(std::span<const CanFrame> frames, std::uint8_t seq_no,
                              std::span<std::uint8_t> out) noexcept {
  if (out.size() < kCannelloniHeaderSize || frames.size() > 0xFFFF) return 0;
  std::size_t pos = kCannelloniHeaderSize;
  for (const CanFrame& f : frames) {
    if (!detail::is_valid_frame(f)) return 0;
    const std::size_t payload = f.remote ? 0 : f.dlc;
    if (pos + kCannelloniFrameBaseSize + payload > out.size()) return 0;
    std::uint32_t can_id = f.extended ? (f.id | kCanEffFlag) : f.id;
    if (f.remote) can_id |= kCanRtrFlag;
    out[pos + 0] = static_cast<std::uint8_t>(can_id >> 24);
    out[pos + 1] = static_cast<std::uint8_t>(can_id >> 16);
    out[pos + 2] = static_cast<std::uint8_t>(can_id >> 8);
    out[pos + 3] = static_cast<std::uint8_t>(can_id);
    out[pos + 4] = f.dlc;
    std::memcpy(out.data() + pos + kCannelloniFrameBaseSize, f.data.data(), payload);
    pos += kCannelloniFrameBaseSize + payload;
  }
  out[0] = kCannelloniVersion;
  out[1] = kCannelloniOpData;
  out[2] = seq_no;
  out[3] = static_cast<std::uint8_t>(frames.size() >> 8);
  out[4] = static_cast<std::uint8_t>(frames.size());
  return pos;
}

std::string_view to_string(CannelloniStatus status) noexcept {
  switch (status) {
    case CannelloniStatus::kOk: return "ok";
    case CannelloniStatus::kErrorFrame: return "error frame";
    case CannelloniStatus::kSkippedCanFd: return "CAN FD frame skipped";
    case CannelloniStatus::kTooShort: return "cannelloni: datagram shorter than the 5-byte header";
    case CannelloniStatus::kBadVersion: return "cannelloni: version is not 2";
    case CannelloniStatus::kBadOpCode: return "cannelloni: op code is not DATA";
    case CannelloniStatus::kTruncated: return "cannelloni: datagram ends inside a frame";
    case CannelloniStatus::kBadLength: return "cannelloni: frame length out of range";
  }
  return "cannelloni: unknown status";
}

CannelloniStatus CannelloniReader::open(std::span<const std::uint8_t> datagram) noexcept {
  remaining_ = 0;
  count_ = 0;
  if (datagram.size() < kCannelloniHeaderSize) return CannelloniStatus::kTooShort;
  if (datagram[0] != kCannelloniVersion) return CannelloniStatus::kBadVersion;
  if (datagram[1] != kCannelloniOpData) return CannelloniStatus::kBadOpCode;
  data_ = datagram;
  seq_no_ = datagram[2];
  count_ = static_cast<std::uint16_t>((datagram[3] << 8) | datagram[4]);
  remaining_ = count_;
  pos_ = kCannelloniHeaderSize;
  return CannelloniStatus::kOk;
}

CannelloniStatus CannelloniReader::next(CanFrame& out, std::uint32_t& error_class) noexcept {
  if (remaining_ == 0) return CannelloniStatus::kTruncated;
  if (pos_ + kCannelloniFrameBaseSize > data_.size()) {
    remaining_ = 0;
    return CannelloniStatus::kTruncated;
  }
  const std::uint8_t* p = data_.data() + pos_;
  const std::uint32_t can_id = (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) |
                               (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
  const std::uint8_t len_byte = p[4];
  std::size_t pos = pos_ + kCannelloniFrameBaseSize;
  const bool fd = (len_byte & kCannelloniFdFlag) != 0;
  const std::size_t len = len_byte & static_cast<std::uint8_t>(~kCannelloniFdFlag);
  if (fd) ++pos;  // the CAN FD flags byte
  if (len > (fd ? 64u : static_cast<std::size_t>(kCanMaxDlc))) {
    remaining_ = 0;
    return CannelloniStatus::kBadLength;
  }
  const bool remote = (can_id & kCanRtrFlag) != 0;
  const std::size_t payload = remote ? 0 : len;
  if (pos + payload > data_.size()) {
    remaining_ = 0;
    return CannelloniStatus::kTruncated;
  }
  pos_ = pos + payload;
  --remaining_;
  if (fd) return CannelloniStatus::kSkippedCanFd;
  out.data.fill(0);
  std::memcpy(out.data.data(), data_.data() + pos, payload);
  if ((can_id & kCanErrFlag) != 0) {
    error_class = can_id & kCanErrMask;
    return CannelloniStatus::kErrorFrame;
  }
  out.extended = (can_id & kCanEffFlag) != 0;
  out.remote = remote;
  out.id = can_id & (out.extended ? kCanEffMask : kCanSffMask);
  out.dlc = static_cast<std::uint8_t>(len);
  return CannelloniStatus::kOk;
}

}  // namespace hitch::vio

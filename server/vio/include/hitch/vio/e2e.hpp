#pragma once
/// \file
/// End-to-end protection of hitch's proprietary frames: a 4-bit rolling counter and a CRC-8.
///
/// CRC-8/SAE-J1850 (polynomial 0x1D, initial value 0xFF, no reflection, final XOR 0xFF; check
/// value 0x4B for "123456789", as in the CRC catalogue of reveng and AUTOSAR E2E Profile 1). It
/// covers the 29-bit identifier (4 bytes, little-endian, so that a frame from another sender or
/// with another PGN fails) and data bytes 0..6 (which include the counter); it sits in byte 7.
/// The counter is byte 6, bits 0-3; it increases by one per frame of the same PGN and sender and
/// wraps from 15 to 0.

#include <array>
#include <cstddef>
#include <cstdint>

#include "hitch/vio/can_frame.hpp"

namespace hitch::vio {

/// CRC-8/SAE-J1850 of `size` bytes, continuing from `crc` (pass kCrc8Init for a new CRC; the
/// final XOR is applied by crc8_sae_j1850_finish).
inline constexpr std::uint8_t kCrc8Init = 0xFF;
[[nodiscard]] constexpr std::uint8_t crc8_sae_j1850_update(std::uint8_t crc,
                                                           const std::uint8_t* bytes,
                                                           std::size_t size) noexcept {
  for (std::size_t i = 0; i < size; ++i) {
    crc = static_cast<std::uint8_t>(crc ^ bytes[i]);
    for (int bit = 0; bit < 8; ++bit) {
      crc = static_cast<std::uint8_t>((crc & 0x80u) != 0 ? (crc << 1) ^ 0x1Du : (crc << 1));
    }
  }
  return crc;
}
[[nodiscard]] constexpr std::uint8_t crc8_sae_j1850_finish(std::uint8_t crc) noexcept {
  return static_cast<std::uint8_t>(crc ^ 0xFFu);
}

/// The CRC a protected frame must carry in byte 7: over the id (little-endian) and bytes 0..6.
[[nodiscard]] constexpr std::uint8_t e2e_crc(std::uint32_t can_id,
                                             const std::array<std::uint8_t, 8>& data) noexcept {
  const std::array<std::uint8_t, 4> id_bytes{static_cast<std::uint8_t>(can_id & 0xFFu),
                                             static_cast<std::uint8_t>((can_id >> 8) & 0xFFu),
                                             static_cast<std::uint8_t>((can_id >> 16) & 0xFFu),
                                             static_cast<std::uint8_t>((can_id >> 24) & 0xFFu)};
  std::uint8_t crc = crc8_sae_j1850_update(kCrc8Init, id_bytes.data(), id_bytes.size());
  crc = crc8_sae_j1850_update(crc, data.data(), 7);
  return crc8_sae_j1850_finish(crc);
}

/// Largest rolling-counter value.
inline constexpr std::uint8_t kMaxRollingCounter = 15;

/// Sender side: the counter to put in the next frame of one message.
class RollingCounter {
 public:
  /// Returns the current value (0 for the first frame) and advances, wrapping 15 -> 0.
  std::uint8_t next() noexcept {
    const std::uint8_t value = value_;
    value_ = static_cast<std::uint8_t>((value_ + 1u) & kMaxRollingCounter);
    return value;
  }

 private:
  std::uint8_t value_ = 0;
};

/// Outcome of checking one received frame.
enum class E2eStatus : std::uint8_t {
  kOk = 0,    ///< CRC good, counter = previous + 1.
  kFirst,     ///< CRC good, first frame of this message and sender (or after reset()).
  kRepeated,  ///< CRC good, counter equals the previous one: a duplicate, drop it.
  kSkipped,   ///< CRC good, counter jumped ahead by 2..8: `lost` frames missing.
  /// CRC good, counter behind the previous one (a jump of 9..15, i.e. back by 1..7): an old
  /// frame delivered late (reordered or replayed); drop it, the reference stays. The third such
  /// frame in a row re-synchronises (a sender that restarted its counter) as kSkipped.
  kStale,
  kChecksumMismatch,  ///< CRC wrong: corrupted or forged, drop it; the counter is not updated.
  kNotProtected,      ///< Not one of hitch's proprietary PGNs, or not an 8-byte data frame.
  kTableFull,         ///< More distinct (PGN, sender) streams than kMaxStreams.
};

struct E2eResult {
  E2eStatus status = E2eStatus::kNotProtected;
  std::uint8_t counter = 0;  ///< The received counter (when the CRC is good).
  std::uint8_t lost = 0;     ///< kSkipped: frames missing between the previous and this one.
  /// kOk, kFirst and kSkipped frames carry valid, new data; the others must be dropped.
  [[nodiscard]] bool accept() const noexcept {
    return status == E2eStatus::kOk || status == E2eStatus::kFirst || status == E2eStatus::kSkipped;
  }
};

/// Totals since construction or reset_counts(), for the safety supervisor.
struct E2eCounts {
  std::uint32_t ok = 0;  ///< kOk and kFirst.
  std::uint32_t repeated = 0;
  std::uint32_t skipped = 0;  ///< kSkipped events.
  std::uint32_t stale = 0;    ///< kStale frames.
  std::uint32_t lost = 0;     ///< Sum of `lost` over kSkipped events.
  std::uint32_t checksum_mismatch = 0;
  std::uint32_t not_protected = 0;
  std::uint32_t table_full = 0;
};

/// Receiver side: checks the CRC and tracks the last counter per (PGN, source address). A
/// counter that jumps ahead by 2..8 re-synchronises (the next +1 is kOk); a repeated or stale
/// (behind) counter does not move the reference. Fixed capacity, no allocation: check() is
/// real-time safe.
class E2eChecker {
 public:
  static constexpr std::size_t kMaxStreams = 32;

  /// Checks one received frame (any frame: non-proprietary ones give kNotProtected).
  E2eResult check(const CanFrame& frame) noexcept;
  /// Forgets every stream's last counter (e.g. after a timeout): the next frames are kFirst.
  void reset() noexcept;
  [[nodiscard]] const E2eCounts& counts() const noexcept { return counts_; }
  void reset_counts() noexcept { counts_ = E2eCounts{}; }

 private:
  struct Stream {
    std::uint32_t pgn = 0;
    std::uint8_t source_address = 0;
    std::uint8_t last_counter = 0;
    std::uint8_t stale_run = 0;  ///< kStale frames in a row.
    bool used = false;
  };
  std::array<Stream, kMaxStreams> streams_{};
  E2eCounts counts_{};
};

/// True for the PGNs protected by counter and CRC (hitch's proprietary frames).
[[nodiscard]] bool is_e2e_protected_pgn(std::uint32_t pgn) noexcept;

}  // namespace hitch::vio

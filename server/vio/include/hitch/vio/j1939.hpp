#pragma once
/// \file
/// SAE J1939 / ISO 11783 29-bit identifiers as plain constexpr functions.
///
/// Identifier layout (SAE J1939-21, section 5.2; ISO 11783-3 uses the same one), bit 28 first:
///
///     | 28..26   | 25  | 24 | 23..16 | 15..8 | 7..0 |
///     | priority | EDP | DP |   PF   |  PS   |  SA  |
///
/// The parameter group number (PGN) is the 18 bits EDP|DP|PF|PS. When PF < 240 (PDU1) PS is the
/// destination address and the PGN's low byte is 0; when PF >= 240 (PDU2) PS is the group
/// extension, part of the PGN, and the frame is broadcast. Examples checked in the tests:
/// EEC1 (PGN 61444) priority 3 from SA 0x00 is 0x0CF00400; a Request (PGN 59904) from 0xF9 to
/// all nodes at priority 6 is 0x18EAFFF9.

#include <cstdint>
#include <optional>

namespace hitch::vio {

/// The global (broadcast) destination address.
inline constexpr std::uint8_t kGlobalAddress = 0xFF;
/// Largest PGN (18 bits: EDP, DP, PF, PS).
inline constexpr std::uint32_t kMaxPgn = 0x3FFFF;
/// Largest 29-bit identifier.
inline constexpr std::uint32_t kMaxExtendedId = 0x1FFFFFFF;

/// The fields of one J1939 identifier.
struct J1939Id {
  std::uint8_t priority = 6;  ///< 0 (highest) .. 7.
  /// 18-bit PGN. For PDU1 PGNs (PF < 240) the low byte is 0: the destination goes in
  /// `destination_address`.
  std::uint32_t pgn = 0;
  std::uint8_t destination_address = kGlobalAddress;  ///< PDU1 only; kGlobalAddress for PDU2.
  std::uint8_t source_address = 0xFE;                 ///< 0xFE is J1939's "null address".

  friend constexpr bool operator==(const J1939Id&, const J1939Id&) = default;
};

/// PDU format field (bits 8..15 of the PGN).
[[nodiscard]] constexpr std::uint8_t pdu_format(std::uint32_t pgn) noexcept {
  return static_cast<std::uint8_t>((pgn >> 8) & 0xFFu);
}

/// True for PDU1 PGNs (PF < 240): destination-specific, PS carries the destination address.
[[nodiscard]] constexpr bool is_pdu1(std::uint32_t pgn) noexcept { return pdu_format(pgn) < 240; }

/// 29-bit identifier for `id`, or nullopt when a field is out of range: priority > 7,
/// pgn > kMaxPgn, or a PDU1 PGN whose low byte is not 0. For PDU2 PGNs the destination address
/// is ignored (they are always broadcast).
[[nodiscard]] constexpr std::optional<std::uint32_t> encode_id(const J1939Id& id) noexcept {
  if (id.priority > 7 || id.pgn > kMaxPgn) return std::nullopt;
  std::uint32_t pgn_field = id.pgn;
  if (is_pdu1(id.pgn)) {
    if ((id.pgn & 0xFFu) != 0) return std::nullopt;
    pgn_field |= id.destination_address;
  }
  return (static_cast<std::uint32_t>(id.priority) << 26) | (pgn_field << 8) | id.source_address;
}

/// Fields of a 29-bit identifier (bits above 28 are ignored). For PDU1 the PGN's low byte is
/// cleared and returned as the destination address; for PDU2 the destination is kGlobalAddress.
[[nodiscard]] constexpr J1939Id decode_id(std::uint32_t can_id) noexcept {
  J1939Id id;
  id.priority = static_cast<std::uint8_t>((can_id >> 26) & 0x7u);
  id.pgn = (can_id >> 8) & kMaxPgn;
  id.source_address = static_cast<std::uint8_t>(can_id & 0xFFu);
  if (is_pdu1(id.pgn)) {
    id.destination_address = static_cast<std::uint8_t>(id.pgn & 0xFFu);
    id.pgn &= ~0xFFu;
  } else {
    id.destination_address = kGlobalAddress;
  }
  return id;
}

/// PGN of a 29-bit identifier (PDU1: with the destination byte cleared).
[[nodiscard]] constexpr std::uint32_t pgn_of(std::uint32_t can_id) noexcept {
  return decode_id(can_id).pgn;
}

}  // namespace hitch::vio

#include "hitch/vio/e2e.hpp"

#include "hitch/vio/codec.hpp"
#include "hitch/vio/j1939.hpp"

namespace hitch::vio {

namespace {
/// kStale frames in a row after which the stream re-synchronises on the newest counter.
constexpr std::uint8_t kStaleResyncRun = 3;
}  // namespace

bool is_e2e_protected_pgn(std::uint32_t pgn) noexcept {
  return pgn == pgn::kTrailerSteeringCommand || pgn == pgn::kTrailerSteeringFeedback ||
         pgn == pgn::kTractorSteeringAngle || pgn == pgn::kControllerHeartbeat;
}

E2eResult E2eChecker::check(const CanFrame& frame) noexcept {
  E2eResult result;
  const J1939Id id = decode_id(frame.id);
  if (!frame.extended || frame.remote || frame.dlc != 8 || !is_e2e_protected_pgn(id.pgn)) {
    ++counts_.not_protected;
    return result;  // kNotProtected
  }
  if (frame.data[7] != e2e_crc(frame.id, frame.data)) {
    result.status = E2eStatus::kChecksumMismatch;
    ++counts_.checksum_mismatch;
    return result;
  }
  result.counter = static_cast<std::uint8_t>(frame.data[6] & 0x0Fu);

  Stream* stream = nullptr;
  Stream* free_slot = nullptr;
  for (Stream& s : streams_) {
    if (s.used && s.pgn == id.pgn && s.source_address == id.source_address) {
      stream = &s;
      break;
    }
    if (!s.used && free_slot == nullptr) free_slot = &s;
  }
  if (stream == nullptr) {
    if (free_slot == nullptr) {
      result.status = E2eStatus::kTableFull;
      ++counts_.table_full;
      return result;
    }
    *free_slot = Stream{id.pgn, id.source_address, result.counter, 0, true};
    result.status = E2eStatus::kFirst;
    ++counts_.ok;
    return result;
  }

  const auto delta = static_cast<std::uint8_t>((result.counter - stream->last_counter) & 0x0Fu);
  if (delta == 0) {
    result.status = E2eStatus::kRepeated;
    ++counts_.repeated;
    return result;  // the reference stays
  }
  // Half the counter space ahead is "new" (up to 7 frames lost), the other half "old".
  if (delta > 8 && ++stream->stale_run < kStaleResyncRun) {
    result.status = E2eStatus::kStale;
    ++counts_.stale;
    return result;  // the reference stays
  }
  stream->stale_run = 0;
  stream->last_counter = result.counter;
  if (delta == 1) {
    result.status = E2eStatus::kOk;
    ++counts_.ok;
  } else {
    result.status = E2eStatus::kSkipped;
    result.lost = static_cast<std::uint8_t>(delta - 1);
    ++counts_.skipped;
    counts_.lost += result.lost;
  }
  return result;
}

void E2eChecker::reset() noexcept { streams_.fill(Stream{}); }

}  // namespace hitch::vio

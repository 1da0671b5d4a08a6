#include "hitch/db/rows.hpp"

#include <stdexcept>

#include "hitch/db/store_error.hpp"
#include "hitch/db/store_options.hpp"

namespace hitch::db {

std::string_view to_string(RunOutcome outcome) noexcept {
  switch (outcome) {
    case RunOutcome::kCompleted: return "completed";
    case RunOutcome::kStopped: return "stopped";
    case RunOutcome::kAborted: return "aborted";
    case RunOutcome::kSafeState: return "safe_state";
  }
  return "unknown";
}

std::optional<RunOutcome> run_outcome_from_string(std::string_view name) noexcept {
  for (const RunOutcome o : {RunOutcome::kCompleted, RunOutcome::kStopped, RunOutcome::kAborted,
                             RunOutcome::kSafeState}) {
    if (to_string(o) == name) return o;
  }
  return std::nullopt;
}

std::string_view to_string(RunState state) noexcept {
  switch (state) {
    case RunState::kRunning: return "running";
    case RunState::kEnded: return "ended";
    case RunState::kAborted: return "aborted";
  }
  return "unknown";
}

std::string_view to_string(StoreErrorKind kind) noexcept {
  switch (kind) {
    case StoreErrorKind::kIo: return "io";
    case StoreErrorKind::kFull: return "full";
    case StoreErrorKind::kCorrupt: return "corrupt";
    case StoreErrorKind::kBusy: return "busy";
    case StoreErrorKind::kMisuse: return "misuse";
    case StoreErrorKind::kConstraint: return "constraint";
    case StoreErrorKind::kSchema: return "schema";
    case StoreErrorKind::kNotFound: return "not_found";
  }
  return "unknown";
}

void StoreOptions::validate() const {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("StoreOptions: ") + what);
  };
  require(busy_timeout_ms >= 0, "busy_timeout_ms must be >= 0");
  require(cache_size_kib >= 0, "cache_size_kib must be >= 0");
  require(queue_capacity >= 1, "queue_capacity must be >= 1");
  require(batch_interval_ms >= 1, "batch_interval_ms must be >= 1");
  require(batch_max >= 1, "batch_max must be >= 1");
  require(retry_interval_ms >= 1, "retry_interval_ms must be >= 1");
  require(max_page_count >= 0, "max_page_count must be >= 0 (0: no limit)");
}

}  // namespace hitch::db

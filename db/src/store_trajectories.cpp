// Store: trajectories (versioned per name, deduplicated by content hash, one active).

#include <chrono>
#include <stdexcept>
#include <string>

#include "hitch/db/sha256.hpp"
#include "hitch/db/store.hpp"
#include "store_impl.hpp"

namespace hitch::db {
namespace {

using detail::Statement;
using detail::StatementScope;

// Columns of a record; `content` is "t.canonical_json" or "''" (listing).
std::string select_records(const char* content) {
  return std::string("SELECT t.id, t.version, n.name, t.content_hash, t.format, ") + content +
         ", t.created_unix_ms, a.slot IS NOT NULL FROM trajectories t"
         " JOIN trajectory_names n ON n.id = t.id"
         " LEFT JOIN active_trajectory a ON a.id = t.id AND a.version = t.version";
}

TrajectoryRecord read_record(const Statement& s) {
  TrajectoryRecord r;
  r.id = s.text(0);
  r.version = static_cast<int>(s.int64(1));
  r.name = s.text(2);
  r.content_hash = s.text(3);
  r.format = s.text(4);
  r.canonical_json = s.text(5);
  r.created_unix_ms = s.int64(6);
  r.active = s.int64(7) != 0;
  return r;
}

std::int64_t now_unix_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

TrajectoryRecord Store::put_trajectory(std::string_view name, std::string_view format,
                                       std::string_view canonical_json) {
  impl_->require_writable("put_trajectory");
  if (name.empty()) throw std::invalid_argument("put_trajectory: empty name");
  if (format.empty()) throw std::invalid_argument("put_trajectory: empty format");
  if (canonical_json.empty()) throw std::invalid_argument("put_trajectory: empty content");
  const std::string hash = sha256_hex(canonical_json);
  detail::Transaction t(impl_->db, /*durable=*/true);
  std::string id;
  {
    StatementScope s(impl_->statement("SELECT id FROM trajectory_names WHERE name = ?1"));
    s->bind(1, name);
    if (s->step()) id = s->text(0);
  }
  if (id.empty()) {
    std::int64_t seq = 0;
    {
      StatementScope s(impl_->statement("SELECT COALESCE(max(seq), 0) + 1 FROM trajectory_names"));
      if (s->step()) seq = s->int64(0);
    }
    id = "traj-" + std::to_string(seq);
    StatementScope s(
        impl_->statement("INSERT INTO trajectory_names (seq, id, name) VALUES (?1, ?2, ?3)"));
    s->bind(1, seq);
    s->bind(2, std::string_view(id));
    s->bind(3, name);
    s->run();
  } else {
    StatementScope s(
        impl_->statement("SELECT version FROM trajectories WHERE id = ?1 AND content_hash = ?2 "
                         "ORDER BY version LIMIT 1"));
    s->bind(1, std::string_view(id));
    s->bind(2, std::string_view(hash));
    if (s->step()) {
      const int existing = static_cast<int>(s->int64(0));
      s->reset();
      return *get_trajectory(id, existing);  // identical content: nothing written (rolled back)
    }
  }
  int version = 1;
  {
    StatementScope s(
        impl_->statement("SELECT COALESCE(max(version), 0) + 1 FROM trajectories WHERE id = ?1"));
    s->bind(1, std::string_view(id));
    if (s->step()) version = static_cast<int>(s->int64(0));
  }
  {
    StatementScope s(impl_->statement(
        "INSERT INTO trajectories (id, version, content_hash, format, canonical_json, "
        "created_unix_ms) VALUES (?1, ?2, ?3, ?4, ?5, ?6)"));
    s->bind(1, std::string_view(id));
    s->bind(2, static_cast<std::int64_t>(version));
    s->bind(3, std::string_view(hash));
    s->bind(4, format);
    s->bind(5, canonical_json);
    s->bind(6, now_unix_ms());
    s->run();
  }
  t.commit();
  return *get_trajectory(id, version);
}

std::vector<TrajectoryRecord> Store::list_trajectories() const {
  std::vector<TrajectoryRecord> records;
  StatementScope s(impl_->statement(select_records("''") + " ORDER BY n.seq, t.version"));
  while (s->step()) records.push_back(read_record(*s));
  return records;
}

std::optional<TrajectoryRecord> Store::get_trajectory(std::string_view id,
                                                      std::optional<int> version) const {
  StatementScope s(impl_->statement(
      select_records("t.canonical_json") +
      " WHERE t.id = ?1 AND (?2 IS NULL OR t.version = ?2) ORDER BY t.version DESC LIMIT 1"));
  s->bind(1, id);
  if (version) s->bind(2, static_cast<std::int64_t>(*version));
  if (!s->step()) return std::nullopt;
  return read_record(*s);
}

void Store::set_active_trajectory(std::string_view id, std::optional<int> version) {
  impl_->require_writable("set_active_trajectory");
  detail::Transaction t(impl_->db, /*durable=*/true);
  std::int64_t resolved = 0;
  {
    StatementScope s(impl_->statement(
        "SELECT max(version) FROM trajectories WHERE id = ?1 AND (?2 IS NULL OR version = ?2)"));
    s->bind(1, id);
    if (version) s->bind(2, static_cast<std::int64_t>(*version));
    if (s->step() && !s->is_null(0)) resolved = s->int64(0);
  }
  if (resolved == 0) {
    throw StoreError(StoreErrorKind::kNotFound,
                     "set_active_trajectory: no trajectory " + std::string(id) +
                         (version ? " version " + std::to_string(*version) : std::string()));
  }
  {
    StatementScope s(impl_->statement(
        "INSERT INTO active_trajectory (slot, id, version) VALUES (1, ?1, ?2) "
        "ON CONFLICT (slot) DO UPDATE SET id = excluded.id, version = excluded.version"));
    s->bind(1, id);
    s->bind(2, resolved);
    s->run();
  }
  t.commit();
}

void Store::clear_active_trajectory() {
  impl_->require_writable("clear_active_trajectory");
  detail::Transaction t(impl_->db, /*durable=*/true);
  StatementScope s(impl_->statement("DELETE FROM active_trajectory"));
  s->run();
  t.commit();
}

std::optional<TrajectoryRecord> Store::active_trajectory() const {
  StatementScope s(
      impl_->statement(select_records("t.canonical_json") + " WHERE a.slot IS NOT NULL"));
  if (!s->step()) return std::nullopt;
  return read_record(*s);
}

}  // namespace hitch::db

// Store: samples and events (append in one transaction, time-range queries with decimation).

#include <algorithm>
#include <stdexcept>
#include <string>

#include "hitch/db/store.hpp"
#include "sample_codec.hpp"
#include "store_impl.hpp"

namespace hitch::db {
namespace {

using detail::Statement;
using detail::StatementScope;

const std::string& insert_sample_sql() {
  static const std::string sql = [] {
    std::string s = "INSERT INTO samples (" + detail::sample_columns() + ") VALUES (";
    for (int i = 1; i <= detail::sample_column_count(); ++i) {
      s += (i > 1 ? ", ?" : "?") + std::to_string(i);
    }
    return s + ")";
  }();
  return sql;
}

const std::string& select_samples_sql() {
  // samples_run_time (run_id, t_s, sample_index) serves the range in this order and decides the
  // decimation without reading the rows it skips.
  static const std::string sql = "SELECT " + detail::sample_columns() +
                                 " FROM samples INDEXED BY samples_run_time"
                                 " WHERE run_id = ?1 AND t_s >= ?2 AND t_s <= ?3"
                                 " AND sample_index % ?4 = 0 ORDER BY t_s, sample_index LIMIT ?5";
  return sql;
}

// Counters of the samples appended to one run in this transaction.
struct RunDelta {
  std::int64_t run_id = 0;
  std::int64_t count = 0;
  double first_t_s = 0.0;
  double last_t_s = 0.0;
  std::int64_t last_wall_unix_ns = 0;
};

void insert_samples(Store::Impl& s, std::span<const SampleRow> rows) {
  if (rows.empty()) return;
  std::vector<RunDelta> deltas;  // usually one run per batch
  {
    StatementScope insert(s.statement(insert_sample_sql()));
    detail::Payload payload;
    for (const SampleRow& row : rows) {
      detail::bind_sample(*insert, row, payload);
      insert->run();
      insert->reset();
      if (deltas.empty() || deltas.back().run_id != row.run_id) {
        deltas.push_back({row.run_id, 0, row.t_s, row.t_s, row.wall_unix_ns});
      }
      RunDelta& d = deltas.back();
      ++d.count;
      d.first_t_s = std::min(d.first_t_s, row.t_s);
      d.last_t_s = std::max(d.last_t_s, row.t_s);
      d.last_wall_unix_ns = std::max(d.last_wall_unix_ns, row.wall_unix_ns);
    }
  }
  StatementScope update(
      s.statement("UPDATE runs SET sample_count = sample_count + ?2, "
                  "first_sample_t_s = min(COALESCE(first_sample_t_s, ?3), ?3), "
                  "last_sample_t_s = max(COALESCE(last_sample_t_s, ?4), ?4), "
                  "last_sample_wall_unix_ns = max(COALESCE(last_sample_wall_unix_ns, ?5), ?5) "
                  "WHERE id = ?1"));
  for (const RunDelta& d : deltas) {
    update->bind(1, d.run_id);
    update->bind(2, d.count);
    update->bind(3, d.first_t_s);
    update->bind(4, d.last_t_s);
    update->bind(5, d.last_wall_unix_ns);
    update->run();
    update->reset();
  }
}

void insert_events(Store::Impl& s, std::span<const EventRow> rows) {
  if (rows.empty()) return;
  StatementScope insert(
      s.statement("INSERT INTO events (run_id, wall_unix_ns, sample_index, kind, detail_json) "
                  "VALUES (?1, ?2, ?3, ?4, ?5)"));
  for (const EventRow& e : rows) {
    if (e.run_id != 0) insert->bind(1, e.run_id);  // 0: NULL, not in a run
    insert->bind(2, e.wall_unix_ns);
    insert->bind(3, e.sample_index);
    insert->bind(4, std::string_view(e.kind));
    insert->bind(5, std::string_view(e.detail_json));
    insert->run();
    insert->reset();
  }
}

}  // namespace

void Store::append_samples(std::span<const SampleRow> rows) { append(rows, {}); }

void Store::append_events(std::span<const EventRow> rows) { append({}, rows); }

void Store::append(std::span<const SampleRow> samples, std::span<const EventRow> events) {
  impl_->require_writable("append");
  if (samples.empty() && events.empty()) return;
  detail::Transaction t(impl_->db);
  insert_samples(*impl_, samples);
  insert_events(*impl_, events);
  t.commit();
}

std::vector<SampleRow> Store::samples(std::int64_t run_id, double t_from_s, double t_to_s,
                                      std::int64_t decimate_every, std::int64_t limit) const {
  if (decimate_every < 1) throw std::invalid_argument("samples: decimate_every must be >= 1");
  if (limit < 1) throw std::invalid_argument("samples: limit must be >= 1");
  std::vector<SampleRow> rows;
  if (const std::optional<RunInfo> run = get_run(run_id)) {  // the counter bounds the size
    rows.reserve(static_cast<std::size_t>(std::min(limit, run->sample_count / decimate_every + 1)));
  }
  StatementScope s(impl_->statement(select_samples_sql()));
  s->bind(1, run_id);
  s->bind(2, t_from_s);
  s->bind(3, t_to_s);
  s->bind(4, decimate_every);
  s->bind(5, limit);
  while (s->step()) rows.push_back(detail::read_sample(*s));
  return rows;
}

std::vector<EventRow> Store::events(std::int64_t run_id, std::int64_t limit) const {
  if (limit < 1) throw std::invalid_argument("events: limit must be >= 1");
  std::vector<EventRow> rows;
  StatementScope s(
      impl_->statement("SELECT run_id, wall_unix_ns, sample_index, kind, detail_json FROM events "
                       "WHERE run_id IS ?1 ORDER BY id LIMIT ?2"));
  if (run_id != 0) s->bind(1, run_id);
  s->bind(2, limit);
  while (s->step()) {
    EventRow e;
    e.run_id = s->is_null(0) ? 0 : s->int64(0);
    e.wall_unix_ns = s->int64(1);
    e.sample_index = s->int64(2);
    e.kind = s->text(3);
    e.detail_json = s->text(4);
    rows.push_back(std::move(e));
  }
  return rows;
}

}  // namespace hitch::db

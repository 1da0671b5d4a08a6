// Store: runs (begin, end, list, get).

#include <stdexcept>
#include <string>

#include "hitch/db/store.hpp"
#include "store_impl.hpp"

namespace hitch::db {
namespace {

using detail::Statement;
using detail::StatementScope;

constexpr const char* kRunColumns =
    "id, controller, trajectory_id, scenario_or_transport, started_unix_ms, config_json, state, "
    "ended_unix_ms, outcome, reason, summary_json, sample_count, first_sample_t_s, "
    "last_sample_t_s, last_sample_wall_unix_ns";

RunInfo read_run(const Statement& s) {
  RunInfo r;
  r.id = s.int64(0);
  r.start.controller = s.text(1);
  r.start.trajectory_id = s.text(2);
  r.start.scenario_or_transport = s.text(3);
  r.start.started_unix_ms = s.int64(4);
  r.start.config_json = s.text(5);
  const std::string state = s.text(6);
  r.state = state == "ended"     ? RunState::kEnded
            : state == "aborted" ? RunState::kAborted
                                 : RunState::kRunning;
  if (r.state != RunState::kRunning) {
    RunEnd e;
    e.ended_unix_ms = s.int64(7);
    e.outcome = run_outcome_from_string(s.text(8)).value_or(RunOutcome::kAborted);
    e.reason = s.text(9);
    e.summary_json = s.text(10);
    r.end = std::move(e);
  }
  r.sample_count = s.int64(11);
  if (!s.is_null(12)) r.first_sample_t_s = s.real(12);
  if (!s.is_null(13)) r.last_sample_t_s = s.real(13);
  if (!s.is_null(14)) r.last_sample_wall_unix_ns = s.int64(14);
  return r;
}

// The WHERE clause of a filter, with its parameters numbered from 1 in this order.
std::string where_clause(const RunFilter& f) {
  std::string w;
  int n = 0;
  auto add = [&](const char* condition) {
    w += (w.empty() ? " WHERE " : " AND ");
    w += condition;
    w += std::to_string(++n);
  };
  if (f.from_unix_ms) add("started_unix_ms >= ?");
  if (f.to_unix_ms) add("started_unix_ms < ?");
  if (f.controller) add("controller = ?");
  if (f.trajectory_id) add("trajectory_id = ?");
  return w;
}

int bind_filter(Statement& s, const RunFilter& f) {
  int n = 0;
  if (f.from_unix_ms) s.bind(++n, *f.from_unix_ms);
  if (f.to_unix_ms) s.bind(++n, *f.to_unix_ms);
  if (f.controller) s.bind(++n, std::string_view(*f.controller));
  if (f.trajectory_id) s.bind(++n, std::string_view(*f.trajectory_id));
  return n;
}

}  // namespace

std::int64_t Store::begin_run(const RunStart& start, std::int64_t id) {
  impl_->require_writable("begin_run");
  if (id < 0) throw std::invalid_argument("begin_run: id must be >= 0 (0: the next free id)");
  detail::Transaction t(impl_->db, /*durable=*/true);
  std::int64_t inserted = 0;
  {
    StatementScope s(
        impl_->statement("INSERT INTO runs (id, controller, trajectory_id, scenario_or_transport, "
                         "started_unix_ms, config_json) VALUES (?1, ?2, ?3, ?4, ?5, ?6)"));
    if (id > 0) s->bind(1, id);  // NULL: SQLite picks max(id) + 1
    s->bind(2, std::string_view(start.controller));
    s->bind(3, std::string_view(start.trajectory_id));
    s->bind(4, std::string_view(start.scenario_or_transport));
    s->bind(5, start.started_unix_ms);
    s->bind(6, std::string_view(start.config_json));
    s->run();
    inserted = sqlite3_last_insert_rowid(impl_->db.get());
  }
  t.commit();
  return inserted;
}

void Store::end_run(std::int64_t id, const RunEnd& end) {
  impl_->require_writable("end_run");
  detail::Transaction t(impl_->db, /*durable=*/true);
  {
    StatementScope s(impl_->statement(
        "UPDATE runs SET state = 'ended', ended_unix_ms = ?2, outcome = ?3, reason = ?4, "
        "summary_json = ?5 WHERE id = ?1 AND state = 'running'"));
    s->bind(1, id);
    s->bind(2, end.ended_unix_ms);
    s->bind(3, to_string(end.outcome));
    s->bind(4, std::string_view(end.reason));
    s->bind(5, std::string_view(end.summary_json));
    s->run();
  }
  if (sqlite3_changes(impl_->db.get()) != 1) {
    const std::optional<RunInfo> run = get_run(id);
    throw StoreError(StoreErrorKind::kNotFound,
                     "end_run: run " + std::to_string(id) +
                         (run ? " is " + std::string(to_string(run->state)) + ", not running"
                              : " does not exist"));
  }
  t.commit();
}

RunPage Store::list_runs(const RunFilter& filter) const {
  if (filter.limit < 1 || filter.limit > kMaxRunPageSize) {
    throw std::invalid_argument("list_runs: limit must be in 1.." +
                                std::to_string(kMaxRunPageSize));
  }
  if (filter.offset < 0) throw std::invalid_argument("list_runs: offset must be >= 0");
  const std::string where = where_clause(filter);
  RunPage page;
  {
    StatementScope s(impl_->statement("SELECT count(*) FROM runs" + where));
    bind_filter(*s, filter);
    if (s->step()) page.total = s->int64(0);
  }
  {
    StatementScope s(impl_->statement(std::string("SELECT ") + kRunColumns + " FROM runs" + where +
                                      " ORDER BY started_unix_ms DESC, id DESC LIMIT ? OFFSET ?"));
    const int n = bind_filter(*s, filter);
    s->bind(n + 1, static_cast<std::int64_t>(filter.limit));
    s->bind(n + 2, filter.offset);
    while (s->step()) page.runs.push_back(read_run(*s));
  }
  const std::int64_t next = filter.offset + static_cast<std::int64_t>(page.runs.size());
  if (!page.runs.empty() && next < page.total) page.next_offset = next;
  return page;
}

std::optional<RunInfo> Store::get_run(std::int64_t id) const {
  StatementScope s(
      impl_->statement(std::string("SELECT ") + kRunColumns + " FROM runs WHERE id = ?1"));
  s->bind(1, id);
  if (!s->step()) return std::nullopt;
  return read_run(*s);
}

std::int64_t Store::max_run_id() const {
  StatementScope s(impl_->statement("SELECT COALESCE(max(id), 0) FROM runs"));
  return s->step() ? s->int64(0) : 0;
}

}  // namespace hitch::db

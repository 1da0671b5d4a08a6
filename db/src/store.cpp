// Store: opening (folders, pragmas, migrations, abort recovery) and maintenance.

#include "hitch/db/store.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>
#include <utility>

#include "migrations.hpp"
#include "store_impl.hpp"

namespace hitch::db {
namespace {

using detail::Connection;
using detail::Statement;
using detail::StatementScope;

constexpr int kWalJournalSizeLimitBytes = 64 << 20;  // truncate the WAL to this after a checkpoint

// A file is ours when it carries our application_id, or is empty (a new file).
void check_application(const Connection& c, const std::filesystem::path& file) {
  const std::int64_t app = c.query_int("PRAGMA application_id");
  if (app == detail::kApplicationId) return;
  const std::int64_t tables = c.query_int("SELECT count(*) FROM sqlite_schema");
  if (app == 0 && tables == 0 && c.query_int("PRAGMA user_version") == 0) return;
  throw StoreError(StoreErrorKind::kSchema,
                   file.string() + " is not a hitch run store (application_id " +
                       std::to_string(app) + ", " + std::to_string(tables) + " schema objects)");
}

void apply_common_pragmas(Connection& c, const StoreOptions& o) {
  sqlite3_busy_timeout(c.get(), o.busy_timeout_ms);
  c.exec("PRAGMA foreign_keys = ON", "foreign_keys");
  c.exec("PRAGMA cache_size = -" + std::to_string(o.cache_size_kib), "cache_size");
  if (o.max_page_count > 0) {
    c.exec("PRAGMA max_page_count = " + std::to_string(o.max_page_count), "max_page_count");
  }
}

// Runs still "running" belong to a process that died (kill -9, power loss): mark them aborted,
// ended at their last committed sample (or their start). One durable transaction.
std::vector<std::int64_t> recover_running_runs(Store::Impl& s) {
  std::vector<std::int64_t> ids;
  detail::Transaction t(s.db, /*durable=*/true);
  {
    Statement q(s.db.get(), "SELECT id FROM runs WHERE state = 'running' ORDER BY id");
    while (q.step()) ids.push_back(q.int64(0));
  }
  if (ids.empty()) return ids;  // rolled back: nothing written
  s.db.exec(
      "UPDATE runs SET state = 'aborted', outcome = 'aborted', "
      "ended_unix_ms = COALESCE(last_sample_wall_unix_ns / 1000000, started_unix_ms), "
      "reason = 'the process ended without ending the run (marked aborted at the next open)', "
      "summary_json = COALESCE(summary_json, '{}') WHERE state = 'running'",
      "abort recovery");
  t.commit();
  return ids;
}

}  // namespace

namespace detail {

OpenLock::OpenLock(const std::filesystem::path& database, bool& first) {
  const std::string path = database.string() + ".lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw StoreError(StoreErrorKind::kIo, "cannot open " + path + ": " + std::strerror(errno));
  }
  first = ::flock(fd_, LOCK_EX | LOCK_NB) == 0;
  if (!first && ::flock(fd_, LOCK_SH) != 0) {  // waits only while a first opener recovers
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    throw StoreError(StoreErrorKind::kIo, "cannot lock " + path + ": " + std::strerror(e));
  }
}

OpenLock::OpenLock(OpenLock&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}

OpenLock& OpenLock::operator=(OpenLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

OpenLock::~OpenLock() {
  if (fd_ >= 0) ::close(fd_);
}

void OpenLock::share() {
  if (fd_ >= 0) ::flock(fd_, LOCK_SH);  // conversion: the recovery is done either way
}

}  // namespace detail

int code_schema_version() noexcept { return static_cast<int>(detail::migrations().size()); }

Store::Store(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Store::Store(Store&&) noexcept = default;
Store& Store::operator=(Store&&) noexcept = default;
Store::~Store() = default;

Store Store::open(const std::filesystem::path& file, const StoreOptions& options) {
  options.validate();
  if (file.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(file.parent_path(), ec);
    if (ec) {
      throw StoreError(StoreErrorKind::kIo,
                       "cannot create " + file.parent_path().string() + ": " + ec.message());
    }
  }
  auto impl = std::make_unique<Impl>();
  impl->file = file;
  bool first = false;
  impl->lock = detail::OpenLock(file, first);
  impl->db = Connection(file, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
                        options.vfs);
  Connection& c = impl->db;
  sqlite3_busy_timeout(c.get(), options.busy_timeout_ms);
  check_application(c, file);  // also the first read: a non-database fails here (kCorrupt)
  if (c.query_text("PRAGMA journal_mode = WAL") != "wal") {
    throw StoreError(StoreErrorKind::kIo, file.string() + ": cannot switch to WAL journal mode");
  }
  c.exec("PRAGMA synchronous = FULL", "synchronous");  // migrations and recovery: durable
  detail::migrate(c.get(), detail::migrations());
  // Only the first read-write Store may recover: another one's run is running, not aborted.
  if (first) impl->aborted_at_open = recover_running_runs(*impl);
  impl->lock.share();
  c.exec("PRAGMA synchronous = NORMAL", "synchronous");
  c.exec("PRAGMA journal_size_limit = " + std::to_string(kWalJournalSizeLimitBytes),
         "journal_size_limit");
  apply_common_pragmas(c, options);
  return Store(std::move(impl));
}

Store Store::open_read_only(const std::filesystem::path& file, const StoreOptions& options) {
  options.validate();
  auto impl = std::make_unique<Impl>();
  impl->file = file;
  impl->read_only = true;
  impl->db = Connection(file, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX, options.vfs);
  Connection& c = impl->db;
  sqlite3_busy_timeout(c.get(), options.busy_timeout_ms);
  check_application(c, file);
  const auto version = c.query_int("PRAGMA user_version");
  if (version != code_schema_version()) {
    throw StoreError(
        StoreErrorKind::kSchema,
        file.string() + " has schema version " + std::to_string(version) +
            ", this program reads version " + std::to_string(code_schema_version()) +
            (version < code_schema_version() ? " (open it read-write once to migrate it)"
                                             : " (written by a newer hitch)"));
  }
  apply_common_pragmas(c, options);
  return Store(std::move(impl));
}

const std::vector<std::int64_t>& Store::runs_aborted_at_open() const noexcept {
  return impl_->aborted_at_open;
}

int Store::schema_version() const {
  return static_cast<int>(impl_->db.query_int("PRAGMA user_version"));
}

const std::filesystem::path& Store::file() const noexcept { return impl_->file; }

std::string Store::integrity_check() const {
  std::string problems;
  {
    StatementScope s(impl_->statement("PRAGMA integrity_check"));
    while (s->step()) {
      if (!problems.empty()) problems += '\n';
      problems += s->text(0);
    }
  }
  if (problems != "ok") return problems;
  // Structure is sound: check the references too (foreign keys are enforced on insert, this
  // catches rows written by other tools with foreign_keys off).
  StatementScope f(impl_->statement("PRAGMA foreign_key_check"));
  std::string dangling;
  while (f->step()) {
    dangling += (dangling.empty() ? "" : "\n") + std::string("foreign key violation: ") +
                f->text(0) + " rowid " + std::to_string(f->int64(1)) + " -> " + f->text(2);
  }
  return dangling.empty() ? problems : dangling;
}

std::uintmax_t Store::file_size_bytes() const {
  std::uintmax_t total = 0;
  for (const char* suffix : {"", "-wal"}) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(impl_->file.string() + suffix, ec);
    if (!ec) total += size;
  }
  return total;
}

StorePragmas Store::pragmas() const {
  const Connection& c = impl_->db;
  StorePragmas p;
  p.journal_mode = c.query_text("PRAGMA journal_mode");
  p.synchronous = static_cast<int>(c.query_int("PRAGMA synchronous"));
  p.foreign_keys = c.query_int("PRAGMA foreign_keys") != 0;
  p.busy_timeout_ms = static_cast<int>(c.query_int("PRAGMA busy_timeout"));
  p.max_page_count = c.query_int("PRAGMA max_page_count");
  return p;
}

void Store::set_max_page_count(std::int64_t pages) {
  if (pages < 0) throw std::invalid_argument("set_max_page_count: pages must be >= 0");
  // 0 restores SQLite's default limit (4294967294 pages in 3.40).
  const std::int64_t limit = pages > 0 ? pages : 4294967294LL;
  impl_->db.exec("PRAGMA max_page_count = " + std::to_string(limit), "max_page_count");
}

}  // namespace hitch::db

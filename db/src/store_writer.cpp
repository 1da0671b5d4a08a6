// StoreWriter: a bounded queue (mutex + condition variable) in front of one writer thread that
// commits a transaction per batch, and degrades (drops, counts, retries) when it cannot write.

#include "hitch/db/store_writer.hpp"

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>
#include <variant>

#include "hitch/db/store.hpp"

namespace hitch::db {
namespace {

using Clock = std::chrono::steady_clock;

std::int64_t now_unix_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Errors that say "cannot write now" (the writer degrades and retries), as opposed to a row
// the store refuses (the rows are dropped, the writer carries on).
bool degrades(StoreErrorKind kind) {
  return kind == StoreErrorKind::kFull || kind == StoreErrorKind::kIo ||
         kind == StoreErrorKind::kBusy || kind == StoreErrorKind::kCorrupt;
}

}  // namespace

class StoreWriter::Impl {
 public:
  Impl(const std::filesystem::path& file, const StoreOptions& options)
      : options_((options.validate(), options)), store_(Store::open(file, options_)) {
    next_run_id_ = store_.max_run_id() + 1;
    thread_ = std::thread([this] { thread_main(); });
  }
  ~Impl() { close(std::chrono::seconds(10)); }

  const std::vector<std::int64_t>& aborted() const noexcept {
    return store_.runs_aborted_at_open();  // written before the thread started, never after
  }

  std::int64_t begin_run(const RunStart& start) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (closed_) return 0;
    const std::int64_t id = next_run_id_++;
    if (run_open_) {
      push(EndCmd{
          {now_unix_ms(), RunOutcome::kStopped, "superseded by run " + std::to_string(id), "{}"}});
    }
    push(BeginCmd{id, start});
    run_open_ = true;
    stats_.current_run_id = id;
    command_queued_ = true;  // a run's start is written at once
    wake_.notify_one();
    return id;
  }

  bool end_run(const RunEnd& end) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (closed_ || !run_open_) return false;
    push(EndCmd{end});
    run_open_ = false;
    stats_.current_run_id = 0;
    command_queued_ = true;
    wake_.notify_one();
    return true;
  }

  bool submit(const SampleRow& row) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!run_open_ && !closed_) {
      ++stats_.samples_ignored;
      return false;
    }
    if (closed_ || queued_rows_ >= options_.queue_capacity) {
      ++stats_.samples_dropped;
      return false;
    }
    SampleRow& r = std::get<SampleRow>(push(row));
    r.run_id = stats_.current_run_id;
    count_row();
    return true;
  }

  bool submit(EventRow&& row) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (closed_ || queued_rows_ >= options_.queue_capacity) {
      ++stats_.events_dropped;
      return false;
    }
    row.run_id = stats_.current_run_id;
    push(std::move(row));
    count_row();
    return true;
  }

  bool flush(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (thread_done_) return false;
    const std::uint64_t target = submitted_;
    const std::uint64_t dropped_before = stats_.dropped();
    flush_requested_ = true;
    wake_.notify_one();
    const bool done =
        progress_.wait_for(lock, timeout, [&] { return processed_ >= target || thread_done_; });
    return done && processed_ >= target && !stats_.degraded && stats_.dropped() == dropped_before;
  }

  void close(std::chrono::milliseconds timeout) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (closed_) return;
    }
    flush(timeout);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (closed_) return;  // closed meanwhile by another thread (which joins)
      if (run_open_) {
        push(EndCmd{{now_unix_ms(), RunOutcome::kStopped, "writer closed without end_run", "{}"}});
        run_open_ = false;
        stats_.current_run_id = 0;
      }
      closed_ = true;
      stop_ = true;
      wake_.notify_one();
    }
    if (thread_.joinable()) thread_.join();
  }

  WriterStats stats() const {
    std::lock_guard<std::mutex> lock(mutex_);
    WriterStats s = stats_;
    s.queued = queued_rows_;
    return s;
  }

  void set_max_page_count(std::int64_t pages) {
    if (pages < 0) throw std::invalid_argument("set_max_page_count: pages must be >= 0");
    std::lock_guard<std::mutex> lock(mutex_);
    requested_max_pages_ = pages;
    wake_.notify_one();
  }

 private:
  struct BeginCmd {
    std::int64_t id = 0;
    RunStart start;
  };
  struct EndCmd {
    RunEnd end;
  };
  using Item = std::variant<SampleRow, EventRow, BeginCmd, EndCmd>;

  // What the writer thread knows of a run it has to write.
  struct RunBook {
    std::int64_t id = 0;
    RunStart start;
    bool inserted = false;
    bool abandoned = false;  // the store refused it (not a disk problem): its rows are dropped
    std::optional<RunEnd> end;
  };

  // Producer side, under mutex_.
  template <class T>
  Item& push(T&& item) {
    ++submitted_;
    return queue_.emplace_back(std::forward<T>(item));
  }
  void count_row() {
    if (++queued_rows_ == options_.batch_max) wake_.notify_one();
  }

  void thread_main();
  void process(std::vector<Item>& items);
  void write_segment(std::vector<SampleRow>& samples, std::vector<EventRow>& events);
  void write_runs();
  bool may_write() const { return !degraded_ || Clock::now() >= next_retry_; }
  void failed(const std::exception& e, bool degrade);
  void succeeded();

  StoreOptions options_;
  Store store_;  // the writer thread's only, once it runs

  mutable std::mutex mutex_;
  std::condition_variable wake_;      // producers -> writer
  std::condition_variable progress_;  // writer -> flush()
  std::vector<Item> queue_;
  std::size_t queued_rows_ = 0;  // samples and events in queue_
  std::uint64_t submitted_ = 0;  // items pushed so far
  std::uint64_t processed_ = 0;  // items the writer has handled (written or dropped)
  bool run_open_ = false;
  std::int64_t next_run_id_ = 1;
  bool flush_requested_ = false;
  bool command_queued_ = false;  // a run begins or ends: write it now (durable)
  bool stop_ = false;
  bool closed_ = false;
  bool thread_done_ = false;
  std::int64_t requested_max_pages_ = -1;  // -1: no change requested
  WriterStats stats_;

  // Writer thread only.
  std::optional<RunBook> current_;
  std::deque<RunBook> unfinished_;  // ended, with their insert or end still to write
  bool degraded_ = false;
  Clock::time_point next_retry_{};

  std::thread thread_;  // last: starts after everything above is constructed
};

void StoreWriter::Impl::thread_main() {
  std::vector<Item> batch;
  Clock::time_point last = Clock::now();
  for (;;) {
    bool stopping = false;
    std::int64_t max_pages = -1;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait_until(lock, last + std::chrono::milliseconds(options_.batch_interval_ms), [&] {
        return stop_ || flush_requested_ || command_queued_ || queued_rows_ >= options_.batch_max ||
               requested_max_pages_ >= 0;
      });
      flush_requested_ = false;
      command_queued_ = false;
      batch.swap(queue_);
      queued_rows_ = 0;
      stopping = stop_;
      std::swap(max_pages, requested_max_pages_);
    }
    last = Clock::now();
    if (stopping) next_retry_ = last;  // one last attempt even when degraded
    if (max_pages >= 0) {
      try {
        store_.set_max_page_count(max_pages);
      } catch (const std::exception& e) {
        failed(e, false);
      }
    }
    try {
      process(batch);
    } catch (const std::exception& e) {  // not a StoreError (those are handled inside)
      failed(e, false);
    }
    const std::uint64_t handled = batch.size();
    batch.clear();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      processed_ += handled;
      stats_.degraded = degraded_;
      if (stopping && queue_.empty()) thread_done_ = true;
    }
    progress_.notify_all();
    if (thread_done_) break;  // written under the lock by this thread only
  }
}

void StoreWriter::Impl::process(std::vector<Item>& items) {
  std::vector<SampleRow> samples;
  std::vector<EventRow> events;
  samples.reserve(items.size());
  write_runs();  // runs kept while degraded, if it is time to retry
  for (Item& item : items) {
    if (auto* s = std::get_if<SampleRow>(&item)) {
      samples.push_back(*s);
    } else if (auto* e = std::get_if<EventRow>(&item)) {
      events.push_back(std::move(*e));
    } else {
      write_segment(samples, events);  // the rows before the command belong to the run before
      if (auto* b = std::get_if<BeginCmd>(&item)) {
        current_ = RunBook{b->id, std::move(b->start), false, false, std::nullopt};
      } else if (current_) {
        current_->end = std::move(std::get<EndCmd>(item).end);
        unfinished_.push_back(std::move(*current_));
        current_.reset();
      }
      write_runs();
    }
  }
  write_segment(samples, events);
}

void StoreWriter::Impl::write_runs() {
  if (!may_write()) return;
  const bool current_pending = current_ && !current_->inserted && !current_->abandoned;
  if (unfinished_.empty() && !current_pending) return;
  auto write = [this](RunBook& run) {
    try {
      if (!run.inserted) store_.begin_run(run.start, run.id);
      run.inserted = true;
      if (run.end) store_.end_run(run.id, *run.end);
      return true;
    } catch (const StoreError& e) {
      if (!degrades(e.kind())) run.abandoned = true;
      failed(e, degrades(e.kind()));
      return false;
    }
  };
  while (!unfinished_.empty()) {
    RunBook& run = unfinished_.front();
    if (!run.abandoned && !write(run) && !run.abandoned) return;  // degraded: keep it
    unfinished_.pop_front();
  }
  if (current_pending && !write(*current_)) return;
  succeeded();
}

void StoreWriter::Impl::write_segment(std::vector<SampleRow>& samples,
                                      std::vector<EventRow>& events) {
  if (samples.empty() && events.empty()) return;
  const bool run_written = !current_ || (current_->inserted && !current_->abandoned);
  bool written = false;
  if (run_written && may_write()) {
    const Clock::time_point start = Clock::now();
    try {
      store_.append(samples, events);
      written = true;
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
      std::lock_guard<std::mutex> lock(mutex_);
      stats_.samples_written += samples.size();
      stats_.events_written += events.size();
      ++stats_.batches;
      stats_.last_batch_ms = ms;
    } catch (const StoreError& e) {
      failed(e, degrades(e.kind()));
    }
  }
  if (written) {
    succeeded();
  } else {
    std::lock_guard<std::mutex> lock(mutex_);
    stats_.samples_dropped += samples.size();
    stats_.events_dropped += events.size();
  }
  samples.clear();
  events.clear();
}

void StoreWriter::Impl::failed(const std::exception& e, bool degrade) {
  if (degrade) {
    next_retry_ = Clock::now() + std::chrono::milliseconds(options_.retry_interval_ms);
  }
  std::lock_guard<std::mutex> lock(mutex_);
  stats_.last_error = e.what();
  if (degrade && !degraded_) ++stats_.degraded_episodes;
  if (degrade) degraded_ = true;
  stats_.degraded = degraded_;
}

void StoreWriter::Impl::succeeded() {
  if (!degraded_) return;
  degraded_ = false;
  std::lock_guard<std::mutex> lock(mutex_);
  stats_.degraded = false;
}

StoreWriter::StoreWriter(const std::filesystem::path& file, const StoreOptions& options)
    : impl_(std::make_unique<Impl>(file, options)) {}
StoreWriter::~StoreWriter() = default;

const std::vector<std::int64_t>& StoreWriter::runs_aborted_at_open() const noexcept {
  return impl_->aborted();
}
std::int64_t StoreWriter::begin_run(const RunStart& start) { return impl_->begin_run(start); }
bool StoreWriter::end_run(const RunEnd& end) { return impl_->end_run(end); }
bool StoreWriter::submit(const SampleRow& row) { return impl_->submit(row); }
bool StoreWriter::submit(EventRow row) { return impl_->submit(std::move(row)); }
bool StoreWriter::flush(std::chrono::milliseconds timeout) { return impl_->flush(timeout); }
void StoreWriter::close(std::chrono::milliseconds timeout) { impl_->close(timeout); }
WriterStats StoreWriter::stats() const { return impl_->stats(); }
void StoreWriter::set_max_page_count(std::int64_t pages) { impl_->set_max_page_count(pages); }

}  // namespace hitch::db

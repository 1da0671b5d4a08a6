#include "hitch/runtime/runtime.hpp"

#include <pthread.h>
#include <readerwriterqueue/readerwriterqueue.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace hitch::runtime {

std::int64_t monotonic_now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

namespace {

/// control::Clock on CLOCK_MONOTONIC, for the solver timings.
class MonotonicClock final : public control::Clock {
 public:
  double now_s() const noexcept override { return static_cast<double>(monotonic_now_ns()) * 1e-9; }
};

void sleep_ns(std::int64_t ns) {
  if (ns > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(ns));
}

/// x wrapped into (-period/2, period/2].
std::int64_t wrap_phase(std::int64_t x, std::int64_t period) noexcept {
  x %= period;
  if (x > period / 2) x -= period;
  if (x <= -period / 2) x += period;
  return x;
}

}  // namespace

struct Runtime::Queues {
  explicit Queues(const LoopOptions& o)
      : telemetry(o.telemetry_capacity), events(o.event_capacity), requests(16) {}
  moodycamel::ReaderWriterQueue<SampleTelemetry> telemetry;
  moodycamel::ReaderWriterQueue<RuntimeEvent> events;
  moodycamel::ReaderWriterQueue<Pending> requests;
};

Runtime::Runtime(const RuntimeOptions& options, vio::CanTransport& transport,
                 control::TaskRunner* runner, const LoopHooks& hooks)
    : transport_(transport),
      clock_(std::make_unique<MonotonicClock>()),
      loop_(std::make_unique<ControlLoop>(options, clock_.get(), runner, hooks)),
      queues_(std::make_unique<Queues>(loop_->options().loop)),
      active_path_(loop_->path()) {
  mode_.store(loop_->mode());
}

Runtime::~Runtime() { stop(); }

void Runtime::start() {
  if (running_.exchange(true)) return;
  stop_.store(false);
  last_sample_done_ns_.store(monotonic_now_ns());
  loop_worker_ = std::thread([this] { loop_thread(); });
  watchdog_worker_ = std::thread([this] { watchdog_thread(); });
  const int priority = loop_->options().loop.realtime_priority;
  if (priority > 0) {
    sched_param loop_param{};
    loop_param.sched_priority = priority;
    sched_param watchdog_param{};
    watchdog_param.sched_priority = priority + 1;
    int rc = pthread_setschedparam(watchdog_worker_.native_handle(), SCHED_FIFO, &watchdog_param);
    if (rc == 0) rc = pthread_setschedparam(loop_worker_.native_handle(), SCHED_FIFO, &loop_param);
    if (rc == 0) {
      scheduling_ = "SCHED_FIFO " + std::to_string(priority) + " (watchdog " +
                    std::to_string(priority + 1) + ")";
    } else {
      // Back to normal for both, so that the watchdog is never below a real-time loop.
      sched_param normal{};
      (void)pthread_setschedparam(watchdog_worker_.native_handle(), SCHED_OTHER, &normal);
      (void)pthread_setschedparam(loop_worker_.native_handle(), SCHED_OTHER, &normal);
      scheduling_ = "normal: SCHED_FIFO " + std::to_string(priority) + " refused (" +
                    std::strerror(rc) +
                    "; needs CAP_SYS_NICE or LimitRTPRIO=" + std::to_string(priority + 1) + ")";
    }
  }
}

void Runtime::stop() {
  if (!running_.load()) return;
  stop_.store(true);
  if (loop_worker_.joinable()) loop_worker_.join();
  if (watchdog_worker_.joinable()) watchdog_worker_.join();
  running_.store(false);
}

void Runtime::publish(const SampleResult& result, const SampleTelemetry& telemetry) {
  // Events first: a consumer that sees sample k then also finds the events of sample k.
  for (int i = 0; i < result.event_count; ++i) {
    if (!queues_->events.try_enqueue(result.events[static_cast<std::size_t>(i)])) {
      events_dropped_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  if (!queues_->telemetry.try_enqueue(telemetry)) {
    telemetry_dropped_.fetch_add(1, std::memory_order_relaxed);
  }
}

void Runtime::loop_thread() {
  const LoopOptions& lo = loop_->options().loop;
  const auto period_ns = static_cast<std::int64_t>(std::llround(lo.period_s * 1e9));
  const auto phase_ns = static_cast<std::int64_t>(std::llround(lo.gnss_phase_s * 1e9));
  const auto step_ns = static_cast<std::int64_t>(std::llround(lo.phase_step_s * 1e9));
  std::int64_t next_ns = monotonic_now_ns() + period_ns;
  SampleTelemetry telemetry;
  vio::CanFrame frame;
  bool send_failed = false;

  while (!stop_.load(std::memory_order_relaxed)) {
    // Between samples: take frames as they arrive, until the deadline.
    std::int64_t now_ns = monotonic_now_ns();
    while (now_ns < next_ns && !stop_.load(std::memory_order_relaxed)) {
      const vio::ReceiveResult r =
          transport_.receive(frame, std::chrono::nanoseconds(next_ns - now_ns));
      if (r.ok()) {
        if (frame.timestamp_ns == 0) frame.timestamp_ns = monotonic_now_ns();
        loop_->on_frame(frame);
      } else if (r.status != vio::IoStatus::kTimeout && r.status != vio::IoStatus::kErrorFrame) {
        // Peer gone, socket error: nothing to read until the deadline (the bus state, the
        // sensor ages and the supervisor handle it); never spin.
        receive_errors_.fetch_add(1, std::memory_order_relaxed);
        sleep_ns(next_ns - monotonic_now_ns());
      }
      now_ns = monotonic_now_ns();
    }
    if (stop_.load(std::memory_order_relaxed)) break;

    SampleContext context;
    context.scheduled_ns = next_ns;
    context.started_ns = now_ns;
    context.bus_state = transport_.state();
    context.watchdog_tripped = watchdog_flag_.exchange(false);
    context.send_failed = send_failed;
    Pending pending;
    const bool has_request = queues_->requests.try_dequeue(pending);
    if (has_request) {
      context.requested_mode = pending.mode;
      context.request = pending.request;
      context.path_switch = pending.path_switch.get();
    }
    const SampleResult& result = loop_->run_sample(context, telemetry);

    send_failed = false;
    for (int i = 0; i < result.frames.count; ++i) {
      if (!transport_.send(result.frames.frames[static_cast<std::size_t>(i)]).ok()) {
        send_failed = true;
        send_failures_.fetch_add(1, std::memory_order_relaxed);
      }
    }
    if (result.frames.count < 3) send_failed = true;
    const std::int64_t sent_ns = monotonic_now_ns();
    last_sample_done_ns_.store(sent_ns, std::memory_order_release);
    mode_.store(loop_->mode(), std::memory_order_relaxed);
    state_.store(loop_->state(), std::memory_order_relaxed);

    const std::int64_t fix_ns = loop_->link().measurements().tractor_gnss.received_ns;
    telemetry.commands_sent_ns = sent_ns;
    telemetry.loop_duration_s = static_cast<double>(sent_ns - now_ns) * 1e-9;
    telemetry.gnss_to_command_s =
        telemetry.new_tractor_fix ? static_cast<double>(sent_ns - fix_ns) * 1e-9 : -1.0;

    if (has_request) {
      answer_.refusal = result.refusal;
      answer_.accepted = result.refusal == Refusal::kNone;
      answer_.faults = telemetry.faults;
      answer_.figures = result.figures;
      answer_.mode = loop_->mode();
      answer_.state = loop_->state();
      // Drop the loop's reference first: the waiting requester then holds the last one and
      // frees the old path off this thread (only a requester that timed out leaves it here).
      pending.path_switch.reset();
      answered_id_.store(pending.id, std::memory_order_release);
    }
    publish(result, telemetry);
    samples_.fetch_add(1, std::memory_order_relaxed);
    if (telemetry.lateness_s > max_lateness_s_.load(std::memory_order_relaxed)) {
      max_lateness_s_.store(telemetry.lateness_s, std::memory_order_relaxed);
    }

    // The next deadline: one period on, nudged towards gnss_phase_s after the GNSS fix.
    next_ns += period_ns;
    if (lo.align_to_gnss && telemetry.new_tractor_fix) {
      const std::int64_t error_ns = wrap_phase(now_ns - fix_ns - phase_ns, period_ns);
      next_ns -= std::clamp(error_ns, -step_ns, step_ns);
    }
    const std::int64_t after_ns = monotonic_now_ns();
    if (after_ns > next_ns + period_ns) {  // missed whole periods: skip them, do not burst
      const std::int64_t missed = (after_ns - next_ns) / period_ns;
      overruns_.fetch_add(static_cast<std::uint64_t>(missed), std::memory_order_relaxed);
      next_ns += missed * period_ns;
    }
  }
  // Leave the actuators held and guidance "not intended to steer".
  const CommandFrames last = loop_->safe_frames();
  for (int i = 0; i < last.count; ++i) (void)transport_.send(last.frames[static_cast<size_t>(i)]);
  RuntimeEvent stopped;
  stopped.kind = EventKind::kStopped;
  stopped.time_ns = monotonic_now_ns();
  stopped.sample_index = loop_->samples();
  stopped.from_mode = stopped.to_mode = loop_->mode();
  stopped.from_state = stopped.to_state = loop_->state();
  if (!queues_->events.try_enqueue(stopped)) events_dropped_.fetch_add(1);
}

void Runtime::watchdog_thread() {
  const SupervisorOptions& so = loop_->options().supervisor;
  const auto timeout_ns = static_cast<std::int64_t>(std::llround(so.watchdog_timeout_s * 1e9));
  bool tripped = false;
  while (!stop_.load(std::memory_order_relaxed)) {
    sleep_ns(timeout_ns / 4);
    const std::int64_t since_ns =
        monotonic_now_ns() - last_sample_done_ns_.load(std::memory_order_acquire);
    if (since_ns <= timeout_ns) {
      tripped = false;
      continue;
    }
    if (!tripped) watchdog_trips_.fetch_add(1, std::memory_order_relaxed);
    tripped = true;
    watchdog_flag_.store(true);
    // While the loop is stalled, keep the actuators told to hold (the vehicle side would stop
    // on silence anyway).
    const CommandFrames frames = loop_->safe_frames();
    for (int i = 0; i < frames.count; ++i) {
      (void)transport_.send(frames.frames[static_cast<std::size_t>(i)]);
    }
  }
}

RequestResult Runtime::submit(const Pending& pending_in, std::chrono::milliseconds timeout) {
  std::lock_guard<std::mutex> lock(request_mutex_);
  RequestResult result;
  result.mode = mode_.load();
  result.state = state_.load();
  if (!running_.load()) {
    result.refusal = Refusal::kStopped;
    return result;
  }
  Pending pending = pending_in;
  pending.id = next_request_id_++;
  if (!queues_->requests.try_enqueue(pending)) {
    result.refusal = Refusal::kQueueFull;
    return result;
  }
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (answered_id_.load(std::memory_order_acquire) < pending.id) {
    if (std::chrono::steady_clock::now() >= deadline) {
      result.refusal = Refusal::kTimeout;  // it may still be applied at a later sample
      return result;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return answer_;
}

RequestResult Runtime::request_mode(Mode mode, std::chrono::milliseconds timeout) {
  Pending p;
  p.mode = mode;
  return submit(p, timeout);
}

RequestResult Runtime::request_path(std::shared_ptr<const control::Path> path,
                                    std::chrono::milliseconds timeout) {
  Pending p;
  p.path_switch = loop_->make_path_switch(path);  // allocates here, not in the loop
  const std::shared_ptr<PathSwitch> keep = p.path_switch;
  RequestResult r = submit(p, timeout);
  if (r.accepted && keep->applied) {
    std::lock_guard<std::mutex> lock(path_mutex_);
    active_path_ = std::move(path);
  }
  return r;
}

std::shared_ptr<const control::Path> Runtime::active_path() const {
  std::lock_guard<std::mutex> lock(path_mutex_);
  return active_path_;
}

RequestResult Runtime::engage(std::chrono::milliseconds timeout) {
  Pending p;
  p.request = Request::kEngage;
  return submit(p, timeout);
}

RequestResult Runtime::disengage(std::chrono::milliseconds timeout) {
  Pending p;
  p.request = Request::kDisengage;
  return submit(p, timeout);
}

bool Runtime::pop_telemetry(SampleTelemetry& out) { return queues_->telemetry.try_dequeue(out); }
bool Runtime::pop_event(RuntimeEvent& out) { return queues_->events.try_dequeue(out); }

RuntimeCounters Runtime::counters() const noexcept {
  RuntimeCounters c;
  c.samples = samples_.load();
  c.overruns = overruns_.load();
  c.telemetry_dropped = telemetry_dropped_.load();
  c.events_dropped = events_dropped_.load();
  c.watchdog_trips = watchdog_trips_.load();
  c.send_failures = send_failures_.load();
  c.receive_errors = receive_errors_.load();
  c.max_lateness_s = max_lateness_s_.load();
  return c;
}

}  // namespace hitch::runtime

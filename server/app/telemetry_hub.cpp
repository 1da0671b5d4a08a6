#include "telemetry_hub.hpp"

namespace hitch::app {

TelemetryHub::TelemetryHub(runtime::Runtime& runtime) : runtime_(runtime) {}

TelemetryHub::~TelemetryHub() { stop(); }

void TelemetryHub::add_observer(TelemetryObserver* observer) {
  if (observer != nullptr) observers_.push_back(observer);
}

void TelemetryHub::start() {
  if (thread_.joinable()) return;
  stop_.store(false);
  thread_ = std::thread([this] { run(); });
}

void TelemetryHub::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  drain();  // what arrived after the thread's last pass
}

std::optional<runtime::SampleTelemetry> TelemetryHub::latest() const {
  std::lock_guard<std::mutex> lock(latest_mutex_);
  return latest_;
}

bool TelemetryHub::drain() {
  // Merge the two queues by sample index: the events of sample k reach the observers before
  // sample k itself (the runtime enqueues a sample's events first, so they are visible once the
  // sample is).
  bool any = false;
  runtime::SampleTelemetry t;
  while (true) {
    if (!have_event_) have_event_ = runtime_.pop_event(event_);
    const bool have_sample = runtime_.pop_telemetry(t);
    while (have_event_ && (!have_sample || event_.sample_index <= t.index)) {
      for (TelemetryObserver* o : observers_) o->on_event(event_);
      any = true;
      have_event_ = runtime_.pop_event(event_);
    }
    if (!have_sample) break;
    for (TelemetryObserver* o : observers_) o->on_sample(t);
    {
      std::lock_guard<std::mutex> lock(latest_mutex_);
      latest_ = t;
    }
    samples_.fetch_add(1);
    any = true;
  }
  return any;
}

void TelemetryHub::run() {
  auto last_tick = std::chrono::steady_clock::now();
  while (!stop_.load()) {
    const bool any = drain();
    const auto now = std::chrono::steady_clock::now();
    if (now - last_tick >= std::chrono::seconds(1)) {
      const runtime::RuntimeCounters c = runtime_.counters();
      for (TelemetryObserver* o : observers_) o->on_tick(c);
      last_tick = now;
    }
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace hitch::app

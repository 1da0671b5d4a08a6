#include "thread_pair_runner.hpp"

namespace hitch::app {
namespace {

using Counter = std::atomic<std::uint32_t>;

/// Tells the core we are spinning (frees pipeline resources for the other hyper-thread).
inline void cpu_relax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield" ::: "memory");
#endif
}

/// Pause rounds before the spin starts yielding (about 1-2 us).
constexpr int kPauseRounds = 32;

/// Waits until `counter` differs from `old` and returns its new value (acquire): spins for at
/// most `spin`, then sleeps on the futex. The spin pauses first, then yields the CPU each round:
/// on an oversubscribed machine (2 cores shared with compilers) a pure busy-wait would take the
/// CPU from the very thread it waits for. The clock is read only every few pauses (a vDSO call
/// costs about as much as the pauses).
std::uint32_t wait_for_change(const Counter& counter, std::uint32_t old,
                              std::chrono::nanoseconds spin) noexcept {
  std::uint32_t value = counter.load(std::memory_order_acquire);
  if (value != old) return value;
  if (spin.count() > 0) {
    const auto deadline = std::chrono::steady_clock::now() + spin;
    int round = 0;
    do {
      if (round < kPauseRounds) {
        ++round;
        for (int i = 0; i < 16; ++i) cpu_relax();
      } else {
        std::this_thread::yield();
      }
      value = counter.load(std::memory_order_acquire);
      if (value != old) return value;
    } while (std::chrono::steady_clock::now() < deadline);
  }
  for (;;) {
    counter.wait(old, std::memory_order_acquire);  // returns at once if the value changed
    value = counter.load(std::memory_order_acquire);
    if (value != old) return value;  // else a spurious wake-up
  }
}

}  // namespace

ThreadPairRunner::ThreadPairRunner(std::chrono::nanoseconds spin)
    : spin_(spin), worker_([this]() noexcept { worker_loop(); }) {}

ThreadPairRunner::~ThreadPairRunner() {
  stop_ = true;  // published by the release store below
  requested_.store(requested_.load(std::memory_order_relaxed) + 1, std::memory_order_release);
  requested_.notify_one();
  worker_.join();
}

void ThreadPairRunner::run_both(control::TaskRef first, control::TaskRef second) noexcept {
  // Only this thread writes requested_ (one caller at a time), so a plain increment is enough.
  const std::uint32_t ticket = requested_.load(std::memory_order_relaxed) + 1;
  task_ = &second;
  requested_.store(ticket, std::memory_order_release);
  requested_.notify_one();  // no system call while the worker is still spinning
  first();
  // done_ only moves from ticket - 1 to ticket while we wait.
  wait_for_change(done_, ticket - 1, spin_);
}

void ThreadPairRunner::worker_loop() noexcept {
  std::uint32_t seen = 0;
  for (;;) {
    seen = wait_for_change(requested_, seen, spin_);
    if (stop_) return;
    (*task_)();
    done_.store(seen, std::memory_order_release);
    done_.notify_one();
  }
}

}  // namespace hitch::app

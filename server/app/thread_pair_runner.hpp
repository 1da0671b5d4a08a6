#pragma once
/// \file
/// A control::TaskRunner that runs the two agents of a structure on two threads: `first` on the
/// calling thread, `second` on one persistent worker thread.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>

#include "hitch/control/controllers/task_runner.hpp"

namespace hitch::app {

/// Runs `first` on the calling thread and `second` on a worker thread started by the
/// constructor, and returns when both are done.
///
/// A hand-off is two C++20 atomic counters (requests posted, requests done): the caller
/// publishes a pointer to `second` and bumps the request counter (release); the worker runs the
/// task and publishes the done counter (release), which the caller reads (acquire). So the
/// effects of `second` are visible to the caller when run_both() returns. Each side waits by
/// spinning for at most `spin` (a real-time agent's phase takes ~10 us; a futex wake-up on this
/// machine costs tens of microseconds, which would dominate it) and then sleeps in
/// std::atomic::wait (a futex on Linux). run_both() does not allocate, holds no lock and uses
/// no std::function.
///
/// Thread safety: run_both() may be called from one thread at a time (any thread, but not
/// concurrently; the controllers are not thread-safe either). A task must not call run_both()
/// on the same runner (it would wait for itself). The destructor must not run concurrently
/// with run_both(); it wakes the worker and joins it.
class ThreadPairRunner final : public control::TaskRunner {
 public:
  /// Long enough to cover one real-time phase and the gap between the preparation and feedback
  /// phases of a sample (hand-off ~1.3 us instead of ~2 us through the futex), short enough not
  /// to burn a core between samples of a 10 Hz loop. Between samples the worker sleeps, and
  /// waking it from an idle core costs ~60 us on the development VM (docs/benchmarks.md).
  static constexpr std::chrono::microseconds kDefaultSpin{50};

  /// Starts the worker thread (throws std::system_error if it cannot). `spin`: how long each
  /// side busy-waits before sleeping; zero sleeps at once.
  explicit ThreadPairRunner(std::chrono::nanoseconds spin = kDefaultSpin);
  ~ThreadPairRunner() override;
  ThreadPairRunner(const ThreadPairRunner&) = delete;
  ThreadPairRunner& operator=(const ThreadPairRunner&) = delete;

  void run_both(control::TaskRef first, control::TaskRef second) noexcept override;

  /// The worker thread's id (for tests).
  std::thread::id worker_id() const noexcept { return worker_.get_id(); }

 private:
  void worker_loop() noexcept;

  std::chrono::nanoseconds spin_;
  /// The pending task, written by the caller before `requested_` is bumped; lives on the
  /// caller's stack for the duration of run_both().
  const control::TaskRef* task_ = nullptr;
  bool stop_ = false;  ///< Written before the last bump of `requested_` (destructor).
  // Separate cache lines: the two counters are written by different threads.
  alignas(64) std::atomic<std::uint32_t> requested_{0};
  alignas(64) std::atomic<std::uint32_t> done_{0};
  std::thread worker_;  ///< Last member: started once everything above is initialised.
};

}  // namespace hitch::app

#pragma once
/// \file
/// How the two agents of a structure run in one sample phase. control/ has no threads, so it
/// only has the sequential runner; the application supplies one that runs the second task on a
/// worker thread (the real-time solvers are safe to run concurrently, Ipopt is not).

namespace hitch::control {

/// A non-owning reference to a `void() noexcept` callable (no allocation, unlike std::function).
class TaskRef {
 public:
  template <class F>
  explicit TaskRef(F& f) noexcept
      : context_(&f), call_([](void* c) noexcept { (*static_cast<F*>(c))(); }) {}
  void operator()() const noexcept { call_(context_); }

 private:
  void* context_;
  void (*call_)(void*) noexcept;
};

/// Runs two independent tasks and returns when both are done.
class TaskRunner {
 public:
  virtual ~TaskRunner() = default;
  virtual void run_both(TaskRef first, TaskRef second) noexcept = 0;
};

/// Runs `first`, then `second`, on the calling thread.
class SequentialRunner final : public TaskRunner {
 public:
  void run_both(TaskRef first, TaskRef second) noexcept override {
    first();
    second();
  }
};

}  // namespace hitch::control

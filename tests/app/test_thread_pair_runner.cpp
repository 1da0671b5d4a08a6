/// \file
/// ThreadPairRunner: both tasks run, on different threads, the results of `second` are visible
/// when run_both() returns, over many hand-offs with and without the spin, and the destructor
/// joins the worker. Built with -fsanitize=thread these tests also check the memory ordering.

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <thread>

#include "thread_pair_runner.hpp"

namespace {

using hitch::app::ThreadPairRunner;
using hitch::control::TaskRef;

TEST(ThreadPairRunnerTest, RunsBothTasksOnDifferentThreads) {
  ThreadPairRunner runner;
  std::thread::id first_id, second_id;
  auto first = [&]() noexcept { first_id = std::this_thread::get_id(); };
  auto second = [&]() noexcept { second_id = std::this_thread::get_id(); };
  runner.run_both(TaskRef(first), TaskRef(second));
  EXPECT_EQ(first_id, std::this_thread::get_id());
  EXPECT_NE(second_id, std::thread::id());
  EXPECT_NE(second_id, first_id);
  EXPECT_EQ(second_id, runner.worker_id());
}

/// Each task writes its own plain (non-atomic) array; the caller reads both after run_both().
void run_many(ThreadPairRunner& runner, int iterations) {
  std::array<std::uint64_t, 8> a{}, b{};
  std::uint64_t expected_a = 0, expected_b = 0;
  for (int k = 1; k <= iterations; ++k) {
    const auto v = static_cast<std::uint64_t>(k);
    auto first = [&]() noexcept {
      for (auto& x : a) x += v;
    };
    auto second = [&]() noexcept {
      const std::uint64_t add = 3 * v + b[0] % 7;  // depends on the previous iteration's value
      for (auto& x : b) x += add;
    };
    runner.run_both(TaskRef(first), TaskRef(second));
    expected_a += v;
    expected_b += 3 * v + expected_b % 7;
    ASSERT_EQ(a[7], expected_a) << "iteration " << k;
    ASSERT_EQ(b[0], expected_b) << "iteration " << k;
    ASSERT_EQ(b[7], expected_b) << "iteration " << k;
  }
}

TEST(ThreadPairRunnerTest, ManyIterationsWithTheDefaultSpin) {
  ThreadPairRunner runner;
  run_many(runner, 100000);
}

TEST(ThreadPairRunnerTest, ManyIterationsWithoutSpinSleepOnTheFutex) {
  ThreadPairRunner runner(std::chrono::nanoseconds(0));
  run_many(runner, 20000);
}

TEST(ThreadPairRunnerTest, SlowTasksOnEitherSideOutlastTheSpin) {
  ThreadPairRunner runner(std::chrono::microseconds(5));
  int first_runs = 0, second_runs = 0;
  for (int k = 0; k < 20; ++k) {
    const bool slow_first = k % 2 == 0;
    auto first = [&]() noexcept {
      if (slow_first) std::this_thread::sleep_for(std::chrono::milliseconds(2));
      ++first_runs;
    };
    auto second = [&]() noexcept {
      if (!slow_first) std::this_thread::sleep_for(std::chrono::milliseconds(2));
      ++second_runs;
    };
    runner.run_both(TaskRef(first), TaskRef(second));
    ASSERT_EQ(first_runs, k + 1);
    ASSERT_EQ(second_runs, k + 1);
  }
}

TEST(ThreadPairRunnerTest, CallsFromAnotherThreadOneAtATime) {
  ThreadPairRunner runner;
  std::thread caller([&runner] { run_many(runner, 1000); });
  caller.join();
  run_many(runner, 1000);  // and from this thread afterwards
}

TEST(ThreadPairRunnerTest, DestructorJoinsAnIdleOrSleepingWorker) {
  { ThreadPairRunner never_used; }
  auto sleeping = std::make_unique<ThreadPairRunner>(std::chrono::nanoseconds(0));
  int runs = 0;
  auto task = [&]() noexcept { ++runs; };
  auto other = [&]() noexcept {};
  sleeping->run_both(TaskRef(task), TaskRef(other));
  std::this_thread::sleep_for(std::chrono::milliseconds(5));  // the worker is asleep by now
  sleeping.reset();                                           // must return (joins)
  EXPECT_EQ(runs, 1);
}

}  // namespace

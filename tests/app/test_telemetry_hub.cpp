// The telemetry consumer side of `hitch serve`: the fixed-size histogram's quantiles, and the
// hub's ordering (events of a sample before the sample) against a real runtime.

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <thread>
#include <vector>

#include "duration_histogram.hpp"
#include "hitch/vehicle/vehicle_loop.hpp"
#include "hitch/vio/socketpair_transport.hpp"
#include "telemetry_hub.hpp"

namespace hitch::app {
namespace {

TEST(DurationHistogram, QuantilesAreWithinOneBinAndNeverOptimistic) {
  DurationHistogram h;
  std::mt19937_64 rng(5);
  std::lognormal_distribution<double> d(std::log(2e-3), 0.8);  // ~2 ms, long tail
  std::vector<double> v;
  for (int i = 0; i < 20000; ++i) {
    const double x = d(rng);
    v.push_back(x);
    h.add(x);
  }
  std::sort(v.begin(), v.end());
  for (double p : {0.5, 0.9, 0.99, 0.999}) {
    const double exact =
        v[static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size()))) - 1];
    EXPECT_GE(h.quantile(p), exact * (1 - 1e-12)) << p;
    EXPECT_LE(h.quantile(p), exact * DurationHistogram::kGrowth * (1 + 1e-12)) << p;
  }
  EXPECT_DOUBLE_EQ(h.max_s(), v.back());
  EXPECT_DOUBLE_EQ(h.min_s(), v.front());
  EXPECT_EQ(h.count(), 20000u);
  EXPECT_EQ(h.count_at_most(1e3), 20000u);
  EXPECT_LT(h.count_at_most(1e-3), 20000u);
}

TEST(DurationHistogram, EdgesEmptyAndNonFinite) {
  DurationHistogram h;
  EXPECT_EQ(h.quantile(0.5), 0.0);
  h.add(0.0);
  h.add(1e-9);
  h.add(1e6);  // beyond the top bin: overflow, max stays exact
  h.add(std::nan(""));
  EXPECT_EQ(h.count(), 3u);
  EXPECT_DOUBLE_EQ(h.max_s(), 1e6);
  EXPECT_DOUBLE_EQ(h.quantile(1.0), 1e6);
  EXPECT_DOUBLE_EQ(h.quantile(0.0), 0.0);
}

/// Records what the hub delivers, in order.
struct Recorder final : TelemetryObserver {
  struct Item {
    bool event;
    std::uint64_t index;
    runtime::EventKind kind;
  };
  std::vector<Item> items;
  int ticks = 0;
  void on_event(const runtime::RuntimeEvent& e) override {
    items.push_back({true, e.sample_index, e.kind});
  }
  void on_sample(const runtime::SampleTelemetry& t) override {
    items.push_back({false, t.index, runtime::EventKind::kStarted});
  }
  void on_tick(const runtime::RuntimeCounters&) override { ++ticks; }
};

TEST(TelemetryHub, DeliversEverySampleWithItsEventsFirst) {
  auto [a, b] = vio::make_socketpair_transports();
  vehicle::VirtualVehicle car(vehicle::VirtualVehicleOptions{});
  std::atomic<bool> stop{false};
  std::thread vehicle_thread([&] { (void)vehicle::run_virtual_vehicle(car, *b, stop); });
  runtime::RuntimeOptions o;
  o.engage_at_start = true;
  runtime::Runtime rt(o, *a);
  TelemetryHub hub(rt);
  Recorder rec;
  hub.add_observer(&rec);
  rt.start();
  hub.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  rt.stop();
  hub.stop();
  stop.store(true);
  vehicle_thread.join();

  ASSERT_TRUE(hub.latest().has_value());
  EXPECT_GE(rec.ticks, 1);
  std::uint64_t next_sample = 0;
  std::uint64_t samples = 0;
  bool engaged_event = false;
  for (std::size_t i = 0; i < rec.items.size(); ++i) {
    const auto& it = rec.items[i];
    if (it.event) {
      // An event of sample k comes before sample k.
      EXPECT_GE(it.index, next_sample) << "event of sample " << it.index << " after the sample";
      engaged_event |= it.kind == runtime::EventKind::kStateChanged;
    } else {
      EXPECT_EQ(it.index, next_sample) << "samples in order, none lost";
      next_sample = it.index + 1;
      ++samples;
    }
  }
  EXPECT_TRUE(engaged_event);
  EXPECT_EQ(samples, rt.counters().samples);
  EXPECT_EQ(hub.samples_seen(), samples);
  EXPECT_EQ(rec.items.back().kind, runtime::EventKind::kStopped);
}

}  // namespace
}  // namespace hitch::app

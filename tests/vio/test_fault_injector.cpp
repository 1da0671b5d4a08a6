// FaultInjector: statistics of each fault, determinism by seed, per-direction profiles.
// Most tests run over an in-memory fake bus (a FIFO), so that counts are exact and fast; the
// delay test runs over a real socketpair.

#include <gtest/gtest.h>

#include <bit>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <stdexcept>
#include <vector>

#include "hitch/vio/fault_injector.hpp"
#include "hitch/vio/socketpair_transport.hpp"

namespace hitch::vio {
namespace {

using namespace std::chrono_literals;

/// Loopback fake: what is sent is received, in order. Single-threaded test use only.
class FakeBus final : public CanTransport {
 public:
  SendResult send(const CanFrame& f) noexcept override {
    queue_.push_back(f);
    ++stats_.frames_sent;
    return {IoStatus::kOk, 0, {}};
  }
  ReceiveResult receive(CanFrame& out, std::chrono::nanoseconds) noexcept override {
    if (queue_.empty()) return {IoStatus::kTimeout, 0, {}};
    out = queue_.front();
    queue_.pop_front();
    ++stats_.frames_received;
    return {IoStatus::kOk, 0, {}};
  }
  BusState state() const noexcept override { return BusState::kErrorActive; }
  TransportStats stats() const noexcept override { return stats_; }
  std::string_view name() const noexcept override { return "fake"; }

 private:
  std::deque<CanFrame> queue_;
  TransportStats stats_;
};

CanFrame numbered(std::uint32_t i) {
  CanFrame f;
  f.id = i;
  f.extended = true;
  f.dlc = 8;
  for (int b = 0; b < 4; ++b)
    f.data[static_cast<std::size_t>(b)] = static_cast<std::uint8_t>(i >> (8 * b));
  f.data[4] = 0x5A;
  return f;
}

/// Send `n` numbered frames through the send profile; return what reached the bus.
std::vector<CanFrame> through_send(const FaultConfig& cfg, std::uint32_t n,
                                   FaultStats* stats = nullptr) {
  FaultInjector fi(std::make_unique<FakeBus>(), cfg);
  for (std::uint32_t i = 0; i < n; ++i) EXPECT_TRUE(fi.send(numbered(i)).ok());
  std::vector<CanFrame> out;
  CanFrame f;
  while (fi.inner().receive(f, 0ns).ok()) out.push_back(f);
  if (stats != nullptr) *stats = fi.fault_stats();
  return out;
}

TEST(FaultInjector, DropsTenPercent) {
  FaultConfig cfg;
  cfg.seed = 42;
  cfg.send.drop_probability = 0.10;
  FaultStats st;
  const auto out = through_send(cfg, 10000, &st);
  // Binomial(10000, 0.1): sd = 30 frames; 5 sd of tolerance.
  EXPECT_NEAR(1000.0, static_cast<double>(st.send.dropped), 150.0);
  EXPECT_EQ(10000u - st.send.dropped, out.size());
  EXPECT_EQ(10000u, st.send.frames_in);
  for (std::size_t i = 1; i < out.size(); ++i) ASSERT_LT(out[i - 1].id, out[i].id);  // order kept
}

TEST(FaultInjector, SameSeedSameTraffic) {
  FaultConfig cfg;
  cfg.seed = 7;
  cfg.send.drop_probability = 0.3;
  cfg.send.duplicate_probability = 0.1;
  cfg.send.reorder_probability = 0.1;
  cfg.send.bit_flip_probability = 0.2;
  const auto a = through_send(cfg, 2000);
  const auto b = through_send(cfg, 2000);
  EXPECT_EQ(a, b);
  cfg.seed = 8;
  EXPECT_NE(a, through_send(cfg, 2000));
}

TEST(FaultInjector, GilbertElliottLosesInBursts) {
  FaultConfig cfg;
  cfg.seed = 3;
  cfg.send.burst_enter_probability = 0.01;  // stationary P(bad) = 0.01 / (0.01 + 0.2) = 4.8 %
  cfg.send.burst_exit_probability = 0.2;    // mean burst 5 frames
  FaultStats st;
  const std::uint32_t n = 50000;
  const auto out = through_send(cfg, n, &st);
  const double loss = static_cast<double>(st.send.burst_dropped) / n;
  EXPECT_NEAR(0.0476, loss, 0.015);
  EXPECT_EQ(0u, st.send.dropped);
  // Mean length of the runs of lost frames: about 5, far above 1 for independent loss.
  std::uint64_t runs = 0;
  std::uint32_t expected = 0;
  for (const CanFrame& f : out) {
    if (f.id != expected) ++runs;
    expected = f.id + 1;
  }
  if (expected != n) ++runs;
  ASSERT_GT(runs, 0u);
  const double mean_run = static_cast<double>(st.send.burst_dropped) / static_cast<double>(runs);
  EXPECT_GT(mean_run, 3.0);
  EXPECT_LT(mean_run, 7.5);
}

TEST(FaultInjector, PeriodicBurstDropsExactlyKofM) {
  FaultConfig cfg;
  cfg.receive.burst_period_frames = 100;
  cfg.receive.burst_length_frames = 5;
  FaultInjector fi(std::make_unique<FakeBus>(), cfg);
  for (std::uint32_t i = 0; i < 1000; ++i) ASSERT_TRUE(fi.inner().send(numbered(i)).ok());
  std::vector<std::uint32_t> ids;
  CanFrame f;
  while (fi.receive(f, 0ns).ok()) ids.push_back(f.id);
  ASSERT_EQ(950u, ids.size());
  for (const std::uint32_t id : ids) EXPECT_GE(id % 100, 5u) << id;
  EXPECT_EQ(50u, fi.fault_stats().receive.burst_dropped);
}

TEST(FaultInjector, DuplicatesAsConfigured) {
  FaultConfig cfg;
  cfg.send.duplicate_probability = 1.0;
  FaultStats st;
  const auto out = through_send(cfg, 100, &st);
  ASSERT_EQ(200u, out.size());
  for (std::uint32_t i = 0; i < 100; ++i) {
    EXPECT_EQ(numbered(i), out[2 * i]);
    EXPECT_EQ(numbered(i), out[2 * i + 1]);
  }
  EXPECT_EQ(100u, st.send.duplicated);

  cfg.send.duplicate_probability = 0.25;
  const auto some = through_send(cfg, 10000, &st);
  EXPECT_NEAR(2500.0, static_cast<double>(st.send.duplicated), 250.0);
  EXPECT_EQ(10000u + st.send.duplicated, some.size());
}

TEST(FaultInjector, ReorderSwapsWithTheNextFrame) {
  FaultConfig cfg;
  cfg.send.reorder_probability = 1.0;
  FaultStats st;
  const auto out = through_send(cfg, 6, &st);
  std::vector<std::uint32_t> ids;
  for (const CanFrame& f : out) ids.push_back(f.id);
  EXPECT_EQ((std::vector<std::uint32_t>{1, 0, 3, 2, 5, 4}), ids);
  EXPECT_EQ(3u, st.send.reordered);

  // Receive side: the same swap.
  FaultConfig rcfg;
  rcfg.receive.reorder_probability = 1.0;
  FaultInjector fi(std::make_unique<FakeBus>(), rcfg);
  for (std::uint32_t i = 0; i < 4; ++i) ASSERT_TRUE(fi.inner().send(numbered(i)).ok());
  ids.clear();
  CanFrame f;
  while (fi.receive(f, 0ns).ok()) ids.push_back(f.id);
  EXPECT_EQ((std::vector<std::uint32_t>{1, 0, 3, 2}), ids);
}

TEST(FaultInjector, BitFlipChangesExactlyOneBit) {
  FaultConfig cfg;
  cfg.seed = 11;
  cfg.send.bit_flip_probability = 1.0;
  FaultStats st;
  const auto out = through_send(cfg, 1000, &st);
  ASSERT_EQ(1000u, out.size());
  std::array<int, 64> hits{};
  for (std::uint32_t i = 0; i < 1000; ++i) {
    const CanFrame ref = numbered(i);
    EXPECT_EQ(ref.id, out[i].id);
    EXPECT_EQ(ref.dlc, out[i].dlc);
    int bits = 0;
    for (std::size_t b = 0; b < 8; ++b) {
      const auto diff = static_cast<unsigned>(ref.data[b] ^ out[i].data[b]);
      bits += std::popcount(diff);
      if (diff != 0) ++hits[b * 8 + static_cast<std::size_t>(std::countr_zero(diff))];
    }
    EXPECT_EQ(1, bits) << "frame " << i;
  }
  EXPECT_EQ(1000u, st.send.bit_flips);
  for (const int h : hits) EXPECT_GT(h, 0);  // every payload bit gets hit (1000 draws of 64)

  // Frames without payload are left alone.
  FaultInjector fi(std::make_unique<FakeBus>(), cfg);
  CanFrame empty;
  empty.id = 5;
  ASSERT_TRUE(fi.send(empty).ok());
  CanFrame got;
  ASSERT_TRUE(fi.inner().receive(got, 0ns).ok());
  EXPECT_EQ(empty, got);
  EXPECT_EQ(0u, fi.fault_stats().send.bit_flips);
}

TEST(FaultInjector, DirectionsAreIndependent) {
  FaultConfig cfg;
  cfg.send.drop_probability = 1.0;  // nothing leaves...
  FaultInjector fi(std::make_unique<FakeBus>(), cfg);
  ASSERT_TRUE(fi.send(numbered(1)).ok());
  CanFrame f;
  EXPECT_EQ(IoStatus::kTimeout, fi.inner().receive(f, 0ns).status);
  ASSERT_TRUE(fi.inner().send(numbered(2)).ok());  // ...but everything arrives
  ASSERT_TRUE(fi.receive(f, 0ns).ok());
  EXPECT_EQ(2u, f.id);
  const FaultStats st = fi.fault_stats();
  EXPECT_EQ(1u, st.send.dropped);
  EXPECT_EQ(0u, st.receive.dropped);
  EXPECT_EQ(1u, st.receive.frames_in);
}

TEST(FaultInjector, DelayHoldsReceivedFrames) {
  auto [a, b] = make_socketpair_transports();
  FaultConfig cfg;
  cfg.receive.delay = 100ms;
  FaultInjector rx(std::move(b), cfg);
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(a->send(numbered(9)).ok());
  CanFrame got;
  // Lower bounds only: a frame is never delivered before its delay has passed.
  EXPECT_EQ(IoStatus::kTimeout, rx.receive(got, 10ms).status);
  ASSERT_TRUE(rx.receive(got, 5s).ok());
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 100ms);
  EXPECT_EQ(numbered(9), got);
  EXPECT_EQ(1u, rx.fault_stats().receive.delayed);
  EXPECT_EQ(1u, rx.stats().frames_received);  // the inner transport's counters
  EXPECT_EQ("fault(socketpair:b)", rx.name());
}

TEST(FaultInjector, ErrorsPassThrough) {
  auto [a, b] = make_socketpair_transports();
  FaultInjector fi(std::move(a), FaultConfig{});
  b.reset();
  CanFrame got;
  EXPECT_EQ(IoStatus::kPeerClosed, fi.receive(got, 1s).status);
  EXPECT_EQ(IoStatus::kPeerClosed, fi.send(numbered(1)).status);
  EXPECT_EQ(BusState::kDown, fi.state());
}

TEST(FaultInjector, RejectsBadConfigurations) {
  const auto make = [](const FaultConfig& c) {
    return FaultInjector(std::make_unique<FakeBus>(), c);
  };
  FaultConfig c;
  c.send.drop_probability = 1.5;
  EXPECT_THROW(make(c), std::invalid_argument);
  c = {};
  c.receive.duplicate_probability = -0.1;
  EXPECT_THROW(make(c), std::invalid_argument);
  c = {};
  c.receive.burst_period_frames = 3;
  c.receive.burst_length_frames = 4;
  EXPECT_THROW(make(c), std::invalid_argument);
  c = {};
  c.send.delay = 1ms;
  EXPECT_THROW(make(c), std::invalid_argument);
  EXPECT_THROW(FaultInjector(nullptr, FaultConfig{}), std::invalid_argument);
}

}  // namespace
}  // namespace hitch::vio

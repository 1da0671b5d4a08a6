#include "hitch/vio/fault_injector.hpp"

#include <stdexcept>
#include <string>

#include "posix_io.hpp"

namespace hitch::vio {
namespace {

void check_probability(double p, const char* what) {
  if (!(p >= 0.0 && p <= 1.0)) {  // also rejects NaN
    throw std::invalid_argument(std::string("fault injector: ") + what + " = " + std::to_string(p) +
                                " is not a probability in [0, 1]");
  }
}

void check_profile(const FaultProfile& p, const char* direction) {
  const std::string d(direction);
  check_probability(p.drop_probability, (d + ".drop_probability").c_str());
  check_probability(p.burst_enter_probability, (d + ".burst_enter_probability").c_str());
  check_probability(p.burst_exit_probability, (d + ".burst_exit_probability").c_str());
  check_probability(p.burst_drop_probability, (d + ".burst_drop_probability").c_str());
  check_probability(p.bit_flip_probability, (d + ".bit_flip_probability").c_str());
  check_probability(p.duplicate_probability, (d + ".duplicate_probability").c_str());
  check_probability(p.reorder_probability, (d + ".reorder_probability").c_str());
  if (p.burst_length_frames > p.burst_period_frames) {
    throw std::invalid_argument(
        "fault injector: " + d + ".burst_length_frames (" + std::to_string(p.burst_length_frames) +
        ") exceeds burst_period_frames (" + std::to_string(p.burst_period_frames) + ")");
  }
  if (p.delay.count() < 0) {
    throw std::invalid_argument("fault injector: " + d + ".delay must not be negative");
  }
}

}  // namespace

std::uint64_t FaultInjector::Rng::next() noexcept {
  // splitmix64 (Steele, Lea, Flood 2014): unlike std::uniform_*_distribution its output is
  // the same on every standard library, so a seed reproduces a run anywhere.
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double FaultInjector::Rng::uniform() noexcept {
  return static_cast<double>(next() >> 11) * 0x1.0p-53;
}

FaultDirectionStats FaultInjector::Counters::snapshot() const noexcept {
  constexpr auto r = std::memory_order_relaxed;
  return {frames_in.load(r),  dropped.load(r),   burst_dropped.load(r), bit_flips.load(r),
          duplicated.load(r), reordered.load(r), delayed.load(r),       overflow.load(r)};
}

FaultInjector::FaultInjector(std::unique_ptr<CanTransport> inner, const FaultConfig& config)
    : inner_(std::move(inner)),
      tx_profile_(config.send),
      rx_profile_(config.receive),
      tx_rng_{config.seed ^ 0x5EED0000000000A1ull},
      rx_rng_{config.seed ^ 0x5EED0000000000B2ull} {
  if (!inner_) throw std::invalid_argument("fault injector: inner transport is null");
  check_profile(tx_profile_, "send");
  check_profile(rx_profile_, "receive");
  if (tx_profile_.delay.count() != 0) {
    throw std::invalid_argument(
        "fault injector: send.delay is not supported (no thread releases held frames); "
        "delay the receive direction of the peer instead");
  }
  name_ = "fault(" + std::string(inner_->name()) + ")";
}

FaultStats FaultInjector::fault_stats() const noexcept {
  return {tx_counters_.snapshot(), rx_counters_.snapshot()};
}

FaultInjector::Fate FaultInjector::decide_loss(const FaultProfile& p, Rng& rng, bool& bad_state,
                                               std::uint64_t index, Counters& c) noexcept {
  if (p.burst_period_frames > 0 && index % p.burst_period_frames < p.burst_length_frames) {
    detail::StatsCounters::bump(c.burst_dropped);
    return Fate::kBurstDrop;
  }
  if (p.burst_enter_probability > 0.0) {
    bad_state =
        bad_state ? !rng.chance(p.burst_exit_probability) : rng.chance(p.burst_enter_probability);
    if (bad_state && rng.chance(p.burst_drop_probability)) {
      detail::StatsCounters::bump(c.burst_dropped);
      return Fate::kBurstDrop;
    }
  }
  if (rng.chance(p.drop_probability)) {
    detail::StatsCounters::bump(c.dropped);
    return Fate::kDrop;
  }
  return Fate::kDeliver;
}

void FaultInjector::maybe_flip(const FaultProfile& p, Rng& rng, CanFrame& f, Counters& c) noexcept {
  if (f.remote || f.dlc == 0 || !rng.chance(p.bit_flip_probability)) return;
  const std::uint64_t bit = rng.next() % (std::uint64_t{f.dlc} * 8);
  f.data[bit / 8] = static_cast<std::uint8_t>(f.data[bit / 8] ^ (1u << (bit % 8)));
  detail::StatsCounters::bump(c.bit_flips);
}

SendResult FaultInjector::send(const CanFrame& frame) noexcept {
  detail::StatsCounters::bump(tx_counters_.frames_in);
  const std::uint64_t index = tx_index_++;
  if (decide_loss(tx_profile_, tx_rng_, tx_bad_, index, tx_counters_) != Fate::kDeliver) {
    return {IoStatus::kOk, 0, {}};
  }
  CanFrame f = frame;
  maybe_flip(tx_profile_, tx_rng_, f, tx_counters_);
  if (!tx_held_valid_ && tx_rng_.chance(tx_profile_.reorder_probability)) {
    tx_held_ = f;
    tx_held_valid_ = true;
    detail::StatsCounters::bump(tx_counters_.reordered);
    return {IoStatus::kOk, 0, {}};
  }
  const SendResult r = inner_->send(f);
  if (tx_rng_.chance(tx_profile_.duplicate_probability)) {
    detail::StatsCounters::bump(tx_counters_.duplicated);
    (void)inner_->send(f);
  }
  if (tx_held_valid_) {  // the frame held back by an earlier call now follows this one
    tx_held_valid_ = false;
    (void)inner_->send(tx_held_);
  }
  return r;
}

void FaultInjector::push_rx(const CanFrame& f, std::int64_t due_ns) noexcept {
  if (rx_size_ == kQueueCapacity) {
    detail::StatsCounters::bump(rx_counters_.overflow);
    return;
  }
  rx_queue_[(rx_head_ + rx_size_) % kQueueCapacity] = {f, due_ns};
  ++rx_size_;
}

void FaultInjector::accept_rx(CanFrame f, std::int64_t now_ns) noexcept {
  detail::StatsCounters::bump(rx_counters_.frames_in);
  const std::uint64_t index = rx_index_++;
  if (decide_loss(rx_profile_, rx_rng_, rx_bad_, index, rx_counters_) != Fate::kDeliver) return;
  maybe_flip(rx_profile_, rx_rng_, f, rx_counters_);
  const std::int64_t due_ns = now_ns + rx_profile_.delay.count();
  if (rx_profile_.delay.count() > 0) {
    // A late frame would have been stamped late by the kernel: shift its receive time too, so
    // age checks above see the delay.
    f.timestamp_ns += rx_profile_.delay.count();
    detail::StatsCounters::bump(rx_counters_.delayed);
  }
  if (!rx_held_valid_ && rx_rng_.chance(rx_profile_.reorder_probability)) {
    rx_held_ = f;
    rx_held_valid_ = true;
    detail::StatsCounters::bump(rx_counters_.reordered);
    return;
  }
  push_rx(f, due_ns);
  if (rx_rng_.chance(rx_profile_.duplicate_probability)) {
    detail::StatsCounters::bump(rx_counters_.duplicated);
    push_rx(f, due_ns);
  }
  if (rx_held_valid_) {
    rx_held_valid_ = false;
    push_rx(rx_held_, due_ns);
  }
}

ReceiveResult FaultInjector::receive(CanFrame& out, std::chrono::nanoseconds timeout) noexcept {
  const std::int64_t deadline_ns = detail::deadline_after_ns(timeout);
  // Frames the inner transport had ready but the profile swallowed (dropped, held for
  // reordering) do not end the wait: keep draining. Bounded, so that a flood of dropped frames
  // cannot keep receive() from returning long after its deadline.
  std::size_t drained_after_deadline = 0;
  for (;;) {
    std::int64_t now_ns = detail::monotonic_now_ns();
    if (rx_size_ > 0 && rx_queue_[rx_head_].due_ns <= now_ns) {
      out = rx_queue_[rx_head_].frame;
      rx_head_ = (rx_head_ + 1) % kQueueCapacity;
      --rx_size_;
      return {IoStatus::kOk, 0, {}};
    }
    std::int64_t until_ns = deadline_ns;
    if (rx_size_ > 0 && rx_queue_[rx_head_].due_ns < until_ns) {
      until_ns = rx_queue_[rx_head_].due_ns;
    }
    CanFrame f;
    const ReceiveResult r =
        inner_->receive(f, std::chrono::nanoseconds(until_ns > now_ns ? until_ns - now_ns : 0));
    now_ns = detail::monotonic_now_ns();
    if (r.ok()) {
      accept_rx(f, now_ns);
      if (now_ns >= deadline_ns && ++drained_after_deadline > kQueueCapacity) {
        return {IoStatus::kTimeout, 0, {}};
      }
      continue;
    }
    if (r.status != IoStatus::kTimeout) {
      return r;  // errors, error frames and closed peers pass through untouched
    }
    const bool front_due = rx_size_ > 0 && rx_queue_[rx_head_].due_ns <= now_ns;
    if (now_ns >= deadline_ns && !front_due) return {IoStatus::kTimeout, 0, {}};
  }
}

}  // namespace hitch::vio

#pragma once
/// \file
/// A CanTransport that wraps another and damages the traffic on purpose, reproducibly (seeded),
/// to test that the layers above detect and survive loss, delay, duplication, reordering and
/// corruption. Each direction has its own profile, random stream and counters, so one thread
/// may send while another receives.
///
/// Per frame, in this order: burst loss (Gilbert-Elliott two-state channel, Gilbert 1960 /
/// Elliott 1963; plus a deterministic "drop K every M" pattern), independent loss, bit flip
/// (exactly one payload bit), duplication, reordering (swap with the next frame), and on
/// receive a delay.

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "hitch/vio/transport.hpp"

namespace hitch::vio {

/// What to do to the frames of one direction. Probabilities are per frame, in [0, 1].
struct FaultProfile {
  double drop_probability = 0.0;  ///< Independent (Bernoulli) loss.
  /// Gilbert-Elliott burst loss: per frame, the channel goes good->bad with
  /// `burst_enter_probability` and bad->good with `burst_exit_probability` (mean burst length
  /// 1 / exit); frames in the bad state are lost with `burst_drop_probability`.
  double burst_enter_probability = 0.0;
  double burst_exit_probability = 1.0;
  double burst_drop_probability = 1.0;
  /// Deterministic bursts: of every `burst_period_frames` frames, drop the first
  /// `burst_length_frames` (0: off). E.g. 5 of 100 at 100 Hz is a 50 ms outage every second.
  std::uint32_t burst_period_frames = 0;
  std::uint32_t burst_length_frames = 0;
  double bit_flip_probability = 0.0;   ///< Flip one uniformly chosen payload bit (dlc > 0).
  double duplicate_probability = 0.0;  ///< Deliver the frame twice.
  double reorder_probability = 0.0;    ///< Hold the frame back and deliver it after the next.
  /// Receive direction only: frames become visible this long after they arrived (FIFO).
  std::chrono::nanoseconds delay{0};
};

struct FaultConfig {
  std::uint64_t seed = 1;  ///< Same seed, same traffic: same decisions.
  FaultProfile send;
  FaultProfile receive;
};

/// Counters of what the injector did in one direction.
struct FaultDirectionStats {
  std::uint64_t frames_in = 0;      ///< Frames offered to this direction.
  std::uint64_t dropped = 0;        ///< Independent losses.
  std::uint64_t burst_dropped = 0;  ///< Gilbert-Elliott and periodic losses.
  std::uint64_t bit_flips = 0;
  std::uint64_t duplicated = 0;
  std::uint64_t reordered = 0;
  std::uint64_t delayed = 0;
  std::uint64_t overflow = 0;  ///< Receive: frames lost because the delay queue was full.
};

struct FaultStats {
  FaultDirectionStats send;
  FaultDirectionStats receive;
};

class FaultInjector final : public CanTransport {
 public:
  /// Throws std::invalid_argument for a probability outside [0, 1], a burst length above its
  /// period, a negative delay, a send-direction delay (there is no thread to release held
  /// frames) or a null inner transport.
  FaultInjector(std::unique_ptr<CanTransport> inner, const FaultConfig& config);

  /// Faults applied, then forwarded. A dropped frame reports kOk, as a lossy bus would. A frame
  /// held for reordering reports kOk and leaves with the next send(). Does not allocate.
  SendResult send(const CanFrame& frame) noexcept override;

  /// Frames from the inner transport pass the receive profile into a fixed queue of
  /// kQueueCapacity frames; the oldest due frame is returned. Does not allocate.
  ReceiveResult receive(CanFrame& out, std::chrono::nanoseconds timeout) noexcept override;

  [[nodiscard]] BusState state() const noexcept override { return inner_->state(); }
  /// The inner transport's counters: what really crossed the wire.
  [[nodiscard]] TransportStats stats() const noexcept override { return inner_->stats(); }
  [[nodiscard]] std::string_view name() const noexcept override { return name_; }

  [[nodiscard]] FaultStats fault_stats() const noexcept;
  [[nodiscard]] CanTransport& inner() noexcept { return *inner_; }

  static constexpr std::size_t kQueueCapacity = 256;

 private:
  struct Counters {
    std::atomic<std::uint64_t> frames_in{0}, dropped{0}, burst_dropped{0}, bit_flips{0},
        duplicated{0}, reordered{0}, delayed{0}, overflow{0};
    [[nodiscard]] FaultDirectionStats snapshot() const noexcept;
  };
  struct Rng {
    std::uint64_t state;
    std::uint64_t next() noexcept;  // splitmix64: fixed, portable output for a given seed
    double uniform() noexcept;      // [0, 1)
    bool chance(double p) noexcept { return p > 0.0 && uniform() < p; }
  };
  struct Pending {
    CanFrame frame;
    std::int64_t due_ns;
  };
  enum class Fate : std::uint8_t { kDeliver, kDrop, kBurstDrop };

  Fate decide_loss(const FaultProfile& p, Rng& rng, bool& bad_state, std::uint64_t index,
                   Counters& c) noexcept;
  void maybe_flip(const FaultProfile& p, Rng& rng, CanFrame& f, Counters& c) noexcept;
  void push_rx(const CanFrame& f, std::int64_t due_ns) noexcept;
  void accept_rx(CanFrame f, std::int64_t now_ns) noexcept;

  std::unique_ptr<CanTransport> inner_;
  FaultProfile tx_profile_;
  FaultProfile rx_profile_;
  std::string name_;

  // Send direction (send thread only).
  Rng tx_rng_;
  bool tx_bad_ = false;
  std::uint64_t tx_index_ = 0;
  bool tx_held_valid_ = false;
  CanFrame tx_held_;
  Counters tx_counters_;

  // Receive direction (receive thread only).
  Rng rx_rng_;
  bool rx_bad_ = false;
  std::uint64_t rx_index_ = 0;
  bool rx_held_valid_ = false;
  CanFrame rx_held_;
  std::array<Pending, kQueueCapacity> rx_queue_{};
  std::size_t rx_head_ = 0;
  std::size_t rx_size_ = 0;
  Counters rx_counters_;
};

}  // namespace hitch::vio
